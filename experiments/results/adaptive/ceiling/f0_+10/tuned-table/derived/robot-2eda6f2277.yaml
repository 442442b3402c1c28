name: favbot_f0x1.100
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
  calib: 1.258026
  q: 2.838
  gain: 0.25758
  phi_deg: -1.533
  psi_deg: -43.788
  share:
  - 1.69692
  - -0.66919
  - -0.54436
- bristle: 1
  boundary: guided
  order: 1
  calib: 1.1608960000000002
  q: 2.885
  gain: 0.04264
  phi_deg: 48.899
  psi_deg: -170.472
  share:
  - 0.74522
  - 0.87868
  - 0.85503
- bristle: 0
  boundary: guided
  order: 1
  calib: 1.1511280000000002
  q: 3.219
  gain: 0.11393
  phi_deg: 16.784
  psi_deg: 24.61
  share:
  - 0.0946
  - 0.62846
  - 0.8102
- bristle: 2
  boundary: guided
  order: 1
  calib: 1.483438
  q: 7.533
  gain: 0.03025
  phi_deg: -145.576
  psi_deg: -120.241
  share:
  - -0.00348
  - 0.78884
  - 1.34245
- bristle: 1
  boundary: pinned
  order: 1
  calib: 0.9384210000000001
  q: 5.482
  gain: 0.05476
  phi_deg: -0.073
  psi_deg: 14.59
  share:
  - 5.5104
  - -1.25521
  - -1.237
- bristle: 2
  boundary: pinned
  order: 1
  calib: 0.7101710000000001
  q: 8.776
  gain: 0.10994
  phi_deg: 1.245
  psi_deg: -88.052
  share:
  - -2.10131
  - 0.54587
  - 0.74142
- bristle: 1
  boundary: pinned
  order: 2
  calib: 1.1182050000000001
  q: 22.104
  gain: 0.04877
  phi_deg: 124.471
  psi_deg: -3.375
  share:
  - -0.07026
  - 1.30056
  - -0.24633
- bristle: 2
  boundary: free
  order: 3
  calib: 1.030645
  q: 19.202
  gain: 0.05488
  phi_deg: -75.381
  psi_deg: -49.874
  share:
  - 0.43346
  - 1.1223
  - -0.87582
- bristle: 0
  boundary: free
  order: 3
  calib: 1.155847
  q: 16.499
  gain: 0.13503
  phi_deg: 94.273
  psi_deg: 81.255
  share:
  - -0.03919
  - -1.30913
  - 1.20475
- bristle: 1
  boundary: guided
  order: 3
  calib: 1.241471
  q: 20.766
  gain: 0.14123
  phi_deg: -93.663
  psi_deg: -95.093
  share:
  - -0.00739
  - 0.79677
  - -0.85745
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
speed_scale_cm_s: 17.47819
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
