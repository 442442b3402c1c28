robot: favbot
robot_pool: []
camera: default
action_mode: duration
duration_s: 1.0
modes_table: set1
observation: pixels
substep_s: 5.0
kick_slots: 16
vision_s: 3.59
vision_std_s: 0.12
success_radius_cm: 4.0
max_time_s: 300.0
reward_progress: 1.0
reward_time: 0.15
reward_success: 20.0
scenario:
  distance_cm:
  - 20.0
  - 60.0
  bearing_deg:
  - -120.0
  - -40.0
  facing_jitter_deg: 20.0
  moves: 0
  move_every_s: 60.0
  move_distance_cm:
  - 15.0
  - 35.0
  robot_randomization: 1.0
  f0_scale_range:
  - 1.0
  - 1.0
  brightness_jitter: 0.05
  contrast_jitter: 0.1
