name: favbot
bristles:
- name: front
  diameter_mm: 0.66
  length_mm: 12.0
  angle_deg: 0.0
- name: left
  diameter_mm: 0.51
  length_mm: 12.0
  angle_deg: 120.0
- name: right
  diameter_mm: 0.79
  length_mm: 12.0
  angle_deg: -120.0
modes:
- bristle: 1
  boundary: free
  order: 1
  calib: 0.90619
  q: 2.284
  gain: 0.10725
  phi_deg: -4.714
  psi_deg: 60.539
  share:
  - 0.54783
  - 0.67819
  - 0.77967
- bristle: 1
  boundary: guided
  order: 1
  calib: 0.96866
  q: 2.067
  gain: 0.28671
  phi_deg: -1.193
  psi_deg: -29.544
  share:
  - 0.62926
  - 0.79572
  - 0.68715
- bristle: 0
  boundary: guided
  order: 1
  calib: 1.08218
  q: 6.654
  gain: 0.21294
  phi_deg: -1.543
  psi_deg: -16.204
  share:
  - 0.59003
  - 0.71225
  - 0.77387
- bristle: 2
  boundary: guided
  order: 1
  calib: 1.2098
  q: 7.161
  gain: 0.04426
  phi_deg: -28.804
  psi_deg: -17.139
  share:
  - 0.20186
  - 0.86585
  - 0.54681
- bristle: 1
  boundary: pinned
  order: 1
  calib: 0.89608
  q: 4.627
  gain: 0.12066
  phi_deg: -1.135
  psi_deg: 26.775
  share:
  - 4.61764
  - 0.75735
  - 0.79876
- bristle: 2
  boundary: pinned
  order: 1
  calib: 0.67519
  q: 19.719
  gain: 0.11903
  phi_deg: -1.852
  psi_deg: -39.358
  share:
  - 0.03405
  - 0.85848
  - 0.87556
- bristle: 1
  boundary: pinned
  order: 2
  calib: 1.02094
  q: 83.994
  gain: 0.04519
  phi_deg: 82.36
  psi_deg: 2.835
  share:
  - 0.61771
  - 0.79909
  - -0.7187
- bristle: 2
  boundary: pinned
  order: 2
  calib: 1.14083
  q: 28.826
  gain: 0.07974
  phi_deg: -99.42
  psi_deg: 58.817
  share:
  - 0.32646
  - 0.86917
  - -1.24751
- bristle: 0
  boundary: free
  order: 3
  calib: 1.04896
  q: 25.766
  gain: 0.16884
  phi_deg: 98.702
  psi_deg: 65.332
  share:
  - 0.27118
  - -1.06692
  - 0.92033
youngs_modulus_gpa: 193.0
density_kg_m3: 8000.0
tilt_deg: 20.0
contact_radius_cm: 1.0
mass_g: 21.7
payload_g: 0.0
com_offset_mm:
- 0.0
- 0.0
load_sensitivity: 1.0
load_f0_coupling: 0.02
voltage_v: 24.0
rolloff_khz: 23.0
mu_s: 1.0
softness: 0.02
bounce_threshold: 2.0
speed_scale_cm_s: 15.2852
tilt_drift_cm_s_per_deg: 0.3
substrate: glass
noise:
  f0_global_sigma: 0.003
  f0_mode_sigma: 0.002
  q_log_sigma: 0.05
  gain_log_sigma: 0.03
  com_sigma_mm: 0.02
  mu_log_sigma: 0.05
  tilt_sigma_deg: 0.3
  f0_jitter_sigma: 0.001
  mu_jitter_sigma: 0.015
  speed_sigma: 0.1
  speed_tau_s: 0.5
  heading_diffusion: 0.0001
  kick_rate_per_cm: 0.01
  kick_sigma_rad: 0.15
  bounce_kick_rate: 10.0
