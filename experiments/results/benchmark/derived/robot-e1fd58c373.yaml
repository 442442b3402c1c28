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
  calib: 0.95032
  q: 1.859
  gain: 0.09079
  phi_deg: -0.615
  psi_deg: 32.525
  share:
  - 0.95415
  - 0.75459
  - 0.88007
- bristle: 1
  boundary: guided
  order: 1
  calib: 0.97844
  q: 2.012
  gain: 0.26213
  phi_deg: 0.442
  psi_deg: -52.312
  share:
  - 0.84352
  - 0.91356
  - 0.81018
- bristle: 0
  boundary: guided
  order: 1
  calib: 1.08182
  q: 13.275
  gain: 0.16026
  phi_deg: 3.451
  psi_deg: -13.098
  share:
  - 0.68251
  - 0.78853
  - 0.88888
- bristle: 2
  boundary: guided
  order: 1
  calib: 1.19015
  q: 7.264
  gain: 0.03262
  phi_deg: -78.408
  psi_deg: -3.513
  share:
  - 0.47189
  - 1.10656
  - 0.6281
- bristle: 1
  boundary: pinned
  order: 1
  calib: 0.89905
  q: 5.06
  gain: 0.09126
  phi_deg: -0.317
  psi_deg: 33.109
  share:
  - 5.50155
  - 0.81082
  - 0.70453
- bristle: 2
  boundary: pinned
  order: 1
  calib: 0.68376
  q: 30.725
  gain: 0.12172
  phi_deg: 0.003
  psi_deg: -8.574
  share:
  - 0.01302
  - 0.92715
  - 0.97141
- bristle: 1
  boundary: pinned
  order: 2
  calib: 1.01175
  q: 38.369
  gain: 0.04665
  phi_deg: 75.771
  psi_deg: -8.577
  share:
  - 0.9642
  - 0.97366
  - -0.91835
- bristle: 2
  boundary: pinned
  order: 2
  calib: 1.15179
  q: 39.866
  gain: 0.06529
  phi_deg: -96.115
  psi_deg: 13.442
  share:
  - 0.72509
  - 0.89889
  - -0.90534
- bristle: 0
  boundary: free
  order: 3
  calib: 1.02147
  q: 101.844
  gain: 0.05405
  phi_deg: 99.301
  psi_deg: -13.562
  share:
  - 0.25943
  - -0.81954
  - 0.54779
- bristle: 1
  boundary: guided
  order: 3
  calib: 1.14199
  q: 32.44
  gain: 0.14759
  phi_deg: -100.282
  psi_deg: -71.724
  share:
  - 0.24237
  - 0.70493
  - -0.82557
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
speed_scale_cm_s: 16.20094
tilt_drift_cm_s_per_deg: 0.3
substrate: teflon
noise:
  length_rel_sigma: 0.0
  diameter_rel_sigma: 0.0
  bristle_tilt_sigma_deg: 0.0
  com_sigma_mm: 0.02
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
