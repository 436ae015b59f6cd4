# Headline cases of the low-thrust relative orbit transfer paper (sec. 4, figs 6-10) on a modest
# grid (N = 8 phases x M = 2 elements, p = 3: 256 NLP variables) so that the whole study runs in
# well under a minute on 2 cores. The full-resolution runs are in experiment orbit_paper.
# The paper prints no numerical results (only plots); the rows below compare with the figures
# quoted in issue 4 ("for a feel of scale") and with the paper's explicit claims (2 mN limit,
# "hundreds of variables"). Eccentric cases use 16 RK4 steps per element (RK4 in true anomaly
# needs finer steps near apocentre: see test_eccentric_transfer_rk4_order...).
defaults:
  - /task@params: orbit_transfer
  - _self_
task: orbit_transfer
params: {}
cases:
  - {label: "fig6 circular tilt 0-30 deg"}
  - {label: "fig6 circular tilt 0-35 deg (limit active)", incl1_deg: 35.0}
  - {label: "circular tilt 0-45 deg (infeasible)", incl1_deg: 45.0, nonlinear_check: false}
  - {label: "fig7 eccentric tilt 0-30 deg", model: ltv, ref_a_m: 26570.0e+3, ref_e: 0.7,
     rk4_steps: 16}
  - {label: "fig8 circular initialisation", start_kind: point}
  - {label: "fig8 eccentric initialisation", start_kind: point, model: ltv,
     ref_a_m: 26570.0e+3, ref_e: 0.7, rk4_steps: 16}
  - {label: "fig9 circular size x10", rho0_m: 10.0, rho1_m: 100.0, incl0_deg: 0.0,
     incl1_deg: 0.0}
  - {label: "fig9 eccentric size x10", rho0_m: 10.0, rho1_m: 100.0, incl0_deg: 0.0,
     incl1_deg: 0.0, model: ltv, ref_a_m: 26570.0e+3, ref_e: 0.7, rk4_steps: 16}
  - {label: "fig10 circular size x10 four periods", rho0_m: 10.0, rho1_m: 100.0,
     incl1_deg: 0.0, revolutions: 4.0, n_phases: 16}
  - {label: "fig10 four periods with the issue's 0.17 mN", rho0_m: 10.0, rho1_m: 100.0,
     incl1_deg: 0.0, revolutions: 4.0, n_phases: 16, thrust_max_N: 0.17e-3,
     nonlinear_check: false}
paper:
  - {case: "fig6 circular tilt 0-30 deg", column: thrust_peak_N, paper: 1.8e-3, unit: N,
     rtol: 0.05, source: "issue 4 (scale figure)",
     note: "'about 1.8 mN' unconstrained minimum-energy peak; limit inactive"}
  - {case: "fig6 circular tilt 0-30 deg", column: J_N2s, paper: 0.0104909, unit: "N^2 s",
     rtol: 5.0e-3, source: "issue 4 test: analytic Gramian optimum of CW",
     note: "closed-form minimum energy (not a paper number); our J within 0.5 %"}
  - {case: "circular tilt 0-45 deg (infeasible)", column: thrust_peak_gramian_N, paper: 3.2e-3,
     unit: N, rtol: 0.05, source: "issue 4 (scale figure)",
     note: "'about 3.2 mN'; with 2 mN the tilt cannot be done in one period (status infeasible:
       bang-bang z thrust grows the z amplitude by at most 80.6 m < 100 m)"}
  - {case: "fig6 circular tilt 0-35 deg (limit active)", column: thrust_peak_N, paper: 2.0e-3,
     unit: N, rtol: 1.0e-4, source: "paper sec. 4, eq. 37",
     note: "limit binds (unconstrained optimum: 2.21 mN); the barrier optimum sits ~1e-5 inside"}
  - {case: "fig9 circular size x10", column: thrust_peak_N, paper: 1.1e-3, unit: N, rtol: 0.05,
     source: "issue 4 (scale figure)", note: "'about 1.1 mN' growing a 10 m orbit to 100 m"}
  - {case: "fig10 circular size x10 four periods", column: thrust_peak_N, paper: 0.17e-3,
     unit: N, rtol: 0.10, source: "issue 4 (scale figure)",
     note: "NOT reproduced, and not reproducible: the minimum-energy optimum (Gramian, and ours)
       peaks at 0.284 mN, and NO control can grow 10 -> 100 m in four periods with a peak below
       0.2305 mN (minimum-norm duality, row below); the 0.17 mN-limited case is infeasible"}
  - {case: "fig10 circular size x10 four periods", column: thrust_peak_min_N, paper: 2.3045e-4,
     unit: N, rtol: 2.0e-3, source: "closed form: m drho n / (T (4/pi) E(3/4)), our derivation",
     note: "smallest peak of any control (Gauss in-plane amplitude rate |g| = sqrt(1+3cos^2)/n
       averaged over whole periods); ours from the dual problem on the CW transition matrix"}
  - {case: "fig10 four periods with the issue's 0.17 mN", column: status, paper: infeasible,
     source: "minimum-norm duality: 0.17 mN < 0.2305 mN",
     note: "the barrier (with restoration) agrees: no feasible point with |u| <= 0.17 mN"}
  - {case: "circular tilt 0-45 deg (infeasible)", column: thrust_peak_min_N, paper: 2.4812e-3,
     unit: N, rtol: 2.0e-3, source: "closed form: m dz n pi / (2 T) (bang-bang z thrust)",
     note: "2 mN < 2.48 mN: the 45 deg tilt in one period is impossible for any control"}
  - {case: "fig6 circular tilt 0-30 deg", column: n_nlp_variables, paper: 500, unit: "1",
     atol: 400, source: "paper conclusions", note: "'hundreds of variables' (100-900)"}
