# Table II, Set 2 (paper Fig. 9b): "stronger" 59/57 kHz rotation modes for LEFT/RIGHT,
# more than double Set 1's angular speed; the paper observes over-correction.
# Fields: freq_khz = drive frequency (integer kHz, 1..100);
#         duration_s = one actuation cycle (multiple of 0.1 s, 0.1..25.5).
straight: {freq_khz: 5, duration_s: 5.0}
left: {freq_khz: 59, duration_s: 2.0}
right: {freq_khz: 57, duration_s: 2.0}
search: {freq_khz: 57, duration_s: 1.0}
