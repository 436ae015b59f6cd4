# Headline cases of the seed paper section 5 (figures 14-23), solved with the paper's
# pseudo-dynamic method. With the SV centred (XSV = 0) the nodes A and B hang on the leakage
# and the A-B line only, so their capacities are chosen for that case (paper sec. 3: the c_i
# are selected with respect to dt for the convergence rate): c_A = c_B = 1e-13 m^3/Pa keeps
# the Gershgorin bound of dt C^-1 J at 1.5 (< 2) and needs ~3e3 steps instead of the ~3e4
# of the map-wide defaults (which converge too, see tests and the valve map).
defaults:
  - /task@params: hydraulic_circuit
  - _self_
task: hydraulic_circuit
params: {}
cases:
  - {label: "fig14-15 SV shut, St shut", Q_n1: 1.0e-3, XSV: 0.0, a_St: 0.0,
     c_A: 1.0e-13, c_B: 1.0e-13}
  - {label: "fig16-17 SV open, St shut", Q_n1: 1.0e-3, XSV: 5.0e-4, a_St: 0.0}
  - {label: "fig18-19 SV shut, St open", Q_n1: 1.0e-3, XSV: 0.0, a_St: 1.0,
     c_A: 1.0e-13, c_B: 1.0e-13}
  - {label: "fig20-21 SV open, St open", Q_n1: 1.0e-3, XSV: 5.0e-4, a_St: 1.0}
  - {label: "fig22-23 Q_n1=2 l/s", Q_n1: 2.0e-3, XSV: 5.0e-4, a_St: 1.0}
paper:
  - {case: "fig14-15 SV shut, St shut", column: Q_vlp, paper: 1.0e-3, unit: m^3/s,
     rtol: 1.0e-2, source: "sec. 5, figs 14-15", note: "all pump flow through the VLP (ours: minus 0.7 % SV null leakage)"}
  - {case: "fig14-15 SV shut, St shut", column: Q_st, paper: 0.0, unit: m^3/s, atol: 1.0e-12,
     source: "sec. 5, figs 14-15", note: "St shut"}
  - {case: "fig16-17 SV open, St shut", column: vlp_open, paper: true, unit: "",
     source: "sec. 5, figs 16-17", note: "SV takes only part of the flow"}
  - {case: "fig18-19 SV shut, St open", column: Q_vlp, paper: 0.0, unit: m^3/s, atol: 1.0e-12,
     source: "sec. 5, figs 18-19", note: "p_n1 below p*, VLP shut"}
  - {case: "fig18-19 SV shut, St open", column: rq2_regulating, paper: false, unit: "",
     source: "sec. 5, figs 18-19", note: "1 l/s below the RQ2 setting"}
  - {case: "fig18-19 SV shut, St open", column: Q_st, paper: 1.0e-3, unit: m^3/s,
     rtol: 1.0e-2, source: "sec. 5, figs 18-19", note: "all flow through RQ2-St (ours: minus 0.3 % SV null leakage)"}
  - {case: "fig20-21 SV open, St open", column: Q_vlp, paper: 0.0, unit: m^3/s, atol: 1.0e-12,
     source: "sec. 5, figs 20-21", note: "flow split between SV and St, no VLP action"}
  - {case: "fig22-23 Q_n1=2 l/s", column: vlp_open, paper: true, unit: "",
     source: "sec. 5, figs 22-23", note: "the VLP drains part of the 2 l/s"}
