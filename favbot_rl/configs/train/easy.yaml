# An easy setting for tests and smoke runs: the star close (8-16 cm) and in view (+-10 deg),
# 60 s missions. A random policy reaches it about half the time (most frequencies barely
# move the robot); tests/agents/test_ppo.py checks that a short PPO run clearly beats that.
env_id: favbot/FAVbot-v0
scenario:
  distance_cm: [8.0, 16.0]
  bearing_deg: [-10.0, 10.0]
max_time_s: 60.0
seed: 0
total_timesteps: 65536
num_envs: 64
num_steps: 16             # 1024 env steps per update
epochs: 2
minibatches: 4
lr: 0.002
gamma: 0.95
gae_lambda: 0.9
ent_coef: 0.01
updates_per_chunk: 16
checkpoint_every: 1
