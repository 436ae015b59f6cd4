# The 8-step identification (paper sec. 5) on virtual LARM test-beds, 1 % instrument noise.
#
# "Table II truth" (method check): the hidden 'real' system is the same fig. 7 model that
# the procedure fits, with its values set exactly to Table II (spread 0); the procedure
# starts from k_c = 1.25e7 N/m (25 % off) and c_c from eq. 2, measures the rest, tunes k_c
# and c_c. Recovering Table II shows that the fit and the estimators work (a
# self-consistency check, kind by_construction), not that the procedure identifies a real
# transmission.
#
# "fig. 2 truth (model gap)": the hidden system is the fig. 2 model (5 dof, Table II cam
# mass, roller-pin gap; chosen element values of conf/task/cam_follower.yaml, series
# stiffness = Table II k_c), the procedure still fits the fig. 7 model. Outputs: the fitted
# k_c against the fig. 2 equivalents (k_c_gap_error_series, k_c_gap_error_modal), the
# calibration error Delta and the prediction error at the 195 rpm hold-out speed.
defaults:
  - /task@params: cam_identify
  - _self_
cases:
  - {label: "Table II truth, 1% noise", spread: 0.0, k_c_start: 1.25e+7, noise_level: 0.01,
     n_tuned: 2}
  - {label: "fig. 2 truth (model gap), 1% noise", truth_model: five_dof_gap, spread: 0.0,
     noise_level: 0.01, n_tuned: 2}
paper:
  - {case: "Table II truth, 1% noise", column: k_c_identified, paper: 1.0e+7, unit: N/m,
     rtol: 0.05, kind: by_construction, source: "Table II (the hidden truth is set to it)",
     note: "method check: tuned (non-measurable); same model as the truth"}
  - {case: "Table II truth, 1% noise", column: m_f_identified, paper: 0.325, unit: kg,
     rtol: 0.01, kind: by_construction, source: "Table II (the hidden truth is set to it)",
     note: "method check: weighed"}
  - {case: "Table II truth, 1% noise", column: k_s_identified, paper: 235.0, unit: N/m,
     rtol: 0.05, kind: by_construction, source: "Table II (the hidden truth is set to it)",
     note: "method check: static load-deflection"}
  - {case: "Table II truth, 1% noise", column: c_rfs_identified, paper: 10.0, unit: N*s/m,
     rtol: 0.10, kind: by_construction, source: "Table II (the hidden truth is set to it)",
     note: "method check: free decay, log decrement (exact form)"}
  - {case: "Table II truth, 1% noise", column: k_T_identified, paper: 5.0e+4, unit: N*m/rad,
     rtol: 0.05, kind: by_construction, source: "Table II (the hidden truth is set to it)",
     note: "method check: static torsion"}
  - {case: "Table II truth, 1% noise", column: J_c_identified, paper: 3.76e-3, unit: kg*m^2,
     rtol: 0.05, kind: by_construction, source: "Table II (the hidden truth is set to it)",
     note: "method check: k_T / omega_n^2 of the torsional free decay"}
  - {case: "Table II truth, 1% noise", column: delta_final, paper: 0.2, unit: m/s^2,
     atol: 0.1, kind: by_construction, source: "sec. 6.2 (Delta = 0.2 m/s^2, used as
     epsilon)", note: "the procedure stops once Delta <= epsilon = 0.2; paper: measured
     signal, ours: virtual, same model"}
  - {case: "fig. 2 truth (model gap), 1% noise", column: k_c_identified, paper: 1.0e+7,
     unit: N/m, rtol: 0.05, kind: calibrated, source: "Table II",
     note: "k_r, k_g of the fig. 2 model chosen so that its series stiffness is 1.04e7 N/m;
     the 2-dof fit finds the modal equivalent (7.9e6, cam mass on the ground spring)"}
  - {case: "fig. 2 truth (model gap), 1% noise", column: accepted, paper: true, unit: "",
     kind: qualitative, source: "sec. 6.2: the fig. 7 model with Table II values is
     validated at 176 rpm with Delta = 0.2 m/s^2 <= epsilon",
     note: "on the virtual fig. 2 bench (chosen stiffnesses) the fig. 7 model stays above
     epsilon: the paper's rule sends the procedure back to step 1; the paper's real bench
     is not our fig. 2 model"}
