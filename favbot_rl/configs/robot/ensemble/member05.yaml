name: member05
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
  calib: 1.17348
  q: 2.647
  gain: 0.24009
  phi_deg: -1.57
  psi_deg: -41.572
  share:
  - 1.99272
  - -0.45118
  - -0.45845
- bristle: 1
  boundary: guided
  order: 1
  calib: 1.01949
  q: 4.6
  gain: 0.02332
  phi_deg: 40.916
  psi_deg: -166.855
  share:
  - 0.4708
  - 0.7909
  - 0.73184
- bristle: 0
  boundary: guided
  order: 1
  calib: 1.08179
  q: 3.214
  gain: 0.07135
  phi_deg: 24.956
  psi_deg: 4.578
  share:
  - 0.17306
  - 0.62505
  - 0.72333
- bristle: 2
  boundary: guided
  order: 1
  calib: 1.40254
  q: 13.561
  gain: 0.02348
  phi_deg: -149.898
  psi_deg: -129.333
  share:
  - -0.03878
  - 0.67327
  - 1.25525
- bristle: 1
  boundary: pinned
  order: 1
  calib: 0.88305
  q: 5.8
  gain: 0.04674
  phi_deg: -1.537
  psi_deg: 35.896
  share:
  - 5.53125
  - -1.30518
  - -1.12115
- bristle: 2
  boundary: pinned
  order: 1
  calib: 0.65858
  q: 8.327
  gain: 0.102
  phi_deg: 0.327
  psi_deg: -83.501
  share:
  - -1.8907
  - 0.53475
  - 0.68405
- bristle: 1
  boundary: pinned
  order: 2
  calib: 1.01121
  q: 23.167
  gain: 0.05355
  phi_deg: 116.826
  psi_deg: -11.809
  share:
  - 0.12076
  - 1.26143
  - -0.33933
- bristle: 2
  boundary: free
  order: 3
  calib: 0.92901
  q: 20.456
  gain: 0.05533
  phi_deg: -70.346
  psi_deg: -43.509
  share:
  - 0.46839
  - 1.29418
  - -0.70812
- bristle: 0
  boundary: free
  order: 3
  calib: 1.05869
  q: 16.356
  gain: 0.11208
  phi_deg: 98.415
  psi_deg: 85.573
  share:
  - 0.07577
  - -1.31965
  - 1.05859
- bristle: 1
  boundary: guided
  order: 3
  calib: 1.12338
  q: 20.244
  gain: 0.12402
  phi_deg: -97.063
  psi_deg: -92.373
  share:
  - -0.09171
  - 0.74937
  - -0.98656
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
speed_scale_cm_s: 21.44488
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
