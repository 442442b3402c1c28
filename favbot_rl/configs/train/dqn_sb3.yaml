# SB3 DQN (favbot_rl.agents.sb3_train.SB3Config) on favbot/FAVbotDurationFlat-v0 only: DQN needs
# one Discrete action, the flat frequency x duration variant.
# `favbot-rl train --algo dqn-sb3 --env favbot/FAVbotDurationFlat-v0 --out runs/x` uses this file.
algo: dqn-sb3
env_id: favbot/FAVbotDurationFlat-v0
seed: 0
total_timesteps: 1000000
num_envs: 16
torch_threads: 1
learning_rate: 0.0001
gamma: 0.99
batch_size: 64
max_grad_norm: 10.0
features_dim: 64
channels: [16, 32]
net_arch: [64]
buffer_size: 50000        # ~120 MB of 30x40 uint8 frames (obs + next_obs)
learning_starts: 1000
train_freq: 4             # vec-env steps between gradient phases
gradient_steps: 4
target_update_interval: 1000
tau: 1.0
exploration_fraction: 0.2
exploration_initial_eps: 1.0
exploration_final_eps: 0.05
save_replay_buffer: false # true: also save the replay buffer (sb3/replay_<step>.npz) so a resumed DQN keeps it
checkpoint_every: 100000
