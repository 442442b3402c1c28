# Actuation table from a characterisation sweep (favbot_rl.analysis.make_table):
# STRAIGHT fastest forward with a large turning radius, LEFT / RIGHT fastest CCW / CW turn
# with a forward-speed floor, SEARCH fastest turn in place; durations of set1.
# Model: dynamics-2/favbot@a9fc956a9c.
# Generated, do not edit: favbot-rl make-table --sweep experiments/results/adaptive/sweeps/teflon/sweep.json --out experiments/results/adaptive/tables/teflon.yaml --straight-min-radius 30 --turn-speed-fraction 0.25 --search-max-radius 5 --search-direction cw --durations set1
straight: {freq_khz: 9, duration_s: 2.0}
left: {freq_khz: 7, duration_s: 1.0}
right: {freq_khz: 8, duration_s: 1.0}
search: {freq_khz: 57, duration_s: 1.0}
