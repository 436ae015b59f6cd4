# Shooting-node sweep (issue 4, experiment orbit_nodes): N in {4, 8, 16, 32, 64} phases of one
# element, p = 3, for each transfer type; scalars J, max defect, violation, NLP size, outer/inner
# iterations (the pipeline records wall time). Paper claim to check: hundreds of variables.
# The last two cases run on the nonlinear model (eq. 4, issue 15) with the replay through
# DOP853 on: cost (J_N2s, J_linearisation_rel) and replay accuracy (nonlinear_miss_m, the
# miss of the optimal control flown on eq. 4; 4 RK4 steps per element, so the RK4 error
# falls like N^-4) against N.
defaults:
  - /task@params: orbit_transfer
  - _self_
params: {n_elements: 1, nonlinear_check: false}
cases:
  - {label: "circular tilt 0-30", grid: {n_phases: [4, 8, 16, 32, 64]}}
  - {label: "circular tilt 0-35 active", incl1_deg: 35.0, grid: {n_phases: [4, 8, 16, 32, 64]}}
  - {label: "eccentric tilt 0-30", model: ltv, ref_a_m: 26570.0e+3, ref_e: 0.7, rk4_steps: 16,
     grid: {n_phases: [4, 8, 16, 32, 64]}}
  - {label: "circular initialisation", start_kind: point, grid: {n_phases: [4, 8, 16, 32, 64]}}
  - {label: "eccentric initialisation", start_kind: point, model: ltv, ref_a_m: 26570.0e+3,
     ref_e: 0.7, rk4_steps: 16, grid: {n_phases: [4, 8, 16, 32, 64]}}
  - {label: "circular size x10", rho0_m: 10.0, rho1_m: 100.0, incl1_deg: 0.0,
     grid: {n_phases: [4, 8, 16, 32, 64]}}
  - {label: "eccentric size x10", rho0_m: 10.0, rho1_m: 100.0, incl1_deg: 0.0, model: ltv,
     ref_a_m: 26570.0e+3, ref_e: 0.7, rk4_steps: 16, grid: {n_phases: [4, 8, 16, 32, 64]}}
  - {label: "circular size x10 four periods", rho0_m: 10.0, rho1_m: 100.0, incl1_deg: 0.0,
     revolutions: 4.0, grid: {n_phases: [4, 8, 16, 32, 64]}}
  - {label: "nonlinear circular tilt 0-30", model: nonlinear, nonlinear_check: true,
     grid: {n_phases: [4, 8, 16, 32, 64]}}
  - {label: "nonlinear circular tilt 0-35 active", model: nonlinear, incl1_deg: 35.0,
     nonlinear_check: true, grid: {n_phases: [4, 8, 16, 32, 64]}}
