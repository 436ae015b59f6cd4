# Beyond the paper: the scalarised problem is multimodal (SLSQP from the Table I start,
# trust-constr and SLSQP with finite-difference gradients end at different KKT points).
# Eight seeded starts within the bounds, best feasible KKT point kept: equal weights and the
# min-max scalarisation. ~20-60 s a case.
defaults:
  - /task@params: robot_design
  - _self_
params: {mode: scalarized, n_starts: 8, seed: 1}
cases:
  - {label: "equal weights, 8 starts"}
  - {label: "min-max, 8 starts", scalarization: min_max}
