# Diagnostic (issue 14): the policies trained over robots with the star IN VIEW from the start, held-out robots.
# Run dirs from: favbot-rl train --config adaptive_duration|randomised_duration --seed S --out runs/adaptive/...;
# ppo-gru-noprev-seed0 is adaptive_duration with gru_prev_action: false (the config before this change).
# favbot-rl benchmark --config experiments/results/adaptive/inview/bench.yaml --out experiments/results/adaptive/inview
episodes: 200
seed: 1000
shipped_policies: false
ensemble: false
test_sets:
  - {name: inview_nominal, task: in_view}
  - {name: inview_f0_-10, task: in_view, set: [robot.f0_scale=0.90]}
  - {name: inview_f0_+10, task: in_view, set: [robot.f0_scale=1.10]}
controllers:
  - {name: tuned, kind: tuned_table, controller: table, table: tuned}
learned:
  - {name: gru-prev, policies: [runs/adaptive/ppo-adaptive-seed0, runs/adaptive/ppo-adaptive-seed1]}
  - {name: gru-noprev, policies: [runs/adaptive/ppo-gru-noprev-seed0]}
  - {name: memoryless-rand, policies: [runs/adaptive/ppo-randomised-seed0]}
  - {name: ppo-freq-duration, policies: [ppo-freq-duration]}
