# Smoke test of training cells, cheap enough for any machine (tests/analysis/test_ablate_train.py
# runs a grid like it): PPO on the easy setting (configs/train/easy.yaml: star 8-16 cm away
# and in view, 60 s training missions) with a tiny budget (2 updates of 256 env steps, far
# too few to learn), then a greedy evaluation on 16 episodes of the same easy placement
# (300 s missions, the evaluation default). Frequency-only vs frequency + duration actions,
# one seed: 2 cells, ~1.5 min in all on this 2-core machine (compiles dominate).
#   favbot-rl ablate configs/ablations/smoke_train.yaml --out results/ablate_smoke
#   favbot-rl ablate configs/ablations/smoke_train.yaml --out results/ablate_smoke --address local
name: smoke_train
base:
  controller: ppo
  train:
    config: easy
    timesteps: 512
    ppo: {num_envs: 16, num_steps: 16, minibatches: 2, epochs: 1, updates_per_chunk: 2}
  episodes: 16
  env:
    scenario: {distance_cm: [8.0, 16.0], bearing_deg: [-10.0, 10.0]}
axes:
  env.action_mode: [frequency, duration]
seeds: [0]
