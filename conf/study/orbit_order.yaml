# Elements per phase M and Lagrange polynomial order (p nodes, order p-1) on the circular
# 0 -> 35 deg tilt (limit active) with N = 8 phases: how J, NLP size and iterations change.
defaults:
  - /task@params: orbit_transfer
  - _self_
task: orbit_transfer
params: {incl1_deg: 35.0, n_phases: 8, nonlinear_check: false}
grid:
  n_elements: [1, 2, 4]
  control_nodes: [1, 2, 3, 4]
