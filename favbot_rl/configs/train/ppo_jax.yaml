# JAX PPO (favbot_rl.agents.config.PPOConfig) on favbot/FAVbot-v0: one of 100 frequencies per cycle.
# `favbot-rl train --algo ppo-jax --env favbot/FAVbot-v0 --out runs/x` uses this file;
# --timesteps / --seed override total_timesteps / seed.
env_id: favbot/FAVbot-v0
seed: 0
total_timesteps: 2000000
num_envs: 256             # parallel envs
num_steps: 32             # rollout length per update: 8192 env steps per update
epochs: 2
minibatches: 32           # 256 samples per minibatch (the fastest size on this CPU)
lr: 0.001
anneal_lr: false
gamma: 0.99               # per control cycle (~4.6 s of mission time)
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
keep_checkpoints: 2
