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
  calib: 1.11987
  q: 2.447
  gain: 0.25531
  phi_deg: -1.861
  psi_deg: -43.303
  share:
  - 1.69713
  - -0.66417
  - -0.53432
- bristle: 1
  boundary: guided
  order: 1
  calib: 1.04102
  q: 2.868
  gain: 0.04899
  phi_deg: 48.673
  psi_deg: -170.077
  share:
  - 0.73421
  - 0.86971
  - 0.79503
- bristle: 0
  boundary: guided
  order: 1
  calib: 1.06457
  q: 3.47
  gain: 0.11159
  phi_deg: 15.479
  psi_deg: 30.046
  share:
  - 0.13158
  - 0.64079
  - 0.80798
- bristle: 2
  boundary: guided
  order: 1
  calib: 1.34427
  q: 8.875
  gain: 0.0267
  phi_deg: -151.079
  psi_deg: -117.584
  share:
  - -0.03552
  - 0.79326
  - 1.25159
- bristle: 1
  boundary: pinned
  order: 1
  calib: 0.85191
  q: 5.767
  gain: 0.05441
  phi_deg: -0.918
  psi_deg: 18.032
  share:
  - 5.49011
  - -1.32128
  - -1.24415
- bristle: 2
  boundary: pinned
  order: 1
  calib: 0.64494
  q: 8.847
  gain: 0.1117
  phi_deg: 1.802
  psi_deg: -85.497
  share:
  - -2.0692
  - 0.5343
  - 0.75072
- bristle: 1
  boundary: pinned
  order: 2
  calib: 1.01459
  q: 24.241
  gain: 0.04881
  phi_deg: 124.405
  psi_deg: -14.156
  share:
  - -0.07215
  - 1.2161
  - -0.23588
- bristle: 2
  boundary: free
  order: 3
  calib: 0.93631
  q: 20.073
  gain: 0.05632
  phi_deg: -75.072
  psi_deg: -50.781
  share:
  - 0.49938
  - 1.13928
  - -0.85651
- bristle: 0
  boundary: free
  order: 3
  calib: 1.05266
  q: 18.079
  gain: 0.12919
  phi_deg: 94.916
  psi_deg: 79.305
  share:
  - -0.05559
  - -1.26028
  - 1.14465
- bristle: 1
  boundary: guided
  order: 3
  calib: 1.12632
  q: 21.108
  gain: 0.1374
  phi_deg: -94.246
  psi_deg: -95.643
  share:
  - -0.00114
  - 0.77476
  - -0.86265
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
speed_scale_cm_s: 16.68697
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
