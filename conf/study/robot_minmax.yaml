# Min-max scalarisation (max_i w_i f_i/f_i(start), epigraph form in SLSQP) for the same
# weight vectors as robot_weights, default bounds.
defaults:
  - /task@params: robot_design
  - _self_
params: {mode: scalarized, scalarization: min_max}
grid:
  weights:
    - [1, 1, 1, 1, 1, 1, 1]
    - [5, 1, 1, 1, 1, 1, 1]
    - [20, 1, 1, 1, 1, 1, 1]
    - [1, 5, 1, 1, 1, 1, 1]
    - [1, 1, 5, 5, 5, 1, 1]
    - [1, 1, 1, 1, 1, 5, 1]
    - [1, 1, 1, 1, 1, 1, 5]
