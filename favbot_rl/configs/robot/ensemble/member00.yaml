name: member00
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
  calib: 1.15756
  q: 2.879
  gain: 0.26265
  phi_deg: -0.926
  psi_deg: -31.682
  share:
  - 1.84792
  - -0.51064
  - -0.53333
- bristle: 1
  boundary: guided
  order: 1
  calib: 0.95054
  q: 4.046
  gain: 0.03194
  phi_deg: 42.09
  psi_deg: -166.812
  share:
  - 0.51814
  - 0.79073
  - 0.78037
- bristle: 0
  boundary: free
  order: 1
  calib: 1.20689
  q: 3.197
  gain: 0.06701
  phi_deg: 32.884
  psi_deg: 2.935
  share:
  - 0.03891
  - 0.56208
  - 0.75838
- bristle: 2
  boundary: guided
  order: 1
  calib: 1.38247
  q: 12.615
  gain: 0.02526
  phi_deg: -157.707
  psi_deg: -113.911
  share:
  - -0.05833
  - 0.86974
  - 1.20007
- bristle: 1
  boundary: pinned
  order: 1
  calib: 0.87649
  q: 5.648
  gain: 0.04399
  phi_deg: -2.607
  psi_deg: 38.222
  share:
  - 5.49283
  - -1.30716
  - -1.14943
- bristle: 2
  boundary: pinned
  order: 1
  calib: 0.65456
  q: 8.261
  gain: 0.10852
  phi_deg: 1.846
  psi_deg: -76.131
  share:
  - -1.88472
  - 0.51969
  - 0.68312
- bristle: 1
  boundary: pinned
  order: 2
  calib: 1.0128
  q: 22.956
  gain: 0.05454
  phi_deg: 116.472
  psi_deg: -16.988
  share:
  - 0.11805
  - 1.26532
  - -0.36062
- bristle: 2
  boundary: free
  order: 3
  calib: 0.93064
  q: 21.33
  gain: 0.05963
  phi_deg: -72.666
  psi_deg: -46.88
  share:
  - 0.51503
  - 1.35591
  - -0.69192
- bristle: 0
  boundary: free
  order: 3
  calib: 1.05613
  q: 16.819
  gain: 0.10987
  phi_deg: 95.443
  psi_deg: 83.666
  share:
  - 0.07663
  - -1.24196
  - 1.13624
- bristle: 1
  boundary: guided
  order: 3
  calib: 1.12296
  q: 19.987
  gain: 0.13776
  phi_deg: -96.192
  psi_deg: -90.81
  share:
  - -0.09079
  - 0.75174
  - -0.9729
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
speed_scale_cm_s: 23.28888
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
