name: member06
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
  calib: 1.18954
  q: 2.714
  gain: 0.24347
  phi_deg: -3.096
  psi_deg: -34.948
  share:
  - 1.76275
  - -0.65893
  - -0.50608
- bristle: 1
  boundary: guided
  order: 1
  calib: 0.88834
  q: 3.292
  gain: 0.04383
  phi_deg: 71.59
  psi_deg: -181.634
  share:
  - 0.69238
  - 0.83819
  - 0.53721
- bristle: 0
  boundary: guided
  order: 1
  calib: 1.01643
  q: 5.003
  gain: 0.08721
  phi_deg: 7.933
  psi_deg: 14.823
  share:
  - 0.32718
  - 0.68675
  - 0.76479
- bristle: 2
  boundary: guided
  order: 1
  calib: 1.3804
  q: 12.928
  gain: 0.0214
  phi_deg: -155.979
  psi_deg: -92.888
  share:
  - -0.02511
  - 0.64565
  - 1.11275
- bristle: 1
  boundary: pinned
  order: 1
  calib: 0.87669
  q: 5.861
  gain: 0.04563
  phi_deg: -2.08
  psi_deg: 31.416
  share:
  - 5.52863
  - -1.20957
  - -1.08223
- bristle: 2
  boundary: pinned
  order: 1
  calib: 0.65876
  q: 8.084
  gain: 0.11636
  phi_deg: 1.229
  psi_deg: -85.146
  share:
  - -1.70722
  - 0.5836
  - 0.71511
- bristle: 1
  boundary: pinned
  order: 2
  calib: 1.01358
  q: 24.169
  gain: 0.04789
  phi_deg: 115.644
  psi_deg: -20.399
  share:
  - 0.09631
  - 1.34862
  - -0.40162
- bristle: 2
  boundary: free
  order: 3
  calib: 0.93138
  q: 22.171
  gain: 0.05888
  phi_deg: -76.045
  psi_deg: -46.054
  share:
  - 0.45614
  - 1.19686
  - -0.79421
- bristle: 0
  boundary: free
  order: 3
  calib: 1.05997
  q: 16.146
  gain: 0.11808
  phi_deg: 95.565
  psi_deg: 86.834
  share:
  - 0.08019
  - -1.36309
  - 1.1054
- bristle: 1
  boundary: guided
  order: 3
  calib: 1.12343
  q: 20.521
  gain: 0.12282
  phi_deg: -101.588
  psi_deg: -96.462
  share:
  - -0.08322
  - 0.67206
  - -1.01488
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
speed_scale_cm_s: 21.04729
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
