# The tuned table with every frequency x 1.1 (experiments/adaptive.py: the robot's resonance scale told)
straight:
  freq_khz: 3
  duration_s: 3.4
left:
  freq_khz: 10
  duration_s: 3.7
right:
  freq_khz: 9
  duration_s: 2.8
search:
  freq_khz: 63
  duration_s: 3.9
