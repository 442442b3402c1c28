# Camera field-of-view ablation (issue 6): the horizontal field of view of the 30 x 40
# camera (paper: 60 deg) for the paper's table controller (its CNN was trained on 60 deg
# frames: evaluation only) and for PPO trained and evaluated with that camera (the derived
# camera applies to both). The static scenario starts the star 40-120 deg clockwise, out of
# a 60 deg view; a wider view finds it sooner but shows it smaller. 300 static episodes per
# cell, seeds 1000 + seed; training seeds 0-2. Cost: 15 trainings (5 views x 3 seeds,
# 1,638,400 env steps, ~2.5 min each on this 2-core machine) and 30 evaluations of ~15 s:
# ~45 min in-process. Drop the ppo case for a 2-minute evaluation-only run.
#   favbot-rl ablate configs/ablations/camera_fov.yaml --out results/ablate_camera_fov
#   favbot-rl ablate configs/ablations/camera_fov.yaml --out DIR --address auto --cpus-per-cell 4
name: camera_fov
base:
  scenario: static
  episodes: 300
  eval_seed: 1000
axes:
  cases:
    - {label: table, controller: table}
    - label: ppo
      controller: ppo
      train:
        config: static_freq_fast
        timesteps: 1638400
        ppo: {keep_checkpoints: 2}
  camera.hfov_deg: [30.0, 45.0, 60.0, 90.0, 120.0]
seeds: [0, 1, 2]
