# Observation ablation (issue 6), train then evaluate: what the PPO policy sees, with the
# same frequency-only action (Discrete(100), 1 s): the 30 x 40 camera frame (pixels, the
# shipped policies), the paper's CNN's 4 class probabilities on that frame (class: the
# vision of the paper's controller, learned control on top), or the privileged true bearing
# / visibility / distance of the star (bearing: an upper bound, no vision errors). Recipe:
# configs/train/static_freq_fast.yaml for 1,638,400 env steps (200 updates), the final
# policy evaluated greedily on 300 static episodes (seeds 1000 + seed; training seeds 0-2).
# Cost: 9 trainings of ~2.5 min each on this 2-core machine (class runs the CNN inside every
# env step: expect it slower) plus ~15 s of evaluation per cell: ~25-35 min in-process.
#   favbot-rl ablate configs/ablations/observation.yaml --out results/ablate_observation
#   favbot-rl ablate configs/ablations/observation.yaml --out DIR --address auto --cpus-per-cell 4
name: observation
base:
  controller: ppo
  train:
    config: static_freq_fast
    timesteps: 1638400
    ppo: {keep_checkpoints: 2}
  scenario: static
  episodes: 300
  eval_seed: 1000
axes:
  env.observation: [pixels, class, bearing]
seeds: [0, 1, 2]
