# Headline cases of the APT static calculations (paper section 4, figs. 5-8).
defaults:
  - /task@params: apt_static
  - _self_
task: apt_static
params: {}
cases:
  - {label: "design 3deg 13m/s", v: 13.0, alpha_deg: 3.0}     # figs. 6-7 design point
  - {label: "fig5 10m/s no slip", v: 10.0, alpha_deg: 0.0}    # fig. 5 power terms
  - {label: "fig5 20m/s no slip", v: 20.0, alpha_deg: 0.0}    # fig. 5 end of axis
  - {label: "slip 2% 13m/s", v: 13.0, alpha_deg: 0.0, s: 0.02}  # eq. 7 vs motor
  - {label: "fig8 5m/s full power", v: 5.0, alpha_deg: 0.0}   # fig. 8 arm force
paper:
  - {case: "design 3deg 13m/s", column: v_max, paper: 13.0, unit: m/s, rtol: 0.05,
     source: "sec. 4, fig. 6", note: "3 deg reached at about 13 m/s; calibrated via P_mot"}
  - {case: "design 3deg 13m/s", column: alpha_max_deg, paper: 3.0, unit: deg, atol: 0.2,
     source: "sec. 4, fig. 6", note: "alpha_max(13 m/s); round trip of the same balance"}
  - {case: "design 3deg 13m/s", column: lateral_acceleration, paper: 14.71, unit: m/s^2,
     rtol: 0.2, source: "sec. 3", note: "paper: a_y > 1.5 g on a 20 m facility (inequality)"}
# Qualitative statements (rolling > aero over 0-20 m/s; eq. 7 at s = 2 % exceeds the motor
# while eq. 6 at 3 deg fits in it) are asserted in tests/tasks/apt/test_apt_static.py.
