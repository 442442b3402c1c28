# Actuation ablation (issue 6), evaluation only: the paper's table controller (CNN + table)
# with Set 1 vs Set 2, and Set 1 with its durations scaled 0.5x / 1x / 2x (Set 1 at 1x is
# the paper's baseline). (Set 2 x 2 is not drivable: its 5 s SEARCH would become 10 s, over
# the env's 5 s maximum.) 4 cases x 3 seeds x 300 episodes: ~1 min on 4 CPU workers.
#   favbot-rl ablate configs/ablations/actuation.yaml --out results/ablate_actuation --jobs 4
name: actuation
base:
  controller: table
  scenario: static
  episodes: 300
axes:
  cases:
    - {actuation: set1, table_scale: 1.0}
    - {actuation: set2, table_scale: 1.0}
    - {actuation: set1, table_scale: 0.5}
    - {actuation: set1, table_scale: 2.0}
seeds: [1000, 1001, 1002]
