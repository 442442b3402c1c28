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
  calib: 1.18245
  q: 2.489
  gain: 0.21293
  phi_deg: -3.918
  psi_deg: -33.001
  share:
  - 1.76158
  - -0.66182
  - -0.47989
- bristle: 1
  boundary: guided
  order: 1
  calib: 0.94788
  q: 3.221
  gain: 0.05901
  phi_deg: 57.284
  psi_deg: -168.538
  share:
  - 0.72936
  - 0.96536
  - 0.75783
- bristle: 0
  boundary: guided
  order: 1
  calib: 1.07929
  q: 3.568
  gain: 0.10488
  phi_deg: 13.213
  psi_deg: 29.093
  share:
  - 0.24903
  - 0.62172
  - 0.79764
- bristle: 2
  boundary: guided
  order: 1
  calib: 1.33236
  q: 10.634
  gain: 0.0214
  phi_deg: -135.949
  psi_deg: -97.365
  share:
  - 0.27442
  - 0.64062
  - 1.24348
- bristle: 1
  boundary: pinned
  order: 1
  calib: 0.86456
  q: 5.893
  gain: 0.05305
  phi_deg: -1.745
  psi_deg: 31.266
  share:
  - 5.54874
  - -1.32328
  - -1.14291
- bristle: 2
  boundary: pinned
  order: 1
  calib: 0.64353
  q: 9.604
  gain: 0.12208
  phi_deg: 2.189
  psi_deg: -95.058
  share:
  - -1.9713
  - 0.51513
  - 0.75587
- bristle: 1
  boundary: pinned
  order: 2
  calib: 1.01445
  q: 23.11
  gain: 0.05222
  phi_deg: 115.97
  psi_deg: -3.039
  share:
  - 0.04794
  - 1.21963
  - -0.33784
- bristle: 2
  boundary: free
  order: 3
  calib: 0.92423
  q: 20.841
  gain: 0.05796
  phi_deg: -71.45
  psi_deg: -48.875
  share:
  - 0.5268
  - 1.21539
  - -0.71791
- bristle: 0
  boundary: free
  order: 3
  calib: 1.0581
  q: 17.897
  gain: 0.11574
  phi_deg: 98.055
  psi_deg: 83.84
  share:
  - -0.00944
  - -1.30108
  - 1.0572
- bristle: 1
  boundary: guided
  order: 3
  calib: 1.12255
  q: 19.91
  gain: 0.13608
  phi_deg: -95.812
  psi_deg: -92.987
  share:
  - -0.05871
  - 0.7897
  - -0.97387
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
speed_scale_cm_s: 16.08758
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
