name: member17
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
  calib: 1.19431
  q: 2.596
  gain: 0.25004
  phi_deg: -1.062
  psi_deg: -39.666
  share:
  - 1.97462
  - -0.50167
  - -0.49472
- bristle: 1
  boundary: guided
  order: 1
  calib: 1.00674
  q: 4.505
  gain: 0.02592
  phi_deg: 37.097
  psi_deg: -169.728
  share:
  - 0.41878
  - 0.8175
  - 0.75151
- bristle: 0
  boundary: guided
  order: 1
  calib: 1.30668
  q: 2.945
  gain: 0.05967
  phi_deg: 29.019
  psi_deg: -2.447
  share:
  - 0.14791
  - 0.51505
  - 0.76177
- bristle: 2
  boundary: guided
  order: 1
  calib: 1.36008
  q: 14.97
  gain: 0.02186
  phi_deg: -157.63
  psi_deg: -104.64
  share:
  - -0.01806
  - 0.82435
  - 1.10119
- bristle: 1
  boundary: pinned
  order: 1
  calib: 0.87857
  q: 5.904
  gain: 0.04437
  phi_deg: -2.387
  psi_deg: 37.997
  share:
  - 5.54336
  - -1.25555
  - -1.14811
- bristle: 2
  boundary: pinned
  order: 1
  calib: 0.65903
  q: 8.343
  gain: 0.10557
  phi_deg: 2.536
  psi_deg: -80.999
  share:
  - -1.8236
  - 0.54128
  - 0.75564
- bristle: 1
  boundary: pinned
  order: 2
  calib: 1.01601
  q: 22.968
  gain: 0.05221
  phi_deg: 110.26
  psi_deg: -16.684
  share:
  - 0.11465
  - 1.23438
  - -0.39817
- bristle: 2
  boundary: free
  order: 3
  calib: 0.92897
  q: 21.395
  gain: 0.05777
  phi_deg: -70.729
  psi_deg: -48.14
  share:
  - 0.47277
  - 1.3
  - -0.70983
- bristle: 0
  boundary: free
  order: 3
  calib: 1.05516
  q: 16.009
  gain: 0.11677
  phi_deg: 97.443
  psi_deg: 83.129
  share:
  - 0.10994
  - -1.30779
  - 1.10358
- bristle: 1
  boundary: guided
  order: 3
  calib: 1.12702
  q: 19.831
  gain: 0.12277
  phi_deg: -97.39
  psi_deg: -94.866
  share:
  - -0.14934
  - 0.71844
  - -0.96537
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
speed_scale_cm_s: 21.64752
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
