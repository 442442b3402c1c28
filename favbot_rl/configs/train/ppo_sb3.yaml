# SB3 PPO (favbot_rl.agents.sb3_train.SB3Config) on favbot/FAVbot-v0 (or favbot/FAVbotDuration-v0):
# CnnPolicy with SmallImageCNN on the JAX-batched FavbotSB3VecEnv (+ VecMonitor).
# `favbot-rl train --algo ppo-sb3 --env favbot/FAVbot-v0 --out runs/x` uses this file;
# --timesteps / --seed / --env override total_timesteps / seed / env_id.
algo: ppo-sb3
env_id: favbot/FAVbot-v0
seed: 0
total_timesteps: 1000000
num_envs: 32
torch_threads: 1          # torch + the XLA env on 2 cores: more threads oversubscribe
learning_rate: 0.0003
gamma: 0.99
batch_size: 256           # minibatch; 32 envs x 64 steps = 2048 samples per update
max_grad_norm: 0.5
features_dim: 64
channels: [16, 32]
net_arch: [64]
n_steps: 64
n_epochs: 4
gae_lambda: 0.95
clip_range: 0.2
ent_coef: 0.01
vf_coef: 0.5
checkpoint_every: 100000  # env steps between model saves (sb3/) (0: only at the end)
