# Nightly reference sweep of the APT static calculations, including speeds the motor cannot
# sustain at large sideslip (status infeasible).
defaults:
  - /task@params: apt_static
  - _self_
grid:
  v: [0.0, 5.0, 13.0, 20.0]           # m/s
  alpha_deg: [0.0, 3.0, 6.0]          # deg
