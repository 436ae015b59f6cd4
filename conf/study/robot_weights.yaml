# Objective weights x link-length bounds (experiment robot_weights): the scalarised optimum
# (SLSQP, weighted sum) for 7 weight vectors crossed with lower (eq. 4) and upper (eq. 3)
# link-length bounds, 7 x 3 x 2 = 42 cases, ~3-20 s each (~4 min on 2 cores).
# Weight vectors: equal; reach emphasised 5x and 20x; mass, stiffness (f3-f5), time and
# safety emphasised 5x each. A sensitivity sweep: no row compares these optima with the
# paper (its weights are unpublished; the headline optimum uses equal weights a priori).
# Most optima sit near L_min (short links are stiff and slow the tip, which the HIC
# constraint rewards), so L_min is swept too.
defaults:
  - /task@params: robot_design
  - _self_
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
  L_min: [0.05, 0.10, 0.15]    # m, lower link-length bound (eq. 4)
  L_max: [0.35, 0.70]          # m, upper link-length bound (eq. 3)
