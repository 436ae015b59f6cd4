# Headline cases of the seed paper section 4 (figures 3-10), pseudo-dynamic solver.
# Figures 9-10 do not state their backflows in the text; -2 l/s (p_C1 < p_S) and -3 l/s
# (p_C1 > p_S, Q_st reversed) show the two regimes the paper describes.
defaults:
  - /task@params: hydraulic_relief
  - _self_
cases:
  - {label: "fig3 Q_u=0", Q_u: 0.0}
  - {label: "fig4 Q_u=0.5 l/s", Q_u: 0.5e-3}
  - {label: "fig5 Q_u=2.5 l/s", Q_u: 2.5e-3}
  - {label: "fig6 Q_u=5.95 l/s", Q_u: 5.95e-3}
  - {label: "fig7 Q_u=7 l/s", Q_u: 7.0e-3}
  - {label: "fig8 Q_u=-0.5 l/s", Q_u: -0.5e-3}
  - {label: "fig9 Q_u=-2 l/s", Q_u: -2.0e-3}
  - {label: "fig10 Q_u=-3 l/s", Q_u: -3.0e-3}
# Kinds (see pipeline/paper_table.py): the paper publishes p_S = 30 MPa and p* = 20 MPa only;
# three unknowns of ours (St's RL_st, RQ_st and the VLP spring KRV) are fitted to its three
# numbers (p_C1 = 23 MPa and Q_st = 1.4 l/s of fig. 3, the 5.95 l/s limit of fig. 6), so those
# rows are calibrated. The regimes of figs 5 and 10 are the paper's, but XRVM and the
# fig. 10 backflow are ours (chosen so that St reverses).
paper:
  - {case: "fig3 Q_u=0", column: p_C1, paper: 23.0e+6, unit: Pa, rtol: 0.02, kind: calibrated,
     source: "sec. 4, text on fig. 3 ('about 23 MPa')",
     note: "fitted: RL_st, RQ_st (St through 1.4 l/s at 7 MPa) and KRV (VLP drains 1.4 l/s at 23 MPa)"}
  - {case: "fig3 Q_u=0", column: Q_st, paper: 1.4e-3, unit: m^3/s, rtol: 0.02, kind: calibrated,
     source: "sec. 4, text on fig. 3 ('about 1,4 l/s')",
     note: "fitted with the same three unknowns RL_st, RQ_st, KRV"}
  - {case: "fig3 Q_u=0", column: Q_vlp, paper: 1.4e-3, unit: m^3/s, rtol: 0.02,
     kind: by_construction,
     source: "sec. 4, text on fig. 3 (Q_vlp asymptotically equal to Q_st)",
     note: "continuity Q_st = Q_u + Q_vlp at Q_u = 0, with the calibrated Q_st"}
  - {case: "fig5 Q_u=2.5 l/s", column: Q_vlp, paper: 0.0, unit: m^3/s, atol: 1.0e-9,
     kind: qualitative, source: "sec. 4, text on fig. 5 (VLP drains no flow)",
     note: "regime: p_C1 below p*, VLP shut (atol small against the 2.5 l/s of St); the St characteristic between the fitted points 1.4 and 5.95 l/s decides it"}
  - {case: "fig5 Q_u=2.5 l/s", column: Q_st, paper: 2.5e-3, unit: m^3/s, rtol: 1.0e-6,
     kind: by_construction, source: "sec. 4, text on fig. 5 (Q_u exactly equal to the St flow)",
     note: "continuity with the VLP shut: Q_st = Q_u, an input"}
  - {case: "fig6 Q_u=5.95 l/s", column: p_C1, paper: 1.0e+3, unit: Pa, atol: 1.0e+3,
     kind: calibrated,
     source: "not in the paper: 1 kPa is our vapour pressure p_vap; sec. 4, fig. 6 says only that 5.95 l/s is the limit at which p_C1 reaches the vapour pressure",
     note: "fitted: RL_st and RQ_st put the cavitation limit at 5.95 l/s (dp = p_S - p_vap there)"}
  - {case: "fig7 Q_u=7 l/s", column: cavitating, paper: true, unit: "", kind: by_construction,
     source: "sec. 4, text on fig. 7 (cavitation downstream of St)",
     note: "Q_u = 7 l/s is above the limit calibrated to 5.95 l/s, so it must cavitate"}
  - {case: "fig7 Q_u=7 l/s", column: Q_u_delivered, paper: 5.95e-3, unit: m^3/s, rtol: 1.0e-3,
     kind: calibrated, source: "sec. 4, text on figs 6-7 (5.95 l/s is the limit flow)",
     note: "St passes at most the limit flow, fitted to 5.95 l/s by RL_st, RQ_st; 'delivered' is our reading of the cavitating case"}
  - {case: "fig10 Q_u=-3 l/s", column: st_reversed, paper: true, unit: "", kind: calibrated,
     source: "sec. 4, text on figs 9-10 (p_C1 above p_S, backflow through St)",
     note: "regime chosen, not predicted: XRVM = 0.5 mm saturates the VLP at 2.54 l/s so a 3 l/s backflow (our value; the paper gives none for fig. 10) must reverse St"}
