# Headline cases of the low-thrust relative orbit transfer paper (sec. 4, figs 6-10) on a modest
# grid (N = 8 phases x M = 2 elements, piecewise-linear thrust: 208 NLP variables) so that the
# whole study runs in well under a minute on 2 cores. The full-resolution runs are in experiment
# orbit_paper. The paper prints NO numerical results (only plots) and no orbit sizes or tilts:
# every size and tilt below is our choice (the 10 -> 100 m of figs 9-10 came with issue 4, the
# paper says only "by ten times"), and no row compares with a number the paper does not print.
# Rows are `qualitative` (a direction or regime the paper states) or `by_construction` (an
# identity or a closed form of ours: checks of the method, not of the paper).
# Figs 9-10 in three readings of the paper's "radius of the ground projection" (size_measure):
# radial amplitude (our first reading), along-track semi-axis, and the circular ground
# projection of fig. 2 (along-track and cross-track amplitudes rho, radial rho/2).
# Eccentric cases use 16 RK4 steps per element (RK4 in true anomaly needs finer steps near
# apocentre: see test_eccentric_transfer_rk4_order...).
defaults:
  - /task@params: orbit_transfer
  - _self_
cases:
  - {label: "fig6 circular tilt 0-30 deg"}
  - {label: "fig6 circular tilt 0-35 deg (limit active)", incl1_deg: 35.0}
  - {label: "tilt 0-35 deg, paper's Lagrange p=3 controls", incl1_deg: 35.0,
     control_basis: lagrange_gauss, control_nodes: 3}
  - {label: "tilt 0-38 deg, barrier alone from the unconstrained start", incl1_deg: 38.0,
     restoration: false, initial_guess: unconstrained, nonlinear_check: false}
  - {label: "tilt 0-38 deg, with restoration from the unconstrained start", incl1_deg: 38.0,
     restoration: true, initial_guess: unconstrained, nonlinear_check: false}
  - {label: "tilt 0-38 deg, Lagrange p=3, barrier alone", incl1_deg: 38.0,
     control_basis: lagrange_gauss, control_nodes: 3, restoration: false,
     initial_guess: unconstrained, nonlinear_check: false}
  - {label: "tilt 0-38 deg, Lagrange p=3, with restoration", incl1_deg: 38.0,
     control_basis: lagrange_gauss, control_nodes: 3, restoration: true,
     initial_guess: unconstrained, nonlinear_check: false}
  - {label: "circular tilt 0-45 deg (infeasible)", incl1_deg: 45.0, nonlinear_check: false}
  - {label: "fig7 eccentric tilt 0-30 deg", model: ltv, ref_a_m: 26570.0e+3, ref_e: 0.7,
     rk4_steps: 16}
  - {label: "fig8 circular initialisation", start_kind: point}
  - {label: "fig8 eccentric initialisation", start_kind: point, model: ltv,
     ref_a_m: 26570.0e+3, ref_e: 0.7, rk4_steps: 16}
  - {label: "fig9 radial amplitude 10-100 m", rho0_m: 10.0, rho1_m: 100.0, incl1_deg: 0.0}
  - {label: "fig9 along-track amplitude 10-100 m", size_measure: along_track_amplitude,
     rho0_m: 10.0, rho1_m: 100.0, incl1_deg: 0.0}
  - {label: "fig9 ground projection radius 10-100 m", size_measure: ground_projection_radius,
     rho0_m: 10.0, rho1_m: 100.0, nonlinear_check: false}
  - {label: "fig9 eccentric along-track extent 10-100 m", size_measure: along_track_amplitude,
     rho0_m: 10.0, rho1_m: 100.0, incl1_deg: 0.0, model: ltv, ref_a_m: 26570.0e+3,
     ref_e: 0.7, rk4_steps: 16}
  - {label: "fig10 radial amplitude 10-100 m four periods", rho0_m: 10.0, rho1_m: 100.0,
     incl1_deg: 0.0, revolutions: 4.0, n_phases: 16}
  - {label: "fig10 along-track amplitude 10-100 m four periods",
     size_measure: along_track_amplitude, rho0_m: 10.0, rho1_m: 100.0, incl1_deg: 0.0,
     revolutions: 4.0, n_phases: 16}
  - {label: "fig10 ground projection radius 10-100 m four periods",
     size_measure: ground_projection_radius, rho0_m: 10.0, rho1_m: 100.0, revolutions: 4.0,
     n_phases: 16}
