# The 8-step identification (paper sec. 5) on the virtual LARM test-bed with the hidden truth
# set exactly to Table II (spread 0): the procedure starts from k_c = 1.25e7 N/m (25 % off)
# and c_c from eq. 2, measures the rest (1 % instrument noise), tunes k_c and c_c, and must
# give back the Table II values.
defaults:
  - /task@params: cam_identify
  - _self_
task: cam_identify
params: {}
cases:
  - {label: "Table II truth, 1% noise", spread: 0.0, k_c_start: 1.25e+7, noise_level: 0.01,
     n_tuned: 2}
paper:
  - {case: "Table II truth, 1% noise", column: k_c_identified, paper: 1.0e+7, unit: N/m,
     rtol: 0.05, source: "Table II", note: "tuned (non-measurable)"}
  - {case: "Table II truth, 1% noise", column: m_f_identified, paper: 0.325, unit: kg,
     rtol: 0.01, source: "Table II", note: "weighed"}
  - {case: "Table II truth, 1% noise", column: k_s_identified, paper: 235.0, unit: N/m,
     rtol: 0.05, source: "Table II", note: "static load-deflection"}
  - {case: "Table II truth, 1% noise", column: c_rfs_identified, paper: 10.0, unit: N*s/m,
     rtol: 0.10, source: "Table II", note: "free decay, log decrement (exact form)"}
  - {case: "Table II truth, 1% noise", column: k_T_identified, paper: 5.0e+4, unit: N*m/rad,
     rtol: 0.05, source: "Table II", note: "static torsion"}
  - {case: "Table II truth, 1% noise", column: J_c_identified, paper: 3.76e-3, unit: kg*m^2,
     rtol: 0.05, source: "Table II", note: "k_T / omega_n^2 of the torsional free decay"}
  - {case: "Table II truth, 1% noise", column: delta_final, paper: 0.2, unit: m/s^2,
     atol: 0.1, source: "sec. 6.2", note: "paper: measured signal; ours: virtual, noise-floor bound"}
