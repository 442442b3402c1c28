# Table II, Set 1 (paper Fig. 9a): gentle low-frequency turns.
# Fields: freq_khz = drive frequency (integer kHz, 1..100);
#         duration_s = one actuation cycle (multiple of 0.1 s, 0.1..25.5).
straight: {freq_khz: 5, duration_s: 2.0}
left: {freq_khz: 11, duration_s: 1.0}
right: {freq_khz: 9, duration_s: 1.0}
search: {freq_khz: 57, duration_s: 1.0}
