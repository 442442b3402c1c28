# JAX PPO, frequency + duration heads, on the benchmark's training task favbot/Bench-Train-v0
# (configs/benchmark/tasks/train.yaml: the star at any bearing, 20-90 cm), which covers the
# static, far, other-side and in-view test sets; its env is the leaderboard's (reward_time 0.15,
# vision pause, 300 s limit). Otherwise as configs/train/static_duration_fast.yaml, with 450
# updates. Training seed 0..; the benchmark evaluates on other seeds.
env_id: favbot/Bench-Train-v0
seed: 0
total_timesteps: 3686400    # 450 updates: longer missions than static's, fewer episodes per update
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
