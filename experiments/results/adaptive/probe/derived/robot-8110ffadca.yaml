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
  calib: 1.367399
  q: 2.525
  gain: 0.2238
  phi_deg: -4.085
  psi_deg: -17.66
  share:
  - 1.71469
  - -0.65652
  - -0.49357
- bristle: 1
  boundary: guided
  order: 1
  calib: 1.0747220000000002
  q: 3.479
  gain: 0.05441
  phi_deg: 49.219
  psi_deg: -171.778
  share:
  - 0.7688
  - 0.90535
  - 0.78047
- bristle: 0
  boundary: guided
  order: 1
  calib: 1.278233
  q: 4.2
  gain: 0.10802
  phi_deg: 26.057
  psi_deg: 15.409
  share:
  - 0.23849
  - 0.65718
  - 0.84717
- bristle: 2
  boundary: guided
  order: 1
  calib: 1.4714150000000001
  q: 11.019
  gain: 0.01973
  phi_deg: -164.433
  psi_deg: -79.697
  share:
  - 0.30679
  - 0.69733
  - 1.16514
- bristle: 1
  boundary: pinned
  order: 1
  calib: 0.949652
  q: 5.909
  gain: 0.05491
  phi_deg: -2.312
  psi_deg: 41.748
  share:
  - 5.67929
  - -1.30155
  - -1.09993
- bristle: 2
  boundary: pinned
  order: 1
  calib: 0.7009860000000001
  q: 10.16
  gain: 0.11959
  phi_deg: 3.582
  psi_deg: -101.946
  share:
  - -1.97921
  - 0.49002
  - 0.77401
- bristle: 1
  boundary: pinned
  order: 2
  calib: 1.114168
  q: 18.201
  gain: 0.05939
  phi_deg: 107.85
  psi_deg: -22.83
  share:
  - 0.04077
  - 1.34033
  - -0.24412
- bristle: 2
  boundary: free
  order: 3
  calib: 1.032174
  q: 20.183
  gain: 0.06034
  phi_deg: -72.654
  psi_deg: -49.091
  share:
  - 0.61972
  - 1.1955
  - -0.71508
- bristle: 0
  boundary: free
  order: 3
  calib: 1.1619300000000001
  q: 16.441
  gain: 0.11515
  phi_deg: 97.381
  psi_deg: 85.039
  share:
  - 0.07157
  - -1.29776
  - 1.04398
- bristle: 1
  boundary: guided
  order: 3
  calib: 1.241845
  q: 19.506
  gain: 0.14158
  phi_deg: -100.058
  psi_deg: -89.649
  share:
  - -0.10876
  - 0.72882
  - -1.04216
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
speed_scale_cm_s: 15.48361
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
