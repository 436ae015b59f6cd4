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
#  * R_human = 0.74 m (adult shoulder-to-grip reach; also the reach of the paper's optimum),
#    M_desired = 5.5 kg (about half the start, as the paper's optimum), dS_design = 0.5 mm,
#    HIC_design = 100 (the safety limit), t_straight = 1.3e-2 s (paper sec. 4).
#  * eps_abs = 3e-3 smooths |1 - r| in f1, f2: with 1e-3 the w1 = 20 problem was so stiff at
#    R = R_human that SLSQP's path (and its end) changed with the BLAS thread count.
#  * Bounds: L in [100, 500] mm and A >= 0.14 cm^2 are the values at which the paper's
#    optimum sits (L1 = 500, L2 = 100 mm, A3 = 0.14 cm^2); A <= 60 cm^2 (chosen).

mode: scalarized            # evaluate | scalarized (paper, SLSQP) | pareto (NSGA-II)
L_init: [0.221, 0.202, 0.221, 0.202]           # m, Table I initial guess
A_init: [50.27e-4, 12.57e-4, 50.27e-4, 12.57e-4]  # m^2, Table I initial guess
L_min: 0.10                 # m, eq. 4 (Table I optimum L2 on it)
L_max: 0.50                 # m, eq. 3 (Table I optimum L1 on it)
A_min: 0.14e-4              # m^2, eq. 7 (Table I optimum A3 on it)
A_max: 60.0e-4              # m^2, chosen manufacturing limit
E: 69.0e+9                  # Pa, aluminium 6061-T6
rho: 2700.0                 # kg/m^3, aluminium 6061-T6
m_motor: [1.5, 1.5, 0.6, 0.6]   # kg, calibrated: M_T(start) = 11.97 kg
m_components: 0.4           # kg, calibrated with m_motor
k_motor: [2.0e+4, 2.0e+4, 2.0e+4, 2.0e+4]   # N m/rad, chosen: dS(start) of Table II order
q_min_deg: [-90.0, 54.0, 54.0, 54.0]   # deg, calibrated: R_robot(start) = 599.1 mm
q_max_deg: [90.0, 150.0, 150.0, 150.0]  # deg, chosen
n_workspace: 5              # 1, grid points per joint of the workspace scan (625 postures)
wrench: 10.0                # N, each force component on H (sec. 4)
R_human: 0.74               # m, human arm reach (eq. 2)
M_desired: 5.5              # kg, desired mass (eq. 5)
dS_design: 0.5e-3           # m, design displacement per axis (eq. 8)
t_straight: 1.3e-2          # s, paper sec. 4
HIC_design: 100.0           # 1, eq. 16 design value
q_ref_deg: [0.0, 90.0, 90.0, 90.0]   # deg, reference posture of the task move
dx_task: [0.0, 0.2, 0.0]    # m, Cartesian task move
w_max: 2.034                # rad/s, calibrated: t_path(start) = 0.91 s
a_max: 12.0                 # rad/s^2, chosen
j_max: 150.0                # rad/s^3, chosen
poly_degree: 5              # 1, quintic (eq. 12)
m_oper: 4.4                 # kg, head effective mass (ISO/TS 15066)
omega_std: 1.266            # rad/s, calibrated: HIC(start) = 7246
kcov_model: bending         # eq. 22 reading: bending (beam springs) | axial
HIC_max: 100.0              # 1, sec. 3.5
v_max: 2.0                  # m/s, sec. 3.5
kappa_floor: 1.0e-9         # 1, eq. 10 floor on det(C)/(tr C/3)^3
eps_abs: 3.0e-3             # 1, smoothing of |.| in f1, f2 (see header)
scalarization: weighted_sum # weighted_sum | min_max
weights: [1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0]   # 1, w1..w7 (paper does not publish them)
solver: SLSQP               # SLSQP | trust-constr (scipy)
n_starts: 1                 # 1, solver starts (1 = Table I start only, as the paper)
restarts: 3                 # 1, warm restarts when the solver stops short of KKT
max_iter: 300               # 1, SLSQP iterations (paper: < 100)
ftol: 1.0e-14               # 1, SLSQP tolerance (trust-constr: xtol, gtol = sqrt)
kkt_tol: 1.0e-3             # 1, relative KKT residual accepted
seed: 1                     # 1, RNG seed (NSGA-II, extra starts)
pop_size: 40                # 1, NSGA-II population
n_gen: 30                   # 1, NSGA-II generations
