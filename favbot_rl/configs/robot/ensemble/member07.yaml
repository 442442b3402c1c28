name: member07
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
  calib: 1.1968
  q: 2.634
  gain: 0.24499
  phi_deg: -0.71
  psi_deg: -43.449
  share:
  - 2.01006
  - -0.42087
  - -0.50857
- bristle: 1
  boundary: guided
  order: 1
  calib: 0.96528
  q: 4.013
  gain: 0.02902
  phi_deg: 51.637
  psi_deg: -165.122
  share:
  - 0.57321
  - 0.75251
  - 0.74709
- bristle: 0
  boundary: guided
  order: 1
  calib: 1.30943
  q: 3.331
  gain: 0.08419
  phi_deg: 16.544
  psi_deg: -0.856
  share:
  - 0.19094
  - 0.68634
  - 0.7369
- bristle: 2
  boundary: guided
  order: 1
  calib: 1.36969
  q: 11.562
  gain: 0.02183
  phi_deg: -161.411
  psi_deg: -99.039
  share:
  - -0.00891
  - 0.74253
  - 1.20855
- bristle: 1
  boundary: pinned
  order: 1
  calib: 0.8761
  q: 5.509
  gain: 0.04616
  phi_deg: -1.842
  psi_deg: 40.434
  share:
  - 5.51568
  - -1.28166
  - -1.14827
- bristle: 2
  boundary: pinned
  order: 1
  calib: 0.65517
  q: 8.359
  gain: 0.10611
  phi_deg: 0.925
  psi_deg: -77.95
  share:
  - -1.88916
  - 0.54383
  - 0.69991
- bristle: 1
  boundary: pinned
  order: 2
  calib: 1.01395
  q: 22.978
  gain: 0.05499
  phi_deg: 117.173
  psi_deg: -13.687
  share:
  - 0.11455
  - 1.27145
  - -0.37358
- bristle: 2
  boundary: free
  order: 3
  calib: 0.92988
  q: 21.59
  gain: 0.05577
  phi_deg: -71.82
  psi_deg: -42.638
  share:
  - 0.48617
  - 1.30131
  - -0.69734
- bristle: 0
  boundary: free
  order: 3
  calib: 1.05613
  q: 16.695
  gain: 0.10753
  phi_deg: 96.088
  psi_deg: 82.211
  share:
  - 0.06472
  - -1.2912
  - 1.05654
- bristle: 1
  boundary: guided
  order: 3
  calib: 1.1249
  q: 20.469
  gain: 0.12355
  phi_deg: -100.336
  psi_deg: -93.377
  share:
  - -0.09824
  - 0.7025
  - -1.0007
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
speed_scale_cm_s: 22.13275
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
