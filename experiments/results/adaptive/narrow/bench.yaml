# Diagnostic (issue 14): two single-change variants of adaptive_duration (seed 0), held-out robots, 200 episodes.
#   gru-prev-narrow: favbot-rl train --config adaptive_duration --seed 0 --out runs/adaptive/ppo-adaptive-narrow-seed0 --set 'env.scenario.f0_scale_range=[0.9,1.1]' --set 'env.robot_pool=[]'   (resonances x U(0.9, 1.1), glass only)
#   gru-prev-ent03:  adaptive_duration with ent_coef: 0.03 (runs/adaptive/adaptive_ent03.yaml), --seed 0
# favbot-rl benchmark --config experiments/results/adaptive/narrow/bench.yaml --out experiments/results/adaptive/narrow --jobs 2
episodes: 200
seed: 1000
shipped_policies: false
ensemble: false
test_sets:
  - {name: nominal, task: static}
  - {name: f0_-10, task: static, set: [robot.f0_scale=0.90]}
  - {name: f0_+10, task: static, set: [robot.f0_scale=1.10]}
controllers:
  - {name: tuned, kind: tuned_table, controller: table, table: tuned}
learned:
  - {name: gru-prev-narrow, policies: [runs/adaptive/ppo-adaptive-narrow-seed0]}
  - {name: gru-prev-ent03, policies: [runs/adaptive/ppo-adaptive-ent03-seed0]}
