# Pareto front of the 7 normalised objectives (pymoo NSGA-II, 40 x 30, seeded) with the
# equal-weight scalarised optimum located on it (distance, dominance count), ~60 s a case.
defaults:
  - /task@params: robot_design
  - _self_
task: robot_design
params: {mode: pareto}
cases:
  - {label: "seed 1", seed: 1}
  - {label: "seed 2", seed: 2}
