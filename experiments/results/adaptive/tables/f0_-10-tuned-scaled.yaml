# The tuned table with every frequency x 0.9 (experiments/adaptive.py: the robot's resonance scale told)
straight:
  freq_khz: 3
  duration_s: 3.4
left:
  freq_khz: 8
  duration_s: 3.7
right:
  freq_khz: 7
  duration_s: 2.8
search:
  freq_khz: 51
  duration_s: 3.9
