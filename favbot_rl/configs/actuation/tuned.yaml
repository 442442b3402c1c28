# Tuned actuation table (favbot_rl.analysis.tune_table): optuna TPE over the four
# (frequency within 6 kHz of set1's, duration) pairs, 300 trials,
# objective the mean time with failures counted at the time limit on 200 validation episodes (seed 5000) of static.
# Best: trial 255, 61.43 s (success 0.995).
# Model: dynamics-2/favbot@e910fdca60.
# Generated, do not edit: favbot-rl tune-table --out favbot_rl/configs/actuation/tuned.yaml --budget 300 --seed 0 --episodes 200 --val-seed 5000 --controller table --freq-window 6 --around set1 --task static
straight: {freq_khz: 3, duration_s: 3.4}
left: {freq_khz: 9, duration_s: 3.7}
right: {freq_khz: 8, duration_s: 2.8}
search: {freq_khz: 57, duration_s: 3.9}
