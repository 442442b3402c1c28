name: member20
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
  calib: 1.15355
  q: 2.991
  gain: 0.24654
  phi_deg: -0.638
  psi_deg: -38.847
  share:
  - 1.81778
  - -0.52972
  - -0.54574
- bristle: 1
  boundary: guided
  order: 1
  calib: 0.99716
  q: 4.02
  gain: 0.03576
  phi_deg: 41.131
  psi_deg: -167.643
  share:
  - 0.564
  - 0.76742
  - 0.83803
- bristle: 0
  boundary: free
  order: 1
  calib: 1.18419
  q: 3.361
  gain: 0.07059
  phi_deg: 32.426
  psi_deg: 10.728
  share:
  - 0.07066
  - 0.52677
  - 0.78041
- bristle: 2
  boundary: guided
  order: 1
  calib: 1.37098
  q: 14.533
  gain: 0.022
  phi_deg: -158.246
  psi_deg: -102.353
  share:
  - -0.02369
  - 0.83353
  - 1.13602
- bristle: 1
  boundary: pinned
  order: 1
  calib: 0.87685
  q: 5.777
  gain: 0.04489
  phi_deg: -1.952
  psi_deg: 36.488
  share:
  - 5.51939
  - -1.30281
  - -1.22225
- bristle: 2
  boundary: pinned
  order: 1
  calib: 0.65619
  q: 8.197
  gain: 0.10744
  phi_deg: 1.489
  psi_deg: -75.627
  share:
  - -1.88217
  - 0.51951
  - 0.68276
- bristle: 1
  boundary: pinned
  order: 2
  calib: 1.01395
  q: 22.767
  gain: 0.05379
  phi_deg: 115.531
  psi_deg: -14.882
  share:
  - 0.21082
  - 1.24999
  - -0.39898
- bristle: 2
  boundary: free
  order: 3
  calib: 0.92678
  q: 21.522
  gain: 0.05445
  phi_deg: -74.687
  psi_deg: -44.4
  share:
  - 0.49607
  - 1.28161
  - -0.69234
- bristle: 0
  boundary: free
  order: 3
  calib: 1.05622
  q: 17.166
  gain: 0.12452
  phi_deg: 93.91
  psi_deg: 89.076
  share:
  - 0.04981
  - -1.26345
  - 1.17697
- bristle: 1
  boundary: guided
  order: 3
  calib: 1.12898
  q: 20.904
  gain: 0.12284
  phi_deg: -97.7
  psi_deg: -92.68
  share:
  - -0.08364
  - 0.71049
  - -0.93426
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
speed_scale_cm_s: 22.2014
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
