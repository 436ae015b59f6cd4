# Headline cases of the APT trolley multibody model (paper section 5, figs. 10-17).
# Flat-road cases start in their static equilibrium and stay there (cheap), except the
# fig. 11 ones, which start unsteered and ramp the tie rod in 1 s (time history of the tie-rod
# force); the sine-road cases integrate 6 s of settling plus 3 profile periods.
# Every case also reports the central-shaft torques of the four-trolley facility (fig. 14:
# shaft_torque_* scalars, series shaft/torque); the paper shows fig. 14 without numbers, so
# there are no paper rows for it. The closed-track case (25 whole wavelengths round the 20 m
# circle, 2.513 m instead of 2.5 m) shows how the four arms' phases cancel the drive-torque
# fluctuation. The tyre reaction acts along the road normal (profile_slope_force, default
# true); one case repeats fig. 15-16 with the vertical tyre force only (the task-version-2
# model) to show what the slope force does to the shaft torques. About 6 s in all on one core.
defaults:
  - /task@params: apt_trolley
  - _self_
cases:
  - {label: "fig10 flat 3deg"}                                        # default case
  - {label: "fig11 sideslip 1deg", sideslip_deg: 1.0, steer_ramp_time: 1.0}
  - {label: "fig11 sideslip 2deg", sideslip_deg: 2.0, steer_ramp_time: 1.0}
  - {label: "fig11 sideslip 4deg", sideslip_deg: 4.0, steer_ramp_time: 1.0}
  - {label: "fig11 sideslip 6deg", sideslip_deg: 6.0, steer_ramp_time: 1.0}
  - {label: "fig12 K=1e6", K_b: 1.0e+6, rail_misalignment: 2.0e-4}
  - {label: "fig12 K=1e7", K_b: 1.0e+7, rail_misalignment: 2.0e-4}
  - {label: "fig12 K=1e8", K_b: 1.0e+8, rail_misalignment: 2.0e-4}
  - {label: "fig12 K=1e9", K_b: 1.0e+9, rail_misalignment: 2.0e-4}
  - {label: "fig13 tie rod 5mm", steer_mode: tie_rod, tie_rod_disp: 0.005}
  - {label: "fig13 tie rod 10mm", steer_mode: tie_rod, tie_rod_disp: 0.010}
  - {label: "fig13 tie rod 20mm", steer_mode: tie_rod, tie_rod_disp: 0.020}
  - {label: "fig13 tie rod 30mm", steer_mode: tie_rod, tie_rod_disp: 0.030}
  - {label: "fig15-16 sine left, independent arms", profile: sine_left, sideslip_deg: 0.0}
  - {label: "fig17 sine left, stiff bar", profile: sine_left, sideslip_deg: 0.0,
     bar_stiffness: 5.0e+7}
  - {label: "fig14 sine left, closed track 25 wavelengths", profile: sine_left,
     sideslip_deg: 0.0, wavelength: 2.5132741228718345}          # m, 2 pi R / 25
  - {label: "fig14 sine left, vertical tyre force only", profile: sine_left,
     sideslip_deg: 0.0, profile_slope_force: false}             # no road-slope force
# Kinds: the static loads and the sideslip are inputs; the suspension (k_s, c_s) is fitted to
# the paper's statement that the right wheel is not affected (fig. 16); the arm-force row
# compares two models of ours.
paper:
  - {case: "fig10 flat 3deg", column: Fz_sum_static, paper: 120000.0, unit: N, rtol: 1.0e-9,
     kind: by_construction, source: "sec. 3 (120 kN static load per trolley)",
     note: "vertical equilibrium: the tyres carry W_tot (input), the bearings nothing"}
  - {case: "fig10 flat 3deg", column: Fz_left_static, paper: 60000.0, unit: N, rtol: 0.01,
     kind: by_construction,
     source: "not in the paper: W_tot / 2 from sec. 3 (fig. 10 is a plot, no number in the text)",
     note: "symmetry on a flat road; the 0.1 % left-right difference is the load transfer of the side force"}
  - {case: "fig10 flat 3deg", column: sideslip_static_deg, paper: 3.0, unit: deg, atol: 1.0e-6,
     kind: by_construction, source: "sec. 5, text on fig. 10 (constant 3 deg sideslip)",
     note: "input: the tie-rod travel is solved for the 3 deg target"}
  - {case: "fig10 flat 3deg", column: arm_axial_force_static, paper: 51330.0, unit: N,
     rtol: 0.15, kind: prediction,
     source: "not in the paper: our apt_static eq. 1 at 10 km/h and 3 deg (sec. 2 asks for this MB vs static check)",
     note: "MB model (Fiala tyre) against the linear eq. 2; Fiala is 10 % below it at 3 deg"}
  - {case: "fig15-16 sine left, independent arms", column: Fz_amp_ratio_right_left, paper: 0.0,
     unit: "1", atol: 0.25, kind: calibrated,
     source: "sec. 5, text on fig. 16 (right wheel 'not affected'; read as ratio 0)",
     note: "k_s = 60 kN/m and c_s = 8 kN s/m chosen so the 1.11 Hz excitation lies well above the 0.52 Hz heave mode and the bearings carry the roll moment"}
  - {case: "fig17 sine left, stiff bar", column: Fz_amp_ratio_right_left, paper: 1.0,
     unit: "1", atol: 0.25, kind: qualitative,
     source: "not in the paper: 1 reads 'both wheels oscillate continuously' (sec. 5, fig. 17)",
     note: "regime: with the stiff bar (5e7 N/m, ours) the right wheel oscillates as much as the left"}
