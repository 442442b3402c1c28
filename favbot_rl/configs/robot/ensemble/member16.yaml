name: member16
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
  calib: 1.12665
  q: 2.612
  gain: 0.26686
  phi_deg: -1.5
  psi_deg: -34.48
  share:
  - 1.8869
  - -0.52547
  - -0.52875
- bristle: 1
  boundary: guided
  order: 1
  calib: 1.0209
  q: 4.656
  gain: 0.02622
  phi_deg: 33.633
  psi_deg: -177.561
  share:
  - 0.45016
  - 0.78567
  - 0.75581
- bristle: 0
  boundary: guided
  order: 1
  calib: 1.11831
  q: 2.938
  gain: 0.05726
  phi_deg: 30.121
  psi_deg: 12.445
  share:
  - 0.19694
  - 0.45404
  - 0.76904
- bristle: 2
  boundary: guided
  order: 1
  calib: 1.36463
  q: 11.009
  gain: 0.02322
  phi_deg: -158.199
  psi_deg: -87.659
  share:
  - -0.00146
  - 0.75986
  - 1.16902
- bristle: 1
  boundary: pinned
  order: 1
  calib: 0.87892
  q: 5.733
  gain: 0.04658
  phi_deg: -1.969
  psi_deg: 36.705
  share:
  - 5.49395
  - -1.32975
  - -1.16058
- bristle: 2
  boundary: pinned
  order: 1
  calib: 0.66071
  q: 8.113
  gain: 0.10501
  phi_deg: 0.792
  psi_deg: -82.271
  share:
  - -1.83024
  - 0.56829
  - 0.73308
- bristle: 1
  boundary: pinned
  order: 2
  calib: 1.01231
  q: 22.873
  gain: 0.05383
  phi_deg: 115.852
  psi_deg: -18.86
  share:
  - 0.09862
  - 1.26295
  - -0.35551
- bristle: 2
  boundary: free
  order: 3
  calib: 0.92833
  q: 21.256
  gain: 0.05671
  phi_deg: -73.001
  psi_deg: -49.649
  share:
  - 0.47823
  - 1.35257
  - -0.63945
- bristle: 0
  boundary: free
  order: 3
  calib: 1.05571
  q: 16.263
  gain: 0.11571
  phi_deg: 95.268
  psi_deg: 84.965
  share:
  - 0.06508
  - -1.25657
  - 1.1606
- bristle: 1
  boundary: guided
  order: 3
  calib: 1.12365
  q: 20.07
  gain: 0.12381
  phi_deg: -95.91
  psi_deg: -90.045
  share:
  - -0.09937
  - 0.77869
  - -0.95394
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
speed_scale_cm_s: 22.36991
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
