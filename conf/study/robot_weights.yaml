# Objective weights x link-length bounds (experiment robot_weights): the scalarised optimum
# (SLSQP, weighted sum) for 7 weight vectors crossed with 3 upper link-length bounds
# (eq. 3), 21 cases, ~3-20 s each. Weight vectors: equal; reach emphasised 5x and 20x;
# mass, stiffness (f3-f5), time and safety emphasised 5x each.
defaults:
  - /task@params: robot_design
  - _self_
task: robot_design
params: {mode: scalarized}
grid:
  weights:
    - [1, 1, 1, 1, 1, 1, 1]
    - [5, 1, 1, 1, 1, 1, 1]
    - [20, 1, 1, 1, 1, 1, 1]
    - [1, 5, 1, 1, 1, 1, 1]
    - [1, 1, 5, 5, 5, 1, 1]
    - [1, 1, 1, 1, 1, 5, 1]
    - [1, 1, 1, 1, 1, 1, 5]
  L_max: [0.35, 0.50, 0.70]    # m, upper link-length bound (eq. 3)
