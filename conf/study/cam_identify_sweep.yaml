# Identification sweep: instrument noise x number of tuned parameters (4 x 5 = 20 cases),
# seed 1 (one hidden truth). Tuned in order: k_c, c_c, mu_guide, c_rfs, k_s.
defaults:
  - /task@params: cam_identify
  - _self_
grid:
  noise_level: [0.005, 0.01, 0.02, 0.05]
  n_tuned: [1, 2, 3, 4, 5]
