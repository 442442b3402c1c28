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
  calib: 1.14504
  q: 2.414
  gain: 0.25309
  phi_deg: -2.523
  psi_deg: -36.109
  share:
  - 1.69172
  - -0.66843
  - -0.52337
- bristle: 1
  boundary: guided
  order: 1
  calib: 1.01548
  q: 2.803
  gain: 0.05167
  phi_deg: 51.304
  psi_deg: -171.247
  share:
  - 0.74621
  - 0.88352
  - 0.80703
- bristle: 0
  boundary: guided
  order: 1
  calib: 1.07585
  q: 3.582
  gain: 0.1037
  phi_deg: 16.25
  psi_deg: 40.16
  share:
  - 0.17817
  - 0.66011
  - 0.80208
- bristle: 2
  boundary: guided
  order: 1
  calib: 1.3548
  q: 8.777
  gain: 0.02465
  phi_deg: -152.544
  psi_deg: -106.858
  share:
  - -0.01485
  - 0.75533
  - 1.23906
- bristle: 1
  boundary: pinned
  order: 1
  calib: 0.84898
  q: 6.028
  gain: 0.05396
  phi_deg: -0.563
  psi_deg: 12.454
  share:
  - 5.48668
  - -1.29627
  - -1.25756
- bristle: 2
  boundary: pinned
  order: 1
  calib: 0.64569
  q: 8.869
  gain: 0.11785
  phi_deg: 2.006
  psi_deg: -83.494
  share:
  - -2.03886
  - 0.51899
  - 0.73551
- bristle: 1
  boundary: pinned
  order: 2
  calib: 1.01251
  q: 25.327
  gain: 0.04721
  phi_deg: 123.87
  psi_deg: -12.746
  share:
  - -0.10913
  - 1.20022
  - -0.26142
- bristle: 2
  boundary: free
  order: 3
  calib: 0.93486
  q: 21.058
  gain: 0.05591
  phi_deg: -75.104
  psi_deg: -49.687
  share:
  - 0.50224
  - 1.06904
  - -0.8138
- bristle: 0
  boundary: free
  order: 3
  calib: 1.05181
  q: 18.593
  gain: 0.13151
  phi_deg: 94.264
  psi_deg: 79.159
  share:
  - -0.01774
  - -1.2652
  - 1.14938
- bristle: 1
  boundary: guided
  order: 3
  calib: 1.12609
  q: 21.153
  gain: 0.13657
  phi_deg: -94.699
  psi_deg: -95.925
  share:
  - -0.03167
  - 0.80948
  - -0.91951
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
speed_scale_cm_s: 16.06855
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
