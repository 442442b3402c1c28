# Target-motion ablation (issue 6): a static star (configs/scenario/static.yaml, experiment
# 1) vs a moving one (moving.yaml, Fig. 10c: re-placed twice, 60 s apart; success = reaching
# the third placement) for the paper's table controller, the shipped PPO policy ppo-freq
# (trained on static; evaluation only), and PPO trained here on the static or on the moving
# scenario (train.scenario), each evaluated on both. 300 episodes per cell, seeds 1000 +
# seed; training seeds 0-2. Cells evaluating the same run share it: 6 trainings (2 x 3
# seeds, 1,638,400 env steps, ~2.5 min each on this 2-core machine; moving-target episodes
# run longer, expect those slower) and 24 evaluations of ~15 s: ~20-25 min in-process.
#   favbot-rl ablate configs/ablations/target_motion.yaml --out results/ablate_target_motion
#   favbot-rl ablate configs/ablations/target_motion.yaml --out DIR --address auto --cpus-per-cell 4
name: target_motion
base:
  episodes: 300
  eval_seed: 1000
axes:
  cases:
    - {label: table, controller: table}
    - {label: ppo-freq-shipped, controller: policy, policy: ppo-freq}
    - label: ppo-trained-static
      controller: ppo
      train:
        config: static_freq_fast
        timesteps: 1638400
        ppo: {keep_checkpoints: 2}
    - label: ppo-trained-moving
      controller: ppo
      train:
        config: static_freq_fast
        scenario: moving
        timesteps: 1638400
        ppo: {keep_checkpoints: 2}
  scenario: [static, moving]
seeds: [0, 1, 2]
