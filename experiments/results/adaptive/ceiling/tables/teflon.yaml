# Tuned actuation table (favbot_rl.analysis.tune_table): optuna TPE over the four
# (frequency within 6 kHz of experiments/results/adaptive/ceiling/tables/teflon-around.yaml's, duration) pairs, 300 trials,
# objective the mean time with failures counted at the time limit on 200 validation episodes (seed 5000) of static.
# Best: trial 290, 160.51 s (success 0.905).
# Model: dynamics-2/favbot@a9fc956a9c.
# Generated, do not edit: favbot-rl tune-table --out experiments/results/adaptive/ceiling/tables/teflon.yaml --budget 300 --seed 0 --episodes 200 --val-seed 5000 --controller table --freq-window 6 --around experiments/results/adaptive/ceiling/tables/teflon-around.yaml --task static --set robot.substrate=teflon
straight: {freq_khz: 3, duration_s: 4.6}
left: {freq_khz: 10, duration_s: 3.4}
right: {freq_khz: 4, duration_s: 4.8}
search: {freq_khz: 57, duration_s: 4.5}
