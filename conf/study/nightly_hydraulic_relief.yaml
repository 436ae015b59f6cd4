# Nightly reference sweep of the simplified hydraulic system: every solver on the paper's
# regimes (backflow with St reversed, VLP open, VLP shut, cavitation limit, cavitating) and
# an explicit step beyond the c/dt stability limit (status not_converged, by design).
defaults:
  - /task@params: hydraulic_relief
  - _self_
cases:
  - {label: "explicit step too large", Q_u: 0.0, dt: 1.0e-2}   # dt L/C ~ 7.3 > 2
grid:
  Q_u: [-3.0e-3, -0.5e-3, 0.0, 2.5e-3, 5.95e-3, 7.0e-3]          # m^3/s
  solver: [pseudo_dynamic, pseudo_transient, newton_hybr, newton_lm]
