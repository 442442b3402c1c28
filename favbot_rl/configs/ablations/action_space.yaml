# Action-space ablation (issue 6), train then evaluate: PPO with the 4 registered motion
# modes of Set 1 as actions (env.action_mode modes: Discrete(4), each mode's registered
# frequency for its registered duration, env.modes_table set1), 100 frequencies at a fixed
# 1 s (frequency: Discrete(100)), or 100 frequencies x 50 durations (duration:
# MultiDiscrete([100, 50])). Recipe: configs/train/static_freq_fast.yaml on the comparison's
# static scenario (static_duration_fast.yaml differs only in env_id, which env.action_mode
# replaces) for 1,638,400 env steps (200 updates, the shipped policies' budget), the final
# policy evaluated greedily on 300 static episodes (seeds 1000 + seed; training seeds 0-2).
# Cost: 9 trainings of ~2.5 min each on this 2-core machine plus ~15 s of evaluation per
# cell: ~25-30 min in-process (--jobs does not help on 2 cores; on a cluster each cell is an
# independent task: ~3 min wall with 9 workers).
#   favbot-rl ablate configs/ablations/action_space.yaml --out results/ablate_action_space
#   favbot-rl ablate configs/ablations/action_space.yaml --out DIR --address auto --cpus-per-cell 4
name: action_space
base:
  controller: ppo
  train:
    config: static_freq_fast
    timesteps: 1638400
    ppo: {keep_checkpoints: 2}
  scenario: static
  episodes: 300
  eval_seed: 1000
  env: {modes_table: set1}
axes:
  env.action_mode: [modes, frequency, duration]
seeds: [0, 1, 2]
