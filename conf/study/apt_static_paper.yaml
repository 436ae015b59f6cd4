# Headline cases of the APT static calculations (paper section 4, figs. 5-8).
defaults:
  - /task@params: apt_static
  - _self_
cases:
  - {label: "design 3deg 13m/s", v: 13.0, alpha_deg: 3.0}     # figs. 6-7 design point
  - {label: "fig5 10m/s no slip", v: 10.0, alpha_deg: 0.0}    # fig. 5 power terms
  - {label: "fig5 20m/s no slip", v: 20.0, alpha_deg: 0.0}    # fig. 5 end of axis
  - {label: "slip 2% 13m/s", v: 13.0, alpha_deg: 0.0, s: 0.02}  # eq. 7 vs motor
  - {label: "fig8 5m/s full power", v: 5.0, alpha_deg: 0.0}   # fig. 8 arm force
# Kinds: P_mot = 220 kW is fitted to the paper's 13 m/s (every other coefficient is chosen),
# so the design-point rows are calibrated or follow from the same energy balance.
paper:
  - {case: "design 3deg 13m/s", column: v_max, paper: 13.0, unit: m/s, rtol: 0.05,
     kind: calibrated, source: "sec. 4, text on fig. 6 ('about 13 m/s')",
     note: "fitted: P_mot = 220 kW makes eta_t P_mot = A v + B v^3 give 13 m/s at 3 deg"}
  - {case: "design 3deg 13m/s", column: alpha_max_deg, paper: 3.0, unit: deg, atol: 0.2,
     kind: by_construction, source: "sec. 4, text on fig. 6 (3 deg design target)",
     note: "eq. 9 is the energy balance of eqs. 10-15 solved for alpha: the round trip of the calibrated v_max"}
  - {case: "design 3deg 13m/s", column: lateral_acceleration, paper: 16.9, unit: m/s^2,
     rtol: 1.0e-9, kind: by_construction,
     source: "not in the paper: v^2/R at 13 m/s and R = 10 m; sec. 3 states only a_y > 1.5 g (14.71 m/s^2) on a 20 m facility",
     note: "identity a_y = v^2 / R (eq. 3); above the paper's 1.5 g, as it says"}
# Qualitative statements (rolling > aero over 0-20 m/s; eq. 7 at s = 2 % exceeds the motor
# while eq. 6 at 3 deg fits in it) are asserted in tests/tasks/apt/test_apt_static.py.
