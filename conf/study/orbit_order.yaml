# Elements per phase M and control representation on the circular 0 -> 35 deg tilt (limit
# active) with N = 8 phases: how J, the flown peak (thrust_peak_N, dense) against the node peak
# (thrust_peak_nodes_N), NLP size and iterations change. Lagrange polynomials on p Gauss nodes
# (paper eq. 25-27, order p-1) bound the thrust only at the nodes: p >= 3 overshoots 2 mN
# between nodes and those cases end not_converged; p = 1 (constant) and piecewise-linear
# controls bound it everywhere.
defaults:
  - /task@params: orbit_transfer
  - _self_
params: {incl1_deg: 35.0, n_phases: 8, nonlinear_check: false}
cases:
  - {label: "lagrange_gauss", control_basis: lagrange_gauss,
     grid: {n_elements: [1, 2, 4], control_nodes: [1, 2, 3, 4]}}
  - {label: "piecewise_linear", grid: {n_elements: [1, 2, 4]}}
