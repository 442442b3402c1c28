# The benchmark (favbot-rl benchmark; favbot_rl.analysis.benchmark.BenchmarkConfig; docs/benchmark.md).
# Every controller below, and every shipped policy kind (shipped_policies: one learned row per
# kind, its training seeds aggregated), on every test set, with the same episodes (seed).
# A test set is a task (configs/benchmark/tasks/<task>.yaml, the env config of the registered
# favbot/Bench-*-v0 id) plus KEY=VALUE overrides (favbot_rl.envs.overrides).
episodes: 200
seed: 1000                  # test episodes; tune-table validates on seed 5000, policies were selected on 5000
shipped_policies: true
ensemble: true              # + ensemble/NAME per configs/robot/ensemble/ robot, once they exist
test_sets:
  - {name: in_distribution, task: static}       # the shipped policies' training distribution, unseen episodes
  - {name: far, task: far}                      # star 60-90 cm away
  - {name: other_side, task: other_side}        # star out of view on the counter-clockwise side
  - {name: in_view, task: in_view}              # star in view from the start
  - {name: moving, task: moving}                # Fig. 10c: three placements
  - {name: f0_-5, task: static, set: [robot.f0_scale=0.95]}    # every resonance 5 % lower
  - {name: f0_+5, task: static, set: [robot.f0_scale=1.05]}
  - {name: f0_-10, task: static, set: [robot.f0_scale=0.90]}
  - {name: teflon, task: static, set: [robot.substrate=teflon]}
  - {name: silicon, task: static, set: [robot.substrate=silicon]}
controllers:
  - {name: random, kind: random, controller: random}                    # uniform frequency and duration
  - {name: set1, kind: paper_table, controller: table, table: set1}     # CNN + Table II Set 1
  - {name: set2, kind: paper_table, controller: table, table: set2}
  - {name: oracle+set1, kind: oracle, controller: oracle, table: set1}  # true classes + Set 1
  - {name: tuned, kind: tuned_table, controller: table, table: tuned}   # configs/actuation/tuned.yaml (favbot-rl tune-table)
  - {name: oracle+tuned, kind: oracle, controller: oracle, table: tuned}
  - {name: sweep, kind: sweep_table, controller: table, table: sweep}   # configs/actuation/sweep.yaml (favbot-rl make-table)
