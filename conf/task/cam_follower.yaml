# cam_follower: LARM cam test-bed, simplified 1-dof follower model of fig. 7, eq. 17-18,
# Table II (paper "A characterization of cam transmissions through identification of lumped
# parameters", IJMC 8(2) 2007, sec. 6.2). SI units; speeds in rpm only where named *_rpm.
#
# Choices where the paper publishes nothing:
# - Cam: a symmetric three-circular-arc cam (base circle, two convex flank arcs, nose
#   circle, each tangent to the next) with a radial roller follower: base 40 mm, lift
#   10 mm, nose 15 mm, flank 100 mm, roller 10 mm. Rise (and return) angle 55.2 deg;
#   the curvature, hence the follower acceleration, jumps at the arc junctions (a known
#   trait of circular-arc cams) and rings the contact mode (~810 Hz).
# - Eq. 18 read as: lateral guide load = P tan(phi) from the axial contact force P and the
#   pressure angle phi (tan phi = s'/(r_b + r_r + s)); friction Q = mu_guide |P tan phi|,
#   opposing the follower velocity (tanh regularised).
# - Contact damping c_c = 200 N s/m (damping ratio 0.05 of the contact mode); camshaft
#   torsional damping c_T = 0.5 N m s/rad (ratio ~0.02). Gravity acts on the follower.
# - Spring preload: calibrated to the paper's statement that contact is continuous from
#   ~100 to ~200 rpm and jumps above ~200 rpm. With F0 = 22 N the computed first
#   contact-loss speed (scan + brentq on speed, find_onset) is 203.9 rpm; F0 = 20 N gives
#   196.7 rpm, F0 = 30 N gives 229.4 rpm (same search). A rigid follower would need only
#   ~8.5 N at 200 rpm (m w^2 |s''|min - k_s s - m g); the ringing of the contact mode after
#   the flank/nose curvature jump more than doubles the required preload.
# - Actuator (drive: dc_motor; the default constant_speed is the paper's fig. 7 model and
#   gives the same results as before this option existed). The paper says the actuator
#   cannot keep the cam turning below ~100 rpm and publishes no motor data. Model: an
#   armature-controlled DC gearmotor fed a fixed voltage V = k_e Omega_set (no speed loop,
#   inductance neglected), so at the camshaft T_m = b (Omega_set - omega_m), b = k_t k_e / R:
#   a torque-speed line whose stall torque b Omega_set falls with the set speed. It drives
#   the cam through the camshaft spring k_T (or rigidly) against the cam load torque P s'.
#   * motor_inertia J_m = 6.5e-4 kg m^2: chosen, a 6.5e-6 kg m^2 rotor (10-20 W class DC
#     motor) through a 10:1 gearbox, referred to the camshaft.
#   * motor_gain b = 0.0135 N m s/rad: calibrated so that the lowest set speed with
#     continuous motion (find_low_limit: the lift event entered at the set speed after the
#     dwell, scan + brentq) is at ~100 rpm: b = 0.0135 gives 99.9 rpm; b = 0.008 -> 103.2,
#     0.012 -> 100.9, 0.016 -> 98.5, 0.020 -> 96.0 rpm (J_m = 6.5e-4). At the motor side
#     (10:1) this is b/100 = 1.35e-4 N m s/rad, e.g. k_t = 0.02 N m/A with R = 3 ohm.
#   * The limit is weakly sensitive to b because, with Table II's J_c, the shaft's kinetic
#     energy (1/2 (J_m + J_c) omega^2 = 0.24 J at 100 rpm) nearly pays for the rise (~0.27 J
#     of spring and weight work): the cam stalls when neither the stall torque (0.14 N m at
#     100 rpm, against a peak load torque ~0.6 N m) nor the flywheel carries it over the
#     rise. With J_m = 2e-3 no b > 0 reaches 100 rpm (b = 0.005 -> 92 rpm), hence the
#     smaller J_m. Consequence: at 176 rpm the cam speed dips to 0.80 of the set speed
#     during the rise (the paper's constant-speed model neglects this).
#   * Criterion: continuous motion = the cam reaches the end angle with no speed reversal
#     within stall_time_factor nominal periods; motion_margin = min cam speed / set speed
#     (> 0) or minus the uncovered angle fraction (< 0); its zero is low_limit_rpm.
# - Model (model: two_dof, default) is the fig. 7 model of eq. 17-18; with the compliant
#   camshaft its dofs are the follower translation y_rfs and the cam rotation theta (the
#   fig. 1 layout: its follower k_2 and ground k_3 springs are massless, in series with the
#   contact, so they appear only through k_c). model: five_dof_gap is the fig. 2 model
#   (tasks/cam/five_dof.py, equations F2-1..F2-9, ours: the paper prints none): spring mass
#   m_s, follower m_f, roller m_r, cam mass m_c = 0.374 kg (Table II) on a ground spring,
#   cam rotation through k_T; c_rfs is then the spring damper c_s to the frame (the only
#   damper to the frame, Table II value), k_c and c_c are unused. Its unpublished
#   elements (chosen, see each line): the spring seat k_sf, c_sf (not drawn in fig. 2, needed
#   for y_s to be a dof), stem k_f (eq. 1, EA/L), roller contact k_r, ground k_g, c_g, and
#   the gap g_f read as the roller-pin radial clearance, a dead band in the form of eq. 15.
#   k_r and k_g are chosen so that the series stiffness 1/(1/k_f + 1/k_r + 1/k_g) is
#   1.04e7 N/m, Table II's k_c; the cam mass on k_g lowers the contact mode to 723 Hz,
#   whose 2-dof equivalent is k_c = 7.9e6 N/m. With the calibrated 22 N preload the first
#   contact loss of the fig. 2 model is at 200.6 rpm (fig. 7 model: 203.9 rpm).
#
# Every field's default, unit, range and note is in the task's Params class
# (`python -m pipeline describe task=cam_follower`); below: only what differs from it.
defaults:
  - /task_defaults@_here_: cam_follower
  - _self_
