# Nightly reference sweep of the orbit transfer: shooting node counts on the inactive and the
# active thrust-limit cases, the segment-integration modes (all must give the same J), the
# scipy SQP engines against the default Newton engine, the feasibility-restoration path
# (45 deg tilt with 1 % more thrust than the smallest feasible peak U* = 2.481 mN; the
# superlinear weight rule needs restoration there, the default adaptive rule does not), the
# paper's barrier alone at 0 -> 38 deg, the paper's Lagrange p=3 controls (overshoot between
# nodes: not_converged), and the ground-projection size reading over four periods; on the
# nonlinear model (eq. 4, replay on): the circular and the eccentric headline transfers,
# the active limit, the segment modes (the same bits in each), and J2 on both references.
defaults:
  - /task@params: orbit_transfer
  - _self_
params: {n_elements: 1, nonlinear_check: false}
cases:
  - {label: "tilt 0-30 nodes", grid: {n_phases: [4, 16]}}
  - {label: "tilt 0-35 active nodes", incl1_deg: 35.0, grid: {n_phases: [4, 16]}}
  - {label: "tilt 0-30 segment modes", grid: {segment_mode: [sequential, threads, vectorized]}}
  - {label: "tilt 0-35 active engines", incl1_deg: 35.0, n_phases: 4,
     grid: {sqp_engine: [slsqp, trust-constr]}}
  - {label: "tilt 0-45 at 1.01 U* (restoration)", incl1_deg: 45.0, thrust_max_N: 2.506e-3,
     barrier_update: superlinear}
  - {label: "tilt 0-45 at 1.01 U* (adaptive weights)", incl1_deg: 45.0, thrust_max_N: 2.506e-3}
  - {label: "tilt 0-38 barrier alone", incl1_deg: 38.0, n_elements: 2, restoration: false,
     initial_guess: unconstrained}
  - {label: "tilt 0-35 Lagrange p=3", incl1_deg: 35.0, n_elements: 2,
     control_basis: lagrange_gauss, control_nodes: 3}
  - {label: "ground projection 10-100 m four periods", size_measure: ground_projection_radius,
     rho0_m: 10.0, rho1_m: 100.0, revolutions: 4.0, n_phases: 16}
  - {label: "nonlinear tilt 0-30", model: nonlinear, n_elements: 2, nonlinear_check: true,
     grid: {segment_mode: [auto, vectorized, sequential, threads]}}
  - {label: "nonlinear tilt 0-35 active", model: nonlinear, n_elements: 2, incl1_deg: 35.0,
     nonlinear_check: true}
  - {label: "nonlinear eccentric tilt 0-30", model: nonlinear, n_elements: 2,
     ref_a_m: 26570.0e+3, ref_e: 0.7, rk4_steps: 64, nonlinear_check: true}
  - {label: "nonlinear J2 tilt 0-30", model: nonlinear, n_elements: 2, j2: true,
     nonlinear_check: true}
  - {label: "nonlinear J2 eccentric tilt 0-30", model: nonlinear, n_elements: 2, j2: true,
     ref_a_m: 26570.0e+3, ref_e: 0.7, rk4_steps: 32, nonlinear_check: true}
