# Robustness ablation (issue 6): controllers evaluated on robots they were not tuned or
# trained on. Controllers (cases): the paper's table controller (CNN + Set 1), the shipped
# PPO policy ppo-freq (evaluation only), and PPO trained here with domain randomisation on
# (the recipe's per-episode robot perturbation and camera brightness / contrast jitter) or
# off (all three 0); both PPO variants train on the nominal robot (train.env.robot: favbot).
# Evaluation robots (robot): nominal, every resonance 5 % and 10 % lower (robot.f0_shift),
# and the Teflon and silicon substrate parameter sets (robot.substrate; glass is nominal).
# Only downward shifts: the simulated robot stops moving for every controller, the paper's
# included, from about +3 % upwards (see favbot-rl compare), which would measure nothing.
# 300 static episodes per cell, seeds 1000 + seed; training seeds 0-2. Cells that evaluate
# the same training run on other robots share it (DIR/runs/): 6 trainings (2 variants x 3
# seeds, 1,638,400 env steps, ~2.5 min each on this 2-core machine) and 60 evaluations of
# ~15 s: ~30 min in-process.
#   favbot-rl ablate configs/ablations/robustness.yaml --out results/ablate_robustness
#   favbot-rl ablate configs/ablations/robustness.yaml --out DIR --address auto --cpus-per-cell 4
name: robustness
base:
  scenario: static
  episodes: 300
  eval_seed: 1000
axes:
  cases:
    - {label: table, controller: table}
    - {label: ppo-freq-shipped, controller: policy, policy: ppo-freq}
    - label: ppo-dr-on
      controller: ppo
      train:
        config: static_freq_fast
        timesteps: 1638400
        ppo: {keep_checkpoints: 2}
        env: {robot: favbot}
    - label: ppo-dr-off
      controller: ppo
      train:
        config: static_freq_fast
        timesteps: 1638400
        ppo: {keep_checkpoints: 2}
        env:
          robot: favbot
          scenario: {robot_randomization: 0.0, brightness_jitter: 0.0, contrast_jitter: 0.0}
  robot:
    - {f0_shift: 0.0}
    - {f0_shift: -0.05}
    - {f0_shift: -0.10}
    - {substrate: teflon}
    - {substrate: silicon}
seeds: [0, 1, 2]
