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
task: apt_trolley
params: {}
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
paper:
  - {case: "fig10 flat 3deg", column: Fz_sum_static, paper: 120000.0, unit: N, rtol: 1.0e-9,
     source: "sec. 3", note: "120 kN static load, carried by the tyres only"}
  - {case: "fig10 flat 3deg", column: Fz_left_static, paper: 60000.0, unit: N, rtol: 0.01,
     source: "sec. 3, fig. 10", note: "half the static load per wheel on a flat road"}
  - {case: "fig10 flat 3deg", column: sideslip_static_deg, paper: 3.0, unit: deg, atol: 1.0e-6,
     source: "fig. 10", note: "tie-rod travel solved for the 3 deg sideslip"}
  - {case: "fig10 flat 3deg", column: arm_axial_force_static, paper: 51330.0, unit: N,
     rtol: 0.15, source: "eq. 1 (apt_static at 10 km/h, 3 deg)",
     note: "MB vs static check the paper asks for; Fiala is 10 % below the linear eq. 2"}
  - {case: "fig15-16 sine left, independent arms", column: Fz_amp_ratio_right_left, paper: 0.0,
     unit: "1", atol: 0.25, source: "fig. 16",
     note: "paper: right wheel not affected (qualitative); ours a small fraction"}
  - {case: "fig17 sine left, stiff bar", column: Fz_amp_ratio_right_left, paper: 1.0,
     unit: "1", atol: 0.5, source: "fig. 17",
     note: "paper: both wheels oscillate continuously (qualitative, same order)"}
