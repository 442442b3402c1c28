env_id: favbot/FAVbot-v0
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
max_time_s: null
reward_time: 0.15
observation: null
action_mode: null
modes_table: null
robot_pool: null
sets: []
seed: 1
total_timesteps: 1638400
num_envs: 256
num_steps: 32
epochs: 2
minibatches: 32
lr: 0.001
anneal_lr: true
gamma: 0.97
gae_lambda: 0.95
clip: 0.2
clip_value: true
ent_coef: 0.01
vf_coef: 0.5
max_grad_norm: 0.5
normalize_advantages: true
channels:
- 8
- 16
hidden: 64
recurrent: false
gru_size: 64
gru_prev_action: false
updates_per_chunk: 10
checkpoint_every: 1
keep_checkpoints: 30
