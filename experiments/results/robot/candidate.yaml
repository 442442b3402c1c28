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
  calib: 3.08336
  q: 2.001
  gain: 0.35392
  phi_deg: -2.935
  psi_deg: 133.966
  share:
  - -1.36209
  - 1.6905
  - 1.44649
- bristle: 1
  boundary: guided
  order: 1
  calib: 0.79971
  q: 2.001
  gain: 0.19912
  phi_deg: 2.504
  psi_deg: -129.91
  share:
  - 0.98997
  - 0.97011
  - 0.70954
- bristle: 0
  boundary: guided
  order: 1
  calib: 1.01305
  q: 16.762
  gain: 0.08511
  phi_deg: -6.95
  psi_deg: -35.84
  share:
  - -0.28562
  - 0.96802
  - 0.87072
- bristle: 2
  boundary: guided
  order: 1
  calib: 1.32364
  q: 6.148
  gain: 0.03336
  phi_deg: -51.516
  psi_deg: -9.57
  share:
  - 1.03145
  - 0.48818
  - 0.01428
- bristle: 1
  boundary: pinned
  order: 1
  calib: 0.91068
  q: 5.398
  gain: 0.08594
  phi_deg: -2.296
  psi_deg: 35.583
  share:
  - 6.11482
  - 0.03573
  - -0.08482
- bristle: 2
  boundary: pinned
  order: 1
  calib: 0.63398
  q: 29.998
  gain: 0.03237
  phi_deg: -5.564
  psi_deg: -60.968
  share:
  - -0.40794
  - 0.99278
  - 0.73776
- bristle: 1
  boundary: pinned
  order: 2
  calib: 1.01276
  q: 21.335
  gain: 0.04813
  phi_deg: 86.899
  psi_deg: -69.137
  share:
  - 0.36194
  - 1.30751
  - -1.46195
- bristle: 2
  boundary: pinned
  order: 2
  calib: 1.17629
  q: 8.547
  gain: 0.05297
  phi_deg: -118.77
  psi_deg: 62.248
  share:
  - 0.59804
  - 0.92723
  - -0.8811
- bristle: 0
  boundary: free
  order: 3
  calib: 1.02813
  q: 29.997
  gain: 0.05635
  phi_deg: 119.233
  psi_deg: 36.439
  share:
  - 0.18576
  - -1.07672
  - 0.37944
- bristle: 1
  boundary: guided
  order: 3
  calib: 1.14903
  q: 29.996
  gain: 0.1347
  phi_deg: -84.337
  psi_deg: -84.277
  share:
  - 0.26627
  - 1.03975
  - -0.96729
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
speed_scale_cm_s: 11.98754
tilt_drift_cm_s_per_deg: 0.3
substrate: glass
noise:
  length_rel_sigma: 0.005
  diameter_rel_sigma: 0.005
  bristle_tilt_sigma_deg: 1.0
  com_sigma_mm: 0.5
  f0_global_sigma: 0.003
  f0_mode_sigma: 0.003
  q_log_sigma: 0.1
  gain_log_sigma: 0.05
  mu_log_sigma: 0.1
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
