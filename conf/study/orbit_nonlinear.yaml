# The paper's headline transfers (sec. 4, figs 6-10) optimised on the nonlinear two-body
# relative dynamics (eq. 4, model: nonlinear; issue 15): same boundary orbits, same grid as
# the headline study (N = 8 phases x M = 2 elements, piecewise-linear thrust), warm-started
# from the same NLP on eq. 4 linearised at the reference (J_linearised_N2s,
# thrust_peak_linearised_N: the linear optimum of this grid). The paper optimises on the
# linear models only (sec. 4: "the linearized relative dynamics presented above has been
# used") and states they are valid for relative states small against the orbit radius
# (sec. 2). Rows below predict how much the linearisation costs: J and the peak thrust of
# the nonlinear optimum relative to the linear one. Tolerances fixed before the runs from
# the size of the neglected terms: the second-order terms of eq. 4 are ~ (3/2) rho/r of the
# linear ones, so |J_nl / J_lin - 1| <= 10 rho / r_p (r_p: reference radius at pericentre,
# rho: the larger orbit size). Eccentric cases use 64 RK4 steps per element (RK4 in time
# near pericentre needs them for a 1 cm replay). Larger formations (1 km, 10 km, with the
# thrust limit scaled like the size so that the same transfer is feasible) show the cost
# growing with rho / r: sizes and limits are ours. The "J2" cases repeat two headline
# transfers with j2: true (Earth's J2 on the reference and the chaser, reference inclined
# 63.4 deg: ref_incl_deg's default); beside the same case without J2 they show what J2 costs
# (J_N2s of the pair; J_linearisation_rel of a J2 case is against the Keplerian linear
# optimum, so it includes J2's share). Their replay flies both spacecraft in the inertial
# frame with J2.
defaults:
  - /task@params: orbit_transfer
  - _self_
params: {model: nonlinear}
cases:
  - {label: "nonlinear fig6 circular tilt 0-30 deg"}
  - {label: "nonlinear fig6 circular tilt 0-35 deg (limit active)", incl1_deg: 35.0}
  - {label: "nonlinear fig7 eccentric tilt 0-30 deg", ref_a_m: 26570.0e+3, ref_e: 0.7,
     rk4_steps: 64}
  - {label: "nonlinear fig8 circular initialisation", start_kind: point}
  - {label: "nonlinear fig8 eccentric initialisation", start_kind: point,
     ref_a_m: 26570.0e+3, ref_e: 0.7, rk4_steps: 64}
  - {label: "nonlinear fig9 radial amplitude 10-100 m", rho0_m: 10.0, rho1_m: 100.0,
     incl1_deg: 0.0}
  - {label: "nonlinear fig9 along-track amplitude 10-100 m",
     size_measure: along_track_amplitude, rho0_m: 10.0, rho1_m: 100.0, incl1_deg: 0.0}
  - {label: "nonlinear fig10 radial amplitude 10-100 m four periods", rho0_m: 10.0,
     rho1_m: 100.0, incl1_deg: 0.0, revolutions: 4.0, n_phases: 16, rk4_steps: 8}
  - {label: "nonlinear tilt 0-30 deg, 1 km orbit, 20 mN", rho0_m: 1000.0, rho1_m: 1000.0,
     thrust_max_N: 0.02}
  - {label: "nonlinear tilt 0-30 deg, 10 km orbit, 200 mN", rho0_m: 1.0e+4, rho1_m: 1.0e+4,
     thrust_max_N: 0.2}
  - {label: "nonlinear J2 fig6 circular tilt 0-30 deg", j2: true}
  - {label: "nonlinear J2 fig7 eccentric tilt 0-30 deg", j2: true, ref_a_m: 26570.0e+3,
     ref_e: 0.7, rk4_steps: 64}
