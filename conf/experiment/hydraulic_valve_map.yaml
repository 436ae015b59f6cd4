# @package _global_
# Valve map of the circuit (sec. 5), all solvers, solved as whole numpy arrays per solver
# (run_batch); recordings off for the 18480 cases.
defaults:
  - /study@studies.valve_map: hydraulic_valve_map
  - override /parallel: vectorized
record: false
