# Vision latency ablation (issue 6), evaluation only: the table controller with Set 1 and a
# vision pipeline of 3.59 s (the paper), 1.0 s and 0.3 s (a faster vision chip).
#   favbot-rl ablate configs/ablations/vision_latency.yaml --out results/ablate_vision --jobs 3
name: vision_latency
base:
  controller: table
  actuation: set1
  scenario: static
  episodes: 300
axes:
  env.vision_s: [3.59, 1.0, 0.3]
seeds: [1000, 1001, 1002]