paper:
  # ---- how much linearisation costs (prediction: the linear model's claim of validity) ----
  - {case: "nonlinear fig6 circular tilt 0-30 deg", column: J_linearisation_rel, paper: 0.0,
     unit: "1", atol: 1.36e-4, kind: prediction,
     source: "not in the paper: 0 is the linear model's claim (sec. 2: valid for relative
       states small against the orbit radius), bound 10 rho / r = 10 x 100 m / 7378 km ours",
     note: "J on eq. 4 over J on its linearisation minus 1 (same grid); atol small against
       J itself (0.014 % of J)"}
  - {case: "nonlinear fig6 circular tilt 0-30 deg", column: thrust_peak_linearisation_rel,
     paper: 0.0, unit: "1", atol: 1.36e-4, kind: prediction,
     source: "not in the paper: linear model's claim (sec. 2), bound 10 rho / r ours",
     note: "flown peak thrust on eq. 4 over the linear optimum's, minus 1 (limit inactive)"}
  - {case: "nonlinear fig6 circular tilt 0-35 deg (limit active)",
     column: J_linearisation_rel, paper: 0.0, unit: "1", atol: 1.36e-4, kind: prediction,
     source: "not in the paper: linear model's claim (sec. 2), bound 10 rho / r ours",
     note: "limit active on both models (the peak sits at 2 mN by construction)"}
  - {case: "nonlinear fig7 eccentric tilt 0-30 deg", column: J_linearisation_rel,
     paper: 0.0, unit: "1", atol: 1.25e-4, kind: prediction,
     source: "not in the paper: linear model's claim (sec. 2), bound 10 rho / r_p =
       10 x 100 m / 7971 km ours", note: "eccentric reference, from pericentre"}
  - {case: "nonlinear fig7 eccentric tilt 0-30 deg", column: thrust_peak_linearisation_rel,
     paper: 0.0, unit: "1", atol: 1.25e-4, kind: prediction,
     source: "not in the paper: linear model's claim (sec. 2), bound 10 rho / r_p ours",
     note: "eccentric reference, limit inactive"}
  - {case: "nonlinear fig8 circular initialisation", column: J_linearisation_rel,
     paper: 0.0, unit: "1", atol: 1.36e-4, kind: prediction,
     source: "not in the paper: linear model's claim (sec. 2), bound 10 rho / r ours",
     note: "start 100 m behind the reference, at rest"}
  - {case: "nonlinear fig8 eccentric initialisation", column: J_linearisation_rel,
     paper: 0.0, unit: "1", atol: 1.25e-4, kind: prediction,
     source: "not in the paper: linear model's claim (sec. 2), bound 10 rho / r_p ours",
     note: "start 100 m behind the reference at pericentre, at rest"}
  - {case: "nonlinear fig9 radial amplitude 10-100 m", column: J_linearisation_rel,
     paper: 0.0, unit: "1", atol: 1.36e-4, kind: prediction,
     source: "not in the paper: linear model's claim (sec. 2), bound 10 rho / r ours",
     note: "rho = 100 m (the larger orbit)"}
  - {case: "nonlinear fig9 along-track amplitude 10-100 m", column: J_linearisation_rel,
     paper: 0.0, unit: "1", atol: 1.36e-4, kind: prediction,
     source: "not in the paper: linear model's claim (sec. 2), bound 10 rho / r ours",
     note: "along-track semi-axis 100 m (radial 50 m)"}
  - {case: "nonlinear fig10 radial amplitude 10-100 m four periods",
     column: J_linearisation_rel, paper: 0.0, unit: "1", atol: 1.36e-4, kind: prediction,
     source: "not in the paper: linear model's claim (sec. 2), bound 10 rho / r ours",
     note: "four reference periods"}
  - {case: "nonlinear tilt 0-30 deg, 1 km orbit, 20 mN", column: J_linearisation_rel,
     paper: 0.0, unit: "1", atol: 1.36e-3, kind: prediction,
     source: "not in the paper: linear model's claim (sec. 2), bound 10 rho / r ours",
     note: "1 km orbit: the cost grows like rho / r"}
  - {case: "nonlinear tilt 0-30 deg, 10 km orbit, 200 mN", column: J_linearisation_rel,
     paper: 0.0, unit: "1", atol: 1.36e-2, kind: prediction,
     source: "not in the paper: linear model's claim (sec. 2), bound 10 rho / r ours",
     note: "10 km orbit: the cost grows like rho / r"}
  - {case: "nonlinear tilt 0-30 deg, 10 km orbit, 200 mN",
     column: thrust_peak_linearisation_rel, paper: 0.0, unit: "1", atol: 1.36e-2,
     kind: prediction,
     source: "not in the paper: linear model's claim (sec. 2), bound 10 rho / r ours",
     note: "10 km orbit, limit inactive"}
  # ---- the control holds on eq. 4 (a check of the method) ----
  - {case: "nonlinear fig6 circular tilt 0-30 deg", column: nonlinear_miss_m, paper: 0.0,
     unit: m, atol: 0.01, kind: by_construction,
     source: "not in the paper: issue 15 goal (replay through DOP853 misses by <= 1 cm)",
     note: "RK4 error of the transcription only; the CW optimum misses by 0.41 m"}
  - {case: "nonlinear fig7 eccentric tilt 0-30 deg", column: nonlinear_miss_m, paper: 0.0,
     unit: m, atol: 0.01, kind: by_construction,
     source: "not in the paper: issue 15 goal (replay misses by <= 1 cm)",
     note: "64 RK4 steps per element"}
  - {case: "nonlinear J2 fig6 circular tilt 0-30 deg", column: nonlinear_miss_m, paper: 0.0,
     unit: m, atol: 0.01, kind: by_construction,
     source: "not in the paper: issue 15 goal (1 cm), with J2 (replay of both spacecraft in
       the inertial frame with point-mass + J2 gravity)",
     note: "an independent check of the LVLH frame algebra; the j2 = false optimum flown
       there misses by 3.7 m"}
  - {case: "nonlinear J2 fig7 eccentric tilt 0-30 deg", column: nonlinear_miss_m, paper: 0.0,
     unit: m, atol: 0.01, kind: by_construction,
     source: "not in the paper: issue 15 goal (1 cm), with J2 (inertial replay)",
     note: "Molniya reference (26570 km, e = 0.7) at 63.4 deg, 64 RK4 steps per element"}
