# Headline cases of the 4R SIDEMAR design paper (Tables I-II, figs. 4-6), ~1 min on one core.
# Every row has a kind (issue 13): prediction (no parameter of ours was set from this number),
# calibrated (one knob fitted to it, named in the note), by_construction, qualitative
# (a direction). prediction/qualitative rows use rtol <= 0.25; a row that misses is missing.
#  * "initial guess": the Table I start design evaluated: reach, mass, t_path and HIC are
#    calibrated by one knob each (conf/task/robot_design.yaml); the three displacements
#    share one knob (k_motor) set only to the right order, not fitted.
#  * "paper optimum design": the Table I optimum evaluated in our model (no optimisation):
#    predictions of the calibrated model.
#  * "paper optimum design, rigid motors" / "..., 0.5 mm tubes": the stiffness bound. Rigid
#    actuators leave only the links' beam springs (eq. 21); a round tube of 0.5 mm wall is
#    the stiffest section of each Table I area with a realistic wall (a 0.14 cm^2 link is a
#    9.4 mm x 0.5 mm tube; a solid rod is the least stiff round section of a given area).
#  * "paper consistency": the paper against its own eq. 15 (the optimum's HIC scaled from
#    its start, 7246, with its own Tables I-II) and the cantilever deflection of its
#    thinnest link (tasks/robot/consistency.py).
#  * "optimum, equal weights": OUR scalarised optimum (SLSQP, weighted sum of f_i/f_i(start),
#    all w_i = 1 a priori) with targets and bounds from the paper's text or independent
#    engineering choices (conf/task/robot_design.yaml); history per iteration = figs. 4-6.
defaults:
  - /task@params: robot_design
  - _self_
cases:
  - {label: "initial guess", mode: evaluate}
  - {label: "paper optimum design", mode: evaluate, L_init: [0.500, 0.100, 0.220, 0.227],
     A_init: [0.71e-4, 0.24e-4, 0.14e-4, 8.42e-4]}
  - {label: "paper optimum design, rigid motors", mode: evaluate,
     L_init: [0.500, 0.100, 0.220, 0.227], A_init: [0.71e-4, 0.24e-4, 0.14e-4, 8.42e-4],
     k_motor: [1.0e+9, 1.0e+9, 1.0e+9, 1.0e+9]}
  - {label: "paper optimum design, rigid motors, 0.5 mm tubes", mode: evaluate,
     L_init: [0.500, 0.100, 0.220, 0.227], A_init: [0.71e-4, 0.24e-4, 0.14e-4, 8.42e-4],
     k_motor: [1.0e+9, 1.0e+9, 1.0e+9, 1.0e+9], wall: 0.5e-3}
  - {label: "paper consistency", mode: paper_check, wall: 0.5e-3}
  - {label: "optimum, equal weights", mode: scalarized}
