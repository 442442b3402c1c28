# JAX PPO with memory on favbot/FAVbotDuration-v0, trained on the comparison's STATIC scenario
# of the nominal robot (configs/scenario/static.yaml: star out of view on the clockwise side,
# 20-60 cm): configs/train/static_duration_fast.yaml plus a GRU of 64 that reads the previous
# action (as configs/train/adaptive_duration.yaml, without its robot randomisation).
# Why memory on one robot (issue 13): a memoryless policy has one action for a blank frame,
# so a star lost from view during the approach is searched for clockwise whichever side it
# left on; a policy that remembers where it last saw the star can turn back toward it.
env_id: favbot/FAVbotDuration-v0
scenario:
  distance_cm: [20.0, 60.0]
  bearing_deg: [-120.0, -40.0]
  facing_jitter_deg: 20.0
  moves: 0
reward_time: 0.15       # time cost per s (env default 0.02): shaping for short missions
seed: 0
total_timesteps: 2457600    # 300 updates
num_envs: 256             # parallel envs
num_steps: 32             # rollout length per update (the BPTT window): 8192 env steps per update
epochs: 2
minibatches: 32           # of the envs: 8 whole 32-step sequences (256 samples) per minibatch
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
recurrent: true           # GRU between torso and heads
gru_size: 64              # floats of memory carried from cycle to cycle
gru_prev_action: true     # the GRU also reads the previous (frequency, duration) action, one-hot
updates_per_chunk: 10     # one jitted chunk = 10 updates = 81,920 env steps
checkpoint_every: 1       # chunks
keep_checkpoints: 30      # all of them: pick the best by a held-out evaluation
