# JAX PPO on favbot/FAVbot-v0 trained on the STATIC scenario of the comparison (configs/scenario/static.yaml:
# star out of view on the clockwise side, 20-60 cm). Training seed 0..; evaluate with other seeds.
# Shaped: a larger time cost (0.15 per s), gamma 0.97 and lr annealing, for shorter missions.
# Other keys as configs/train/ppo_jax.yaml.
env_id: favbot/FAVbot-v0
scenario:
  distance_cm: [20.0, 60.0]
  bearing_deg: [-120.0, -40.0]
  facing_jitter_deg: 20.0
  moves: 0
reward_time: 0.15       # time cost per s (env default 0.02): shaping for short missions
seed: 0
total_timesteps: 2457600    # 300 updates
num_envs: 256             # parallel envs
num_steps: 32             # rollout length per update: 8192 env steps per update
epochs: 2
minibatches: 32           # 256 samples per minibatch (the fastest size on this CPU)
lr: 0.001
anneal_lr: true          # linear lr decay: a steadier final policy
gamma: 0.97
gae_lambda: 0.95
clip: 0.2
clip_value: true
ent_coef: 0.01
vf_coef: 0.5
max_grad_norm: 0.5
normalize_advantages: true
channels: [8, 16]         # conv 8@4x4 stride 2, conv 16@3x3 stride 2
hidden: 64
updates_per_chunk: 10     # one jitted chunk = 10 updates = 81,920 env steps
checkpoint_every: 1       # chunks
keep_checkpoints: 30      # all of them (1.5 MB each): pick the best by a held-out evaluation
