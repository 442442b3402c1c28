# The tuned table x 0.9: the centre of f0_-10's search (experiments/robot_ceiling.py)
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
