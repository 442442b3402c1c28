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
  boundary: guided
  order: 1
  calib: 1.14764
  q: 2.863
  gain: 0.25105
  phi_deg: -1.377
  psi_deg: -43.274
  share:
  - 1.70189
  - -0.66351
  - -0.55006
- bristle: 1
  boundary: guided
  order: 1
  calib: 1.03203
  q: 2.781
  gain: 0.04585
  phi_deg: 47.739
  psi_deg: -167.391
  share:
  - 0.73726
  - 0.90098
  - 0.84827
- bristle: 0
  boundary: guided
  order: 1
  calib: 1.05894
  q: 3.301
  gain: 0.11549
  phi_deg: 16.014
  psi_deg: 20.313
  share:
  - 0.10646
  - 0.64778
  - 0.79554
- bristle: 2
  boundary: guided
  order: 1
  calib: 1.36484
  q: 7.827
  gain: 0.0294
  phi_deg: -145.902
  psi_deg: -130.771
  share:
  - -0.00141
  - 0.80951
  - 1.31748
- bristle: 1
  boundary: pinned
  order: 1
  calib: 0.86161
  q: 5.337
  gain: 0.05347
  phi_deg: -0.199
  psi_deg: 17.62
  share:
  - 5.51729
  - -1.24857
  - -1.23391
- bristle: 2
  boundary: pinned
  order: 1
  calib: 0.64523
  q: 9.031
  gain: 0.11043
  phi_deg: 1.553
  psi_deg: -88.118
  share:
  - -2.08827
  - 0.5421
  - 0.74727
- bristle: 1
  boundary: pinned
  order: 2
  calib: 1.01253
  q: 22.39
  gain: 0.04827
  phi_deg: 124.331
  psi_deg: -6.815
  share:
  - -0.06249
  - 1.28953
  - -0.25823
- bristle: 2
  boundary: free
  order: 3
  calib: 0.93461
  q: 19.301
  gain: 0.05558
  phi_deg: -75.53
  psi_deg: -49.353
  share:
  - 0.43876
  - 1.13101
  - -0.87378
- bristle: 0
  boundary: free
  order: 3
  calib: 1.05307
  q: 16.564
  gain: 0.13284
  phi_deg: 94.819
  psi_deg: 81.681
  share:
  - -0.03373
  - -1.32128
  - 1.18745
- bristle: 1
  boundary: guided
  order: 3
  calib: 1.12649
  q: 20.907
  gain: 0.13975
  phi_deg: -93.753
  psi_deg: -95.697
  share:
  - -0.01447
  - 0.79643
  - -0.85321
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
speed_scale_cm_s: 18.14209
tilt_drift_cm_s_per_deg: 0.3
substrate: glass
noise:
  length_rel_sigma: 0.005
  diameter_rel_sigma: 0.005
  bristle_tilt_sigma_deg: 1.0
  com_sigma_mm: 0.5
  f0_global_sigma: 0.001
  f0_mode_sigma: 0.001
  q_log_sigma: 0.03
  gain_log_sigma: 0.03
  mu_log_sigma: 0.03
  tilt_sigma_deg: 0.3
  f0_jitter_sigma: 0.001
  mu_jitter_sigma: 0.015
  speed_sigma: 0.06
  speed_tau_s: 0.5
  heading_diffusion: 0.0001
  kick_rate_per_cm: 0.01
  kick_sigma_rad: 0.08
  bounce_kick_rate: 1.0
  bounce_kick_sigma_rad: 0.25
electrical:
  battery_v: 3.7
  battery_mah: 40.0
  mcu_w: 0.66
  driver_w: 0.007
  boost_w: 0.14
  camera_w: 0.375
  piezo_nf: 13.9
