# Nightly reference sweep of the five-capacity circuit: a 2 x 3 x 2 corner of the valve map
# (VLP open and shut, SV both ways, St shut and open) with all four solvers. The centred SV
# is left to the paper study, whose capacities are tuned for it.
defaults:
  - /task@params: hydraulic_circuit
  - _self_
grid:
  Q_n1: [1.0e-3, 2.0e-3]              # m^3/s
  XSV: [-5.0e-4, 2.5e-4, 5.0e-4]      # m
  a_St: [0.0, 1.0]                    # 1
  solver: [pseudo_dynamic, pseudo_transient, newton_hybr, newton_lm]