paper:
  # --- Table II, initial guess column: calibration targets (one knob each) ---
  - {case: "initial guess", column: reach, paper: 0.5991, unit: m, rtol: 0.005,
     kind: calibrated, source: "Table II",
     note: "knob: q_min_deg of joints 2-4 = 54 deg (bisection 53.94 deg)"}
  - {case: "initial guess", column: mass, paper: 11.97, unit: kg, rtol: 0.005,
     kind: calibrated, source: "Table II",
     note: "knob: actuator masses m_motor (1.5, 1.5, 0.6, 0.6 kg) with m_components 0.4 kg"}
  - {case: "initial guess", column: t_path, paper: 0.91, unit: s, rtol: 0.005,
     kind: calibrated, source: "Table II", note: "knob: w_max = 2.034 rad/s"}
  - {case: "initial guess", column: hic, paper: 7246.0, unit: "1", rtol: 0.005,
     kind: calibrated, source: "Table II", note: "knob: omega_std = 1.266 rad/s"}
  - {case: "initial guess", column: dS_x, paper: 0.189e-3, unit: m, rtol: 0.25,
     kind: calibrated, source: "Table II",
     note: "knob: k_motor = 2e4 N m/rad set to Table II's order, not fitted (+21 %)"}
  - {case: "initial guess", column: dS_y, paper: 0.398e-3, unit: m, rtol: 0.25,
     kind: calibrated, source: "Table II",
     note: "knob: the same k_motor; misses by -44 %: our x-y workspace is symmetric (joint 1 -90..90 deg)"}
  - {case: "initial guess", column: dS_z, paper: 0.190e-3, unit: m, rtol: 0.25,
     kind: calibrated, source: "Table II", note: "knob: the same k_motor (-14 %)"}
  # --- Table I optimum design evaluated in our calibrated model: predictions ---
  - {case: "paper optimum design", column: reach, paper: 0.7392, unit: m, rtol: 0.25,
     kind: prediction, source: "Tables I-II", note: "reach model calibrated at the start (-5.1 %)"}
  - {case: "paper optimum design", column: mass, paper: 5.48, unit: kg, rtol: 0.25,
     kind: prediction, source: "Tables I-II", note: "Al links + calibrated motors (-4.6 %)"}
  - {case: "paper optimum design", column: t_path, paper: 0.40, unit: s, rtol: 0.25,
     kind: prediction, source: "Tables I-II",
     note: "misses, +79 % (0.718 s): the paper's task move is unpublished; ours is 0.2 m sideways"}
  - {case: "paper optimum design", column: dS_x, paper: 0.093e-3, unit: m, rtol: 0.25,
     kind: prediction, source: "Tables I-II",
     note: "misses, x1500 (141 mm): 4-10 mm rods bend under 10 N"}
  - {case: "paper optimum design", column: dS_y, paper: 0.368e-3, unit: m, rtol: 0.25,
     kind: prediction, source: "Tables I-II", note: "misses, x380 (141 mm)"}
  - {case: "paper optimum design", column: dS_z, paper: 0.094e-3, unit: m, rtol: 0.25,
     kind: prediction, source: "Tables I-II", note: "misses, x1240 (117 mm)"}
  - {case: "paper optimum design", column: hic, paper: 12.67, unit: "1", rtol: 0.25,
     kind: prediction, source: "Tables I-II",
     note: "misses, x213 (2699): A4 = 8.42 cm^2 keeps K_cov ~ 1e6 N/m; see 'paper consistency'"}
  # --- stiffness bound of the Table I optimum: no beam section makes it as stiff ---
  - {case: "paper optimum design, rigid motors", column: dS_x, paper: 0.093e-3, unit: m,
     rtol: 0.25, kind: prediction, source: "Table II",
     note: "misses, x1500 (141 mm): solid links, rigid actuators (beam springs only)"}
  - {case: "paper optimum design, rigid motors, 0.5 mm tubes", column: dS_x, paper: 0.093e-3,
     unit: m, rtol: 0.25, kind: prediction, source: "Table II",
     note: "misses, x144 (13.4 mm): 0.5 mm-wall tubes of the Table I areas, rigid actuators"}
  - {case: "paper optimum design, rigid motors, 0.5 mm tubes", column: dS_y, paper: 0.368e-3,
     unit: m, rtol: 0.25, kind: prediction, source: "Table II", note: "misses, x36 (13.4 mm)"}
  - {case: "paper optimum design, rigid motors, 0.5 mm tubes", column: dS_z, paper: 0.094e-3,
     unit: m, rtol: 0.25, kind: prediction, source: "Table II", note: "misses, x136 (12.8 mm)"}
  - {case: "paper consistency", column: cantilever_max_tube, paper: 0.368e-3, unit: m,
     rtol: 0.25, kind: prediction, source: "Table II (largest optimum displacement, dS_y)",
     note: "misses, x10 (3.69 mm): link 3 alone (220 mm, 0.14 cm^2 as a 0.5 mm-wall tube) under 10 N, F L^3/(3EI); solid rod 33 mm"}
  # --- the paper against its own eq. 15 ---
  - {case: "paper consistency", column: hic_eq15_scaled, paper: 12.67, unit: "1", rtol: 0.25,
     kind: prediction, source: "Table II",
     note: "misses, x251 (3185): eq. 15 from the paper's start HIC 7246 with its own L4, A4, M_T, R_robot; M_oper 4.4 kg, v = omega R, K_cov = 3EI/L^3"}
  - {case: "paper consistency", column: hic_eq15_scaled_min, paper: 12.67, unit: "1",
     rtol: 0.25, kind: prediction, source: "Table II",
     note: "misses, x61 (778): infimum over every reading (M_oper -> inf, same speed, bending K_cov); above the paper's own HIC < 100 limit"}
  # --- OUR optimum (targets and bounds not from Table II) vs Table II: predictions ---
  - {case: "optimum, equal weights", column: reach, paper: 0.7392, unit: m, rtol: 0.25,
     kind: prediction, source: "Table II",
     note: "misses, -55 % (0.331 m): v = omega R makes reach cost HIC, which sits on its limit"}
  - {case: "optimum, equal weights", column: mass, paper: 5.48, unit: kg, rtol: 0.25,
     kind: prediction, source: "Table II", note: "-2.5 % (5.34 kg)"}
  - {case: "optimum, equal weights", column: dS_x, paper: 0.093e-3, unit: m, rtol: 0.25,
     kind: prediction, source: "Table II", note: "misses, +53 % (0.142 mm)"}
  - {case: "optimum, equal weights", column: dS_y, paper: 0.368e-3, unit: m, rtol: 0.25,
     kind: prediction, source: "Table II", note: "misses, -61 % (0.143 mm)"}
  - {case: "optimum, equal weights", column: dS_z, paper: 0.094e-3, unit: m, rtol: 0.25,
     kind: prediction, source: "Table II", note: "+4 % (0.098 mm)"}
  - {case: "optimum, equal weights", column: t_path, paper: 0.40, unit: s, rtol: 0.25,
     kind: prediction, source: "Table II",
     note: "misses, +77 % (0.708 s): short links need large joint travel for the 0.2 m move"}
  - {case: "optimum, equal weights", column: hic, paper: 12.67, unit: "1", rtol: 0.25,
     kind: prediction, source: "Table II",
     note: "misses, x7.9 (100): ours sits on HIC <= 100; the paper's 12.67 contradicts its eq. 15"}
  - {case: "optimum, equal weights", column: mass_reduced, paper: true, unit: "",
     kind: qualitative, source: "Table II (11.97 -> 5.48 kg)", note: "mass lower than the start"}
  - {case: "optimum, equal weights", column: hic_reduced, paper: true, unit: "",
     kind: qualitative, source: "Table II (7246 -> 12.67)", note: "HIC lower than the start"}
  - {case: "optimum, equal weights", column: reach_increased, paper: true, unit: "",
     kind: qualitative, source: "Table II (599.1 -> 739.2 mm)",
     note: "misses: our reach goes down (HIC constraint with v = omega R)"}
  - {case: "optimum, equal weights", column: t_path_reduced, paper: true, unit: "",
     kind: qualitative, source: "Table II (0.91 -> 0.40 s)", note: "t_path lower than the start"}
