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
  calib: 1.1382
  q: 2.476
  gain: 0.22782
  phi_deg: -3.172
  psi_deg: -38.499
  share:
  - 1.69249
  - -0.65435
  - -0.51349
- bristle: 1
  boundary: guided
  order: 1
  calib: 0.98174
  q: 2.918
  gain: 0.05539
  phi_deg: 54.405
  psi_deg: -170.409
  share:
  - 0.75246
  - 0.89752
  - 0.79672
- bristle: 0
  boundary: guided
  order: 1
  calib: 1.07039
  q: 3.606
  gain: 0.10689
  phi_deg: 15.642
  psi_deg: 40.78
  share:
  - 0.18573
  - 0.64015
  - 0.82076
- bristle: 2
  boundary: guided
  order: 1
  calib: 1.34341
  q: 9.608
  gain: 0.02331
  phi_deg: -153.34
  psi_deg: -107.034
  share:
  - 0.10519
  - 0.70091
  - 1.24317
- bristle: 1
  boundary: pinned
  order: 1
  calib: 0.85468
  q: 6.125
  gain: 0.05487
  phi_deg: -0.912
  psi_deg: 19.674
  share:
  - 5.5319
  - -1.32264
  - -1.21354
- bristle: 2
  boundary: pinned
  order: 1
  calib: 0.64415
  q: 8.94
  gain: 0.12195
  phi_deg: 2.287
  psi_deg: -89.818
  share:
  - -2.00092
  - 0.52403
  - 0.74743
- bristle: 1
  boundary: pinned
  order: 2
  calib: 1.01402
  q: 25.274
  gain: 0.04804
  phi_deg: 122.234
  psi_deg: -8.447
  share:
  - -0.15569
  - 1.18393
  - -0.35277
- bristle: 2
  boundary: free
  order: 3
  calib: 0.93904
  q: 20.525
  gain: 0.05772
  phi_deg: -72.751
  psi_deg: -47.81
  share:
  - 0.53077
  - 1.10366
  - -0.79747
- bristle: 0
  boundary: free
  order: 3
  calib: 1.05501
  q: 18.713
  gain: 0.12886
  phi_deg: 94.763
  psi_deg: 78.75
  share:
  - -0.01592
  - -1.26501
  - 1.13616
- bristle: 1
  boundary: guided
  order: 3
  calib: 1.1224
  q: 20.683
  gain: 0.13487
  phi_deg: -95.077
  psi_deg: -95.049
  share:
  - -0.02467
  - 0.80217
  - -0.91371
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
speed_scale_cm_s: 15.37762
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
