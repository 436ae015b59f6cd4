# @package _global_
# Valve map of the circuit (sec. 5), all solvers, solved as whole numpy arrays per solver.
defaults:
  - override /parallel: vectorized
  - /study@studies.valve_map: hydraulic_valve_map
record: false
