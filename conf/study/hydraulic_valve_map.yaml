# Valve map of the circuit (paper sec. 5): Q_n1 x XSV x a_St = 20 x 21 x 11 = 4620 operating
# points, each solved by all four solvers (18480 cases). Covers VLP open/shut, RQ2
# regulating/idle, SV centred / either direction, St shut.
defaults:
  - /task@params: hydraulic_circuit
  - _self_
grid:
  Q_n1: {start: 1.25e-4, stop: 2.5e-3, num: 20}     # m^3/s
  XSV: {start: -5.0e-4, stop: 5.0e-4, num: 21}      # m (= -XSVM .. XSVM)
  a_St: {start: 0.0, stop: 1.0, num: 11}            # 1
  solver: [pseudo_dynamic, pseudo_transient, newton_hybr, newton_lm]
