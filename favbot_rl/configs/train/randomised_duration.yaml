# Adaptive control (issue 14), the BASELINE: the MEMORYLESS JAX PPO on favbot/FAVbotDuration-v0 over
# the same robots as configs/train/adaptive_duration.yaml (same randomisation, schedule, budget and
# PPO numbers; only recurrent: false, so no GRU and no previous-action input): is it the memory that helps, or the randomisation? The scenario is
# the comparison's STATIC one (configs/scenario/static.yaml: star out of view, clockwise side,
# 20-60 cm) with domain randomisation wide enough to need adaptation:
#   - every resonance x U(0.85, 1.15) per episode (scenario.f0_scale_range): today a 10 %
#     shift stops every controller (robustness grid: success 0.000);
#   - substrate glass or Teflon: robot_pool adds favbot on Teflon, each episode draws one of
#     favbot (glass, its config) and favbot:teflon;
#   - the manufacturing tolerances of the robot config, at full scale (robot_randomization 1.0).
# Schedule: uniform over the full ranges from the first update, no curriculum. The shift is
# invisible at an episode's start, so what must be learned is to identify the robot from the
# frames of its first cycles; a curriculum from the nominal robot would first train the
# memoryless nominal strategy (fixed frequencies), which fails outright at +-10 % and has to be
# unlearned. The uniform draw still holds near-nominal robots (about a third within +-5 %), so
# early updates get a reward signal. (A curriculum would also need a schedule the trainer
# lacks: scenario numbers are fixed per env at init.)
# Shaping and PPO numbers as configs/train/static_duration_fast.yaml, more updates.
env_id: favbot/FAVbotDuration-v0
scenario:
  distance_cm: [20.0, 60.0]
  bearing_deg: [-120.0, -40.0]
  facing_jitter_deg: 20.0
  moves: 0
  f0_scale_range: [0.85, 1.15]   # every resonance x U(low, high) per episode
  robot_randomization: 1.0       # manufacturing tolerances of the robot config, full scale
robot_pool: ["favbot:teflon"]    # with env robot favbot (glass): glass or Teflon, one per episode
reward_time: 0.15       # time cost per s (env default 0.02): shaping for short missions
seed: 0
total_timesteps: 4915200    # 600 updates
num_envs: 256             # parallel envs
num_steps: 32             # rollout length per update: 8192 env steps per update
epochs: 2
minibatches: 32           # 256 samples per minibatch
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
recurrent: false          # no memory (nor its previous-action input): the difference from adaptive_duration.yaml
updates_per_chunk: 10     # one jitted chunk = 10 updates = 81,920 env steps
checkpoint_every: 1       # chunks
keep_checkpoints: 60      # all of them: pick the best by a held-out evaluation
