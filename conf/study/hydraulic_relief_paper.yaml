# Headline cases of the seed paper section 4 (figures 3-10), pseudo-dynamic solver.
# Figures 9-10 do not state their backflows in the text; -2 l/s (p_C1 < p_S) and -3 l/s
# (p_C1 > p_S, Q_st reversed) show the two regimes the paper describes.
defaults:
  - /task@params: hydraulic_relief
  - _self_
task: hydraulic_relief
params: {}
cases:
  - {label: "fig3 Q_u=0", Q_u: 0.0}
  - {label: "fig4 Q_u=0.5 l/s", Q_u: 0.5e-3}
  - {label: "fig5 Q_u=2.5 l/s", Q_u: 2.5e-3}
  - {label: "fig6 Q_u=5.95 l/s", Q_u: 5.95e-3}
  - {label: "fig7 Q_u=7 l/s", Q_u: 7.0e-3}
  - {label: "fig8 Q_u=-0.5 l/s", Q_u: -0.5e-3}
  - {label: "fig9 Q_u=-2 l/s", Q_u: -2.0e-3}
  - {label: "fig10 Q_u=-3 l/s", Q_u: -3.0e-3}
paper:
  - {case: "fig3 Q_u=0", column: p_C1, paper: 23.0e+6, unit: Pa, rtol: 0.02,
     source: "sec. 4, fig. 3", note: "'about 23 MPa'; calibrated operating point"}
  - {case: "fig3 Q_u=0", column: Q_st, paper: 1.4e-3, unit: m^3/s, rtol: 0.02,
     source: "sec. 4, fig. 3", note: "'about 1.4 l/s'; calibrated operating point"}
  - {case: "fig3 Q_u=0", column: Q_vlp, paper: 1.4e-3, unit: m^3/s, rtol: 0.02,
     source: "sec. 4, fig. 3", note: "whole Q_st drained by the VLP"}
  - {case: "fig5 Q_u=2.5 l/s", column: Q_vlp, paper: 0.0, unit: m^3/s, atol: 1.0e-9,
     source: "sec. 4, fig. 5", note: "VLP shut, p_C1 below p*"}
  - {case: "fig5 Q_u=2.5 l/s", column: Q_st, paper: 2.5e-3, unit: m^3/s, rtol: 1.0e-6,
     source: "sec. 4, fig. 5", note: "Q_st = Q_u"}
  - {case: "fig6 Q_u=5.95 l/s", column: p_C1, paper: 1.0e+3, unit: Pa, atol: 1.0e+3,
     source: "sec. 4, fig. 6", note: "limit: p_C1 reaches the vapour pressure (calibrated)"}
  - {case: "fig7 Q_u=7 l/s", column: cavitating, paper: true, unit: "",
     source: "sec. 4, fig. 7", note: "cavitation, Q_u not delivered"}
  - {case: "fig7 Q_u=7 l/s", column: Q_u_delivered, paper: 5.95e-3, unit: m^3/s, rtol: 1.0e-3,
     source: "sec. 4, figs 6-7", note: "St passes at most the limit flow"}
  - {case: "fig10 Q_u=-3 l/s", column: st_reversed, paper: true, unit: "",
     source: "sec. 4, fig. 10", note: "p_C1 above p_S, backflow through St"}
