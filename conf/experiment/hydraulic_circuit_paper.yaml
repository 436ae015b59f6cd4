# @package _global_
# Circuit of the seed paper sec. 5: the five figure cases (paper method, paper table) and
# the same cases with every solver.
defaults:
  - /study@studies.circuit_paper: hydraulic_circuit_paper
  - /study@studies.circuit_solvers: hydraulic_circuit_solvers
