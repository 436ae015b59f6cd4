# Nightly reference cases of the robot design beyond the headline study: the min-max
# scalarisation and a small NSGA-II front (Pareto table rows).
defaults:
  - /task@params: robot_design
  - _self_
cases:
  - {label: "min-max, equal weights", mode: scalarized, scalarization: min_max}
  - {label: "small Pareto front", mode: pareto, pop_size: 40, n_gen: 10, seed: 5}
