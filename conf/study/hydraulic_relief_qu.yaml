# Q_u sweep of the simplified system (paper sec. 4): fine grid from -3 to 7 l/s, 0.05 l/s step
# (201 cases), pseudo-dynamic solver. The paper's own cases are in hydraulic_relief_paper.
defaults:
  - /task@params: hydraulic_relief
  - _self_
grid:
  Q_u: {start: -3.0e-3, stop: 7.0e-3, num: 201}   # m^3/s
