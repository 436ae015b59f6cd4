# Headline cases of the seed paper section 5 (figures 14-23), solved with the paper's
# pseudo-dynamic method. With the SV centred (XSV = 0) the nodes A and B hang on the leakage
# and the A-B line only, so their capacities are chosen for that case (paper sec. 3: the c_i
# are selected with respect to dt for the convergence rate): c_A = c_B = 1e-13 m^3/Pa keeps
# the Gershgorin bound of dt C^-1 J at 1.5 (< 2) and needs ~3e3 steps instead of the ~3e4
# of the map-wide defaults (which converge too, see tests and the valve map).
defaults:
  - /task@params: hydraulic_circuit
  - _self_
cases:
  - {label: "fig14-15 SV shut, St shut", Q_n1: 1.0e-3, XSV: 0.0, a_St: 0.0,
     c_A: 1.0e-13, c_B: 1.0e-13}
  - {label: "fig16-17 SV open, St shut", Q_n1: 1.0e-3, XSV: 5.0e-4, a_St: 0.0}
  - {label: "fig18-19 SV shut, St open", Q_n1: 1.0e-3, XSV: 0.0, a_St: 1.0,
     c_A: 1.0e-13, c_B: 1.0e-13}
  - {label: "fig20-21 SV open, St open", Q_n1: 1.0e-3, XSV: 5.0e-4, a_St: 1.0}
  - {label: "fig22-23 Q_n1=2 l/s", Q_n1: 2.0e-3, XSV: 5.0e-4, a_St: 1.0}
# Kinds: the paper publishes p* and the operating points only; the SV (W_sv, R_ab), the RQ2
# setting (RQ_sm) and the St resistances were chosen so that the five figure cases behave as
# the paper describes (conf/task/hydraulic_circuit.yaml), so the regimes are calibrated and
# the flows follow from continuity.
paper:
  - {case: "fig14-15 SV shut, St shut", column: Q_vlp, paper: 1.0e-3, unit: m^3/s,
     rtol: 1.0e-2, kind: by_construction, source: "sec. 5, text on figs 14-15",
     note: "continuity with SV and St shut: Q_vlp = Q_n1 (input) minus the 0.7 % SV null leakage (G_leak, ours)"}
  - {case: "fig14-15 SV shut, St shut", column: Q_st, paper: 0.0, unit: m^3/s, atol: 1.0e-12,
     kind: by_construction, source: "sec. 5, text on figs 14-15", note: "St shut: a_St = 0 is an input"}
  - {case: "fig16-17 SV open, St shut", column: vlp_open, paper: true, unit: "",
     kind: calibrated, source: "sec. 5, text on figs 16-17",
     note: "W_sv and R_ab fitted so the open SV passes 0.6 l/s at 20 MPa, below the 1 l/s pump flow"}
  - {case: "fig18-19 SV shut, St open", column: Q_vlp, paper: 0.0, unit: m^3/s, atol: 1.0e-12,
     kind: calibrated, source: "sec. 5, text on figs 18-19",
     note: "St resistances RL_st, RQ_st chosen so the RQ2-St branch passes 1 l/s at about 11 MPa < p*"}
  - {case: "fig18-19 SV shut, St open", column: rq2_regulating, paper: false, unit: "",
     kind: calibrated, source: "sec. 5, text on figs 18-19",
     note: "RQ_sm fitted to an RQ2 setting of 1.1 l/s, between the paper's 1 and 2 l/s"}
  - {case: "fig18-19 SV shut, St open", column: Q_st, paper: 1.0e-3, unit: m^3/s,
     rtol: 1.0e-2, kind: by_construction, source: "sec. 5, text on figs 18-19",
     note: "continuity with VLP and SV shut: Q_st = Q_n1 (input) minus 0.3 % SV null leakage"}
  - {case: "fig20-21 SV open, St open", column: Q_vlp, paper: 0.0, unit: m^3/s, atol: 1.0e-12,
     kind: calibrated, source: "sec. 5, text on figs 20-21",
     note: "implied by the St sizing chosen for figs 18-19 (RL_st, RQ_st): the open SV adds a parallel branch, which can only lower p_n1"}
  - {case: "fig22-23 Q_n1=2 l/s", column: vlp_open, paper: true, unit: "", kind: calibrated,
     source: "sec. 5, text on figs 22-23",
     note: "follows from the fitted RQ2 setting (RQ_sm, 1.1 l/s) and SV flow (W_sv, R_ab, 0.6 l/s at 20 MPa): 2 l/s exceeds what the branches pass at p*"}
