# Pareto front of the 7 normalised objectives (pymoo NSGA-II, population 60 x 60
# generations, seeded) with the equal-weight scalarised optimum located on it (distance in
# front-normalised objective space, number of front members dominating it), ~90 s a case.
# Two seeds show how far a 7-objective NSGA-II front of this budget is from converged.
defaults:
  - /task@params: robot_design
  - _self_
params: {mode: pareto, pop_size: 60, n_gen: 60}
cases:
  - {label: "seed 1", seed: 1}
  - {label: "seed 2", seed: 2}
