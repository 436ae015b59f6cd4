# The five figure cases of section 5, each crossed with every solver (capacities as in
# hydraulic_circuit_paper).
defaults:
  - /task@params: hydraulic_circuit
  - _self_
cases:
  - {label: "fig14-15", Q_n1: 1.0e-3, XSV: 0.0, a_St: 0.0, c_A: 1.0e-13, c_B: 1.0e-13, grid: &solvers {solver: [pseudo_dynamic, pseudo_transient, newton_hybr, newton_lm]}}
  - {label: "fig16-17", Q_n1: 1.0e-3, XSV: 5.0e-4, a_St: 0.0, grid: *solvers}
  - {label: "fig18-19", Q_n1: 1.0e-3, XSV: 0.0, a_St: 1.0, c_A: 1.0e-13, c_B: 1.0e-13, grid: *solvers}
  - {label: "fig20-21", Q_n1: 1.0e-3, XSV: 5.0e-4, a_St: 1.0, grid: *solvers}
  - {label: "fig22-23", Q_n1: 2.0e-3, XSV: 5.0e-4, a_St: 1.0, grid: *solvers}
