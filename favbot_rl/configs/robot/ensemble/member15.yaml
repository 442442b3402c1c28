name: member15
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
  calib: 1.17054
  q: 2.344
  gain: 0.2667
  phi_deg: -2.12
  psi_deg: -40.39
  share:
  - 1.71485
  - -0.67213
  - -0.63591
- bristle: 1
  boundary: guided
  order: 1
  calib: 0.82334
  q: 3.2
  gain: 0.04047
  phi_deg: 66.551
  psi_deg: -188.623
  share:
  - 0.57403
  - 0.84121
  - 0.81429
- bristle: 0
  boundary: guided
  order: 1
  calib: 1.00605
  q: 5.44
  gain: 0.10278
  phi_deg: 10.545
  psi_deg: -12.931
  share:
  - 0.38785
  - 0.50906
  - 0.65078
- bristle: 2
  boundary: guided
  order: 1
  calib: 1.3767
  q: 9.553
  gain: 0.02771
  phi_deg: -142.421
  psi_deg: -65.018
  share:
  - 0.00821
  - 0.84356
  - 1.17678
- bristle: 1
  boundary: pinned
  order: 1
  calib: 0.87994
  q: 5.769
  gain: 0.04512
  phi_deg: -1.7
  psi_deg: 39.946
  share:
  - 5.51745
  - -1.18178
  - -1.0987
- bristle: 2
  boundary: pinned
  order: 1
  calib: 0.65083
  q: 8.358
  gain: 0.1061
  phi_deg: 1.186
  psi_deg: -79.037
  share:
  - -1.9394
  - 0.54889
  - 0.71141
- bristle: 1
  boundary: pinned
  order: 2
  calib: 1.01108
  q: 22.776
  gain: 0.0527
  phi_deg: 109.477
  psi_deg: -13.472
  share:
  - 0.14726
  - 1.203
  - -0.34846
- bristle: 2
  boundary: free
  order: 3
  calib: 0.92917
  q: 23.111
  gain: 0.05278
  phi_deg: -72.101
  psi_deg: -41.796
  share:
  - 0.47582
  - 1.22236
  - -0.52976
- bristle: 0
  boundary: free
  order: 3
  calib: 1.05082
  q: 18.321
  gain: 0.11104
  phi_deg: 95.777
  psi_deg: 88.176
  share:
  - 0.0826
  - -1.30008
  - 1.18899
- bristle: 1
  boundary: guided
  order: 3
  calib: 1.1321
  q: 19.504
  gain: 0.12254
  phi_deg: -93.841
  psi_deg: -87.051
  share:
  - -0.08734
  - 0.87793
  - -1.00821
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
speed_scale_cm_s: 21.94038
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
