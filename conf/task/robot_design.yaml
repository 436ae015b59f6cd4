# 4R SIDEMAR service robot, multi-objective optimal design (seed paper "A multi-objective
# optimization design for a 4R service robot": eqs. 1-22, Tables I-II, figs. 4-6).
# All values SI (angles in the *_deg fields in degrees, as their names say).
#
# Model choices (the paper leaves them open):
#  * Kinematics (fig. 2 is not in the text): DH chain a_i = L_i, d_i = 0, twists
#    (+90, -90, +90, 0) deg: yaw-pitch-yaw-pitch, consecutive axes orthogonal.
#  * Stiffness (eqs. 18-21): the eight lumped springs act in series, so the compliance is
#    C = J_M K_theta^-1 J_M^T and K = C^-1 (the printed K = J K_theta J^T is not
#    dimensionally consistent). k_i = E A_i/L_i; k_beam,i = 3 E I_i/L_i in N m/rad
#    (cantilever tip deflection F L^3/3EI seen as a joint rotation), I = A^2/(4 pi): the Table I areas are
#    exactly those of solid 80 mm and 40 mm rods (50.27 and 12.57 cm^2).
#  * f3..f7: we minimise the ratios dS/dS_d, t_path/t_straight, HIC/HIC_sd, i.e. maximise
#    the paper's printed 1 - ratio (minimising that literally would reward bad designs).
#  * f6: joint travels of a 0.2 m Cartesian move about q_ref by the minimum-norm linearised
#    inverse kinematics; quintic rest-to-rest profiles; common duration under eq. 14.
#  * f7 / eq. 22: K_cov from the last link's beam (bending) springs, 3 E I4/L4^3; the HIC of
#    eq. 15 is evaluated at the end-effector standard speed v_ee = omega_std * R_robot and
#    constrained to HIC <= 100 with v_ee <= 2 m/s (sec. 3.5).
#
# Calibration against the Table I initial guess / Table II initial column
# (tests/tasks/robot/test_calibration.py re-derives each value):
#  * R_robot = 599.1 mm: in our chain the fully stretched arm reaches sum(L) = 846 mm; the
#    paper's reach is 0.708 sum(L) in both Table II columns, so its maximum-reach posture is
#    folded. We give joints 2-4 a lower stop of 54 deg (bisection gives 53.94 deg):
#    R = 598.6 mm. Prediction at the paper's optimum design: 701.8 mm (paper 739.2, -5 %).
#  * M_T = 11.97 kg: links are aluminium 6061-T6 (rho = 2700 kg/m^3, E = 69 GPa), 7.37 kg at
#    the start; motors 1.5 + 1.5 kg (module 1) and 0.6 + 0.6 kg (module 2) plus 0.4 kg of
#    other components close the sum: 11.970 kg. Paper optimum design: 5.23 kg (paper 5.48).
#  * dS: k_motor = 2e4 N m/rad for every joint (harmonic-drive gearmotor class) gives
#    0.228 / 0.223 / 0.164 mm for the 10 N per-axis force (paper 0.189 / 0.398 / 0.190): same
#    order; our x-y workspace is symmetric (joint 1 spans -90..90 deg), so we cannot produce
#    the paper's dS_y ~ 2 dS_x without an unpublished asymmetry.
#  * t_path = 0.91 s: quintic profiles, velocity-limited: w_max = 2.034 rad/s (19.4 rpm
#    output) gives 0.910 s (a_max = 12 rad/s^2 and j_max = 150 rad/s^3 are not limiting
#    there). The 0.2 m move keeps both end postures inside the joint box (eq. 13, g_joint).
#  * HIC = 7246: head effective mass 4.4 kg (ISO/TS 15066 skull/forehead),
#    K_cov = 3.16e6 N/m at the start; omega_std = 1.266 rad/s gives v_ee = 0.758 m/s and
#    HIC = 7242.
#
# Targets, bounds and weights of the optimisation (issue 13: none of them is taken from the
# paper's optimum; tests/tasks/robot/test_consistency.py guards that no target or bound
# equals a Table I/II optimum value). What the paper's text says, and what we chose:
#  * R_human: sec. 3.1, eq. 2: "R_human stands for the maximum reach of the human arm";
#    sec. 3: "it is advisable to use human behavior as benchmark". No number. We take the
#    shoulder-grip length (acromion to the centre of a gripped rod, elbow and wrist
#    straight) of British men aged 19-65, 50th percentile: 665 mm (Pheasant, Bodyspace,
#    dimension 25; 5th-95th percentile 610-715 mm).
#  * M_desired: sec. 3.2, eq. 5: "M_d is the desired overall mass of the same robot". No
#    number. Human benchmark again: the mass of a human arm, upper arm + forearm + hand =
#    0.028 + 0.016 + 0.006 = 0.050 of body mass (Dempster's segment fractions as tabulated
#    by Winter, Biomechanics and Motor Control of Human Movement) for the 73 kg reference
#    man of ICRP 89: 3.65 kg. It is below the 4.6 kg of motors and components, so f2 rewards
#    every gram saved (a pure lightweight criterion).
#  * L_min, L_max: sec. 3.1, eqs. 3-4: "the upper and lower bound of link lengths must be
#    given as manufacturing constraints". No numbers. L_min = 50 mm (a link carries the two
#    housings of its joints, ~25 mm each for 40-50 mm gearmotors); L_max = R_human (no single
#    link longer than the whole target reach).
#  * A_min: sec. 3.2, eq. 7: "A_imin is the minimum acceptable cross section area ... This
#    value depends on manufacturing constraints". No number. A_min = 0.5027 cm^2, an 8 mm
#    solid rod: the thinnest whole-mm aluminium rod whose bending stress under the sec. 4
#    force (10 N per axis, |F| = 17.3 N) at a 0.3 m lever, 32 M/(pi d^3) = 103 MPa, stays
#    below half the 6061-T6 yield (276/2 = 138 MPa; a 7 mm rod gives 154 MPa).
#    A_max = 60 cm^2 (chosen, above the start's 50.27 cm^2).
#  * HIC_max = HIC_design = 100 with v_max = 2 m/s: sec. 3.5, "for a maximum velocity in the
#    end-effector of 2 m/s the HIC value must be less than 100".
#  * t_straight = 1.3e-2 s: sec. 4, "assuming t_straight as equal to 1,3.10^-2 sec".
#  * wrench 10 N per axis: sec. 4, "a wrench ... whose x, y, z components are equal to 10N".
#  * dS_design = 0.5 mm: eq. 8's "design compliant displacements", no number; chosen.
#  * weights: the paper publishes none; equal weights, fixed a priori (not tuned).
#  * eps_abs = 3e-3 smooths |1 - r| in f1, f2 (a kink at R = R_human is stiff for SLSQP).
#  * wall = 0: solid round links, as the Table I start areas (80 and 40 mm rods); tubes
#    (wall > 0) are used only for the beam-stiffness bound of the paper's optimum.
#
# Every field's default, unit, range and note is in the task's Params class
# (`python -m pipeline describe task=robot_design`); below: only what differs from it.
defaults:
  - /task_defaults@_here_: robot_design
  - _self_
