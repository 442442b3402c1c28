# Benchmark task OtherSide (favbot/Bench-OtherSide-v0): the env config (favbot_rl.envs.config.EnvConfig) that both
# gymnasium.make("favbot/Bench-OtherSide-v0") and favbot-rl benchmark read. Env card: docs/benchmark.md.
# The action space is the firmware's (frequency, duration), MultiDiscrete([100, 50]); the
# benchmark evaluates every controller with its own interface but this task's scenario, robot,
# camera, vision pause, success radius and time limit. Keys not listed take the EnvConfig
# defaults (configs/env/default.yaml spells them out).
robot: favbot
camera: default
action_mode: duration       # MultiDiscrete([100, 50]): (k, j) -> (k + 1) kHz for (j + 1) x 100 ms
observation: pixels         # uint8 (30, 40) camera frame
vision_s: 3.59              # vision pause after every actuation (paper: 3.59 +- 0.12 s)
vision_std_s: 0.12
success_radius_cm: 4.0      # robot centre within this of the (last) star: success, terminates
max_time_s: 300.0           # mission time limit: truncates (a failure)
reward_progress: 1.0        # per cm of distance gained
reward_time: 0.15           # per simulated second (the shipped policies' training reward)
reward_success: 20.0        # on reaching the star
scenario:
  distance_cm: [20.0, 60.0]     # the static star mirrored: out of view on the counter-clockwise side
  bearing_deg: [40.0, 120.0]
  facing_jitter_deg: 20.0
  moves: 0