paper:
  # ---- method checks (by construction: closed forms and the limit itself) ----
  - {case: "fig6 circular tilt 0-30 deg", column: J_N2s, paper: 0.0104909, unit: "N^2 s",
     rtol: 5.0e-3, kind: by_construction,
     source: "not in the paper: CW controllability-Gramian optimum (our closed form)",
     note: "limit inactive: the transcription's J equals the continuous minimum energy to 4e-5"}
  - {case: "fig6 circular tilt 0-35 deg (limit active)", column: thrust_peak_N, paper: 2.0e-3,
     unit: N, rtol: 1.0e-4, kind: by_construction, source: "paper sec. 4, eq. 37: U_MAX = 2 mN",
     note: "the flown thrust (dense sampling, piecewise-linear controls) peaks at the limit it
       is given (unconstrained optimum: 2.21 mN); the barrier optimum sits ~1e-5 inside"}
  - {case: "circular tilt 0-45 deg (infeasible)", column: thrust_peak_min_N, paper: 2.4812e-3,
     unit: N, rtol: 2.0e-3, kind: by_construction,
     source: "not in the paper: closed form m dz n pi / (2 T) (bang-bang z thrust), ours",
     note: "smallest peak of any control; 2 mN < 2.48 mN: the 45 deg tilt in one period is
       impossible for any control, and the case is infeasible"}
  - {case: "fig10 radial amplitude 10-100 m four periods", column: thrust_peak_min_N,
     paper: 2.3045e-4, unit: N, rtol: 2.0e-3, kind: by_construction,
     source: "not in the paper: closed form m drho n / (T (4/pi) E(3/4)), ours",
     note: "smallest peak of any control (Gauss in-plane amplitude rate averaged over whole
       periods); ours from the dual problem on the CW transition matrix"}
  # ---- the paper's explicit statements (qualitative) ----
  - {case: "fig6 circular tilt 0-30 deg", column: n_nlp_variables, paper: 500, unit: "1",
     atol: 400, kind: qualitative, source: "paper conclusions: 'hundreds of variables'",
     note: "reason: the paper states a range, not a number: hundreds = 100-900 variables"}
  - {case: "tilt 0-38 deg, barrier alone from the unconstrained start", column: status,
     paper: ok, kind: qualitative,
     source: "paper sec. 3.2.1 and conclusions: eq. 32 accepts an unfeasible initial guess",
     note: "the paper's barrier (eq. 31-33, restoration off) from the unconstrained optimum
       (peak 2.5 mN > 2 mN) with piecewise-linear controls; restoration_used is false"}
  - {case: "tilt 0-38 deg, Lagrange p=3, barrier alone", column: status, paper: ok,
     kind: qualitative,
     source: "paper sec. 3.2.1 and conclusions: eq. 32 accepts an unfeasible initial guess",
     note: "MISSES with the paper's Lagrange p=3 controls: eq. 32 alone stalls at a violation
       although U* = 1.94 mN < 2 mN (not_converged); with restoration it converges, but the
       quadratic thrust then exceeds 2 mN between nodes (see the next case)"}
  - {case: "fig9 radial amplitude 10-100 m", column: status, paper: ok, kind: qualitative,
     source: "paper sec. 4, fig. 9: a x10 size increase in one period under the 2 mN limit",
     note: "sizes 10 -> 100 m not in the paper (issue text); feasible: U* = 0.92 mN"}
  - {case: "fig9 along-track amplitude 10-100 m", column: status, paper: ok,
     kind: qualitative,
     source: "paper sec. 4, fig. 9: a x10 size increase in one period under the 2 mN limit",
     note: "sizes 10 -> 100 m not in the paper (issue text); feasible: U* = 0.46 mN"}
  - {case: "fig9 ground projection radius 10-100 m", column: status, paper: ok,
     kind: qualitative,
     source: "paper sec. 4, fig. 9: a x10 size increase in one period under the 2 mN limit",
     note: "MISSES in this reading at our 10 -> 100 m (issue text): the smallest peak of any
       control is U* = 2.25 mN > 2 mN (thrust_peak_min_N), so the case is infeasible; the
       paper's unstated sizes must be smaller than 89 m of radius growth per 2 mN"}
  - {case: "fig9 eccentric along-track extent 10-100 m", column: status, paper: ok,
     kind: qualitative, source: "paper sec. 4, fig. 9 (eccentric: tangential extension x10)",
     note: "sizes not in the paper (ours)"}
  - {case: "fig10 radial amplitude 10-100 m four periods", column: thrust_lower_than_one_period,
     paper: true, kind: qualitative,
     source: "paper sec. 4: over longer times 'the required level of thrust could be
       considerably lower'",
     note: "U* over four periods below half of U* over one period (exactly 1/4 on CW)"}
  - {case: "fig10 along-track amplitude 10-100 m four periods",
     column: thrust_lower_than_one_period, paper: true, kind: qualitative,
     source: "paper sec. 4: 'the required level of thrust could be considerably lower'",
     note: "U* over four periods below half of U* over one period"}
  - {case: "fig10 ground projection radius 10-100 m four periods",
     column: thrust_lower_than_one_period, paper: true, kind: qualitative,
     source: "paper sec. 4: 'the required level of thrust could be considerably lower'",
     note: "U* over four periods below half of U* over one period; here the one-period
       transfer is infeasible with 2 mN and the four-period one is not"}
  - {case: "fig10 radial amplitude 10-100 m four periods",
     column: propellant_close_to_one_period, paper: true, kind: qualitative,
     source: "paper sec. 4: 'the fuel consumption will remain almost the same'",
     note: "minimum-energy propellant over four periods within 25 % of one period's (CW
       Gramian optima: equal to 1e-9)"}
  - {case: "fig10 ground projection radius 10-100 m four periods",
     column: propellant_close_to_one_period, paper: true, kind: qualitative,
     source: "paper sec. 4: 'the fuel consumption will remain almost the same'",
     note: "minimum-energy propellant over four periods within 25 % of one period's"}
  - {case: "fig10 radial amplitude 10-100 m four periods", column: status, paper: ok,
     kind: qualitative,
     source: "paper sec. 4, fig. 10: 'optimized imposing thrust level constraints along the
       entire manoeuvre'", note: "sizes 10 -> 100 m not in the paper (issue text)"}
  - {case: "fig10 ground projection radius 10-100 m four periods", column: status, paper: ok,
     kind: qualitative,
     source: "paper sec. 4, fig. 10: 'optimized imposing thrust level constraints along the
       entire manoeuvre'", note: "sizes 10 -> 100 m not in the paper (issue text)"}
