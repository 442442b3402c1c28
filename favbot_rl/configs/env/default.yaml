# FAVbot environment (favbot_rl.envs.config.EnvConfig): the registered favbot/FAVbot-v0.
# These are exactly the EnvConfig defaults (tests/envs/test_gym_env.py checks it); the variants
# duration.yaml / duration_flat.yaml list only what differs, other keys take the same defaults.
# One env step = one control cycle: actuate, then the vision pipeline runs (vibration off).

robot: favbot             # configs/robot/<name>.yaml or a YAML path
camera: default           # configs/camera/<name>.yaml or a YAML path
action_mode: frequency    # frequency: Discrete(100) | duration: MultiDiscrete([100, 50]) | duration_flat: Discrete(5000)
duration_s: 1.0           # actuation time of the frequency-only action (multiple of 0.1 s)
substep_s: 5.0            # longest integration piece of a drive, s (results do not depend on it)
kick_slots: 16            # heading kicks drawn per piece at most
vision_s: 3.59            # vision pipeline time, s (paper: 3.59 +- 0.12 s)
vision_std_s: 0.12
success_radius_cm: 4.0    # robot centre within this of the star: reached (terminates)
exact_hit: false          # true: nearly straight arcs tested as arcs, not tangent lines (dynamics.first_hit)
max_time_s: 300.0         # mission time limit, s (truncates)

# energy: the robot's electrical budget (configs/robot/<name>.yaml, electrical: Table III);
# the battery running empty truncates

# reward = progress - time cost + success bonus (terms in info["reward/<term>"])
reward_progress: 1.0      # per cm of distance gained
reward_time: 0.02         # per simulated second
reward_success: 20.0      # on reaching the star

scenario:
  distance_cm: [20.0, 60.0]     # start distance robot -> star
  bearing_deg: [-25.0, 25.0]    # star bearing from the start heading (view: +-30 deg)
  facing_jitter_deg: 20.0       # card faces the robot's start position +- this
  moves: 0                      # re-placements of the star (Fig. 10c: 2)
  move_every_s: 60.0            # simulated time between re-placements
  move_distance_cm: [15.0, 35.0]  # new star distance from the old one
  robot_randomization: 1.0      # scale of the per-episode robot perturbation (0 = nominal)
  brightness_jitter: 0.05       # per-episode camera brightness offset, uniform +-
  contrast_jitter: 0.10         # per-episode relative contrast change, uniform +-
