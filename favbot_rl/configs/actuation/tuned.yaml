# Tuned actuation table (favbot_rl.analysis.tune_table): optuna TPE over the four
# (frequency, duration) pairs, 300 trials, objective the mean time with failures
# counted at the time limit on 200 validation episodes (seed 5000) of static.
# Best: trial 137, 117.62 s (success 0.840).
# Generated, do not edit: favbot-rl tune-table --out favbot_rl/configs/actuation/tuned.yaml --budget 300 --seed 0 --episodes 200 --val-seed 5000 --controller table --task static
straight: {freq_khz: 9, duration_s: 0.8}
left: {freq_khz: 3, duration_s: 2.8}
right: {freq_khz: 9, duration_s: 1.7}
search: {freq_khz: 57, duration_s: 2.4}
