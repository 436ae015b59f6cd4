# @package _global_
# 4R SIDEMAR design: objective weights x link-length bounds (scalarised optimum per case),
# plus the min-max scalarisation, multi-start optima and the NSGA-II Pareto front.
defaults:
  - /study@studies.robot_weights: robot_weights
  - /study@studies.robot_minmax: robot_minmax
  - /study@studies.robot_multistart: robot_multistart
  - /study@studies.robot_pareto: robot_pareto
