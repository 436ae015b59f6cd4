# Full-resolution runs of the paper's five transfer types (sec. 4, figs 6-10): N = 16 phases x
# M = 2 elements, piecewise-linear thrust (416 NLP variables, 230 equality and 64 thrust
# constraints; 32 phases for the four-period cases). Same case definitions as
# orbit_transfer_paper (sizes and tilts are ours: the paper prints none), figs 9-10 in the
# three size readings.
defaults:
  - /task@params: orbit_transfer
  - _self_
params: {n_phases: 16}
cases:
  - {label: "1 circular tilt 0-30 deg (fig6)"}
  - {label: "1 circular tilt 0-35 deg, limit active (fig6)", incl1_deg: 35.0}
  - {label: "1 circular tilt 0-38 deg, barrier alone", incl1_deg: 38.0, restoration: false,
     initial_guess: unconstrained, nonlinear_check: false}
  - {label: "1 circular tilt 0-45 deg, infeasible", incl1_deg: 45.0, nonlinear_check: false}
  - {label: "2 eccentric tilt 0-30 deg from pericentre (fig7)", model: ltv,
     ref_a_m: 26570.0e+3, ref_e: 0.7, rk4_steps: 16}
  - {label: "3 circular initialisation (fig8)", start_kind: point}
  - {label: "3 eccentric initialisation (fig8)", start_kind: point, model: ltv,
     ref_a_m: 26570.0e+3, ref_e: 0.7, rk4_steps: 16}
  - {label: "4 circular radial amplitude 10-100 m (fig9)", rho0_m: 10.0, rho1_m: 100.0,
     incl1_deg: 0.0}
  - {label: "4 circular along-track amplitude 10-100 m (fig9)",
     size_measure: along_track_amplitude, rho0_m: 10.0, rho1_m: 100.0, incl1_deg: 0.0}
  - {label: "4 circular ground projection radius 10-100 m (fig9)",
     size_measure: ground_projection_radius, rho0_m: 10.0, rho1_m: 100.0,
     nonlinear_check: false}
  - {label: "4 eccentric along-track extent 10-100 m (fig9)",
     size_measure: along_track_amplitude, rho0_m: 10.0, rho1_m: 100.0, incl1_deg: 0.0,
     model: ltv, ref_a_m: 26570.0e+3, ref_e: 0.7, rk4_steps: 16}
  - {label: "5 circular radial amplitude 10-100 m over four periods (fig10)", rho0_m: 10.0,
     rho1_m: 100.0, incl1_deg: 0.0, revolutions: 4.0, n_phases: 32}
  - {label: "5 circular along-track amplitude 10-100 m over four periods (fig10)",
     size_measure: along_track_amplitude, rho0_m: 10.0, rho1_m: 100.0, incl1_deg: 0.0,
     revolutions: 4.0, n_phases: 32}
  - {label: "5 circular ground projection radius 10-100 m over four periods (fig10)",
     size_measure: ground_projection_radius, rho0_m: 10.0, rho1_m: 100.0, revolutions: 4.0,
     n_phases: 32}
paper:
  - {case: "1 circular tilt 0-35 deg, limit active (fig6)", column: thrust_peak_N,
     paper: 2.0e-3, unit: N, rtol: 1.0e-4, kind: by_construction,
     source: "paper sec. 4, eq. 37: U_MAX = 2 mN",
     note: "the flown thrust (dense sampling) peaks at the limit it is given"}
  - {case: "5 circular radial amplitude 10-100 m over four periods (fig10)",
     column: thrust_peak_min_N, paper: 2.3045e-4, unit: N, rtol: 2.0e-3,
     kind: by_construction,
     source: "not in the paper: closed form m drho n / (T (4/pi) E(3/4)), ours",
     note: "smallest peak thrust of any control"}
  - {case: "1 circular tilt 0-30 deg (fig6)", column: n_nlp_variables, paper: 500, unit: "1",
     atol: 400, kind: qualitative, source: "paper conclusions: 'hundreds of variables'",
     note: "reason: the paper states a range, not a number: hundreds = 100-900 variables"}
  - {case: "1 circular tilt 0-38 deg, barrier alone", column: status, paper: ok,
     kind: qualitative,
     source: "paper sec. 3.2.1 and conclusions: eq. 32 accepts an unfeasible initial guess",
     note: "restoration off, from the unconstrained optimum (violates 2 mN)"}
  - {case: "4 circular ground projection radius 10-100 m (fig9)", column: status, paper: ok,
     kind: qualitative,
     source: "paper sec. 4, fig. 9: a x10 size increase in one period under the 2 mN limit",
     note: "MISSES in this reading at our 10 -> 100 m (issue text): U* = 2.25 mN > 2 mN"}
  - {case: "5 circular ground projection radius 10-100 m over four periods (fig10)",
     column: thrust_lower_than_one_period, paper: true, kind: qualitative,
     source: "paper sec. 4: 'the required level of thrust could be considerably lower'",
     note: "U* over four periods below half of U* over one period"}
