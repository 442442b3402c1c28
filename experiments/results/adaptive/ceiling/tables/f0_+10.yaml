# Tuned actuation table (favbot_rl.analysis.tune_table): optuna TPE over the four
# (frequency within 6 kHz of experiments/results/adaptive/ceiling/tables/f0_+10-around.yaml's, duration) pairs, 300 trials,
# objective the mean time with failures counted at the time limit on 200 validation episodes (seed 5000) of static.
# Best: trial 182, 91.41 s (success 0.955).
# Model: dynamics-2/favbot_f0x1.100@27179bbe7f.
# Generated, do not edit: favbot-rl tune-table --out experiments/results/adaptive/ceiling/tables/f0_+10.yaml --budget 300 --seed 0 --episodes 200 --val-seed 5000 --controller table --freq-window 6 --around experiments/results/adaptive/ceiling/tables/f0_+10-around.yaml --task static --set robot.f0_scale=1.10
straight: {freq_khz: 2, duration_s: 4.7}
left: {freq_khz: 10, duration_s: 3.9}
right: {freq_khz: 5, duration_s: 3.9}
search: {freq_khz: 63, duration_s: 4.5}
