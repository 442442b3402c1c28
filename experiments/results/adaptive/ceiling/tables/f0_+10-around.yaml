# The tuned table x 1.1: the centre of f0_+10's search (experiments/robot_ceiling.py)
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
