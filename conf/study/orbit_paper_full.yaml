# Full-resolution runs of the paper's five transfer types (sec. 4, figs 6-10): N = 16 phases x
# M = 2 elements x p = 3 nodes (512 NLP variables, 230 equality and 96 thrust constraints;
# 32 phases for the four-period case). Same case definitions as orbit_transfer_paper.
defaults:
  - /task@params: orbit_transfer
  - _self_
task: orbit_transfer
params: {n_phases: 16}
cases:
  - {label: "1 circular tilt 0-30 deg (fig6)"}
  - {label: "1 circular tilt 0-35 deg, limit active (fig6)", incl1_deg: 35.0}
  - {label: "1 circular tilt 0-45 deg, infeasible", incl1_deg: 45.0, nonlinear_check: false}
  - {label: "2 eccentric tilt 0-30 deg from pericentre (fig7)", model: ltv,
     ref_a_m: 26570.0e+3, ref_e: 0.7, rk4_steps: 16}
  - {label: "3 circular initialisation (fig8)", start_kind: point}
  - {label: "3 eccentric initialisation (fig8)", start_kind: point, model: ltv,
     ref_a_m: 26570.0e+3, ref_e: 0.7, rk4_steps: 16}
  - {label: "4 circular size x10 (fig9)", rho0_m: 10.0, rho1_m: 100.0, incl1_deg: 0.0}
  # circular ground projection (z = 2x, fig. 2) of radius 10 m -> 100 m: the z amplitude must
  # grow by 90 m, more than the 80.6 m that bang-bang 2 mN thrust achieves in one period
  - {label: "4 circular ground projection radius 10-100 m, infeasible", rho0_m: 5.0,
     rho1_m: 50.0, incl0_deg: 63.434948822922, incl1_deg: 63.434948822922,
     nonlinear_check: false}
  - {label: "4 eccentric tangential extent x10 (fig9)", rho0_m: 10.0, rho1_m: 100.0,
     incl1_deg: 0.0, model: ltv, ref_a_m: 26570.0e+3, ref_e: 0.7, rk4_steps: 16}
  - {label: "5 circular size x10 over four periods (fig10)", rho0_m: 10.0, rho1_m: 100.0,
     incl1_deg: 0.0, revolutions: 4.0, n_phases: 32}
paper:
  - {case: "1 circular tilt 0-30 deg (fig6)", column: thrust_peak_N, paper: 1.8e-3, unit: N,
     rtol: 0.05, source: "issue 4 (scale figure)", note: "'about 1.8 mN'"}
  - {case: "4 circular size x10 (fig9)", column: thrust_peak_N, paper: 1.1e-3, unit: N,
     rtol: 0.05, source: "issue 4 (scale figure)", note: "'about 1.1 mN'"}
  - {case: "5 circular size x10 over four periods (fig10)", column: thrust_peak_N,
     paper: 0.17e-3, unit: N, rtol: 0.10, source: "issue 4 (scale figure)",
     note: "NOT reproduced (ours 0.284 mN = analytic Gramian optimum; no control at all can
       do it below 0.2305 mN, thrust_peak_min_N)"}
  - {case: "5 circular size x10 over four periods (fig10)", column: thrust_peak_min_N,
     paper: 2.3045e-4, unit: N, rtol: 2.0e-3, source: "closed form, our derivation",
     note: "smallest peak thrust of any control: m drho n / (T (4/pi) E(3/4))"}
  - {case: "1 circular tilt 0-30 deg (fig6)", column: n_nlp_variables, paper: 500, unit: "1",
     atol: 400, source: "paper conclusions", note: "'hundreds of variables'"}
