# apt_trolley: reduced multibody model of one APT loading trolley (paper section 5, figs.
# 10-17; the paper used ADAMS, this is a 9-DOF scipy model, see tasks/apt/trolley_model.py).
#
# DOFs: chassis x, y (relative to the arm, held by the bearings), heave, roll, pitch, yaw;
# left and right trailing-arm travel (unsprung masses); steer angle of the tie-rod-linked
# wheels. Default case = fig. 10: flat road, 10 km/h, static sideslip 3 deg.
#
# Published: 120 kN static load, 20 m diameter, single axle with super-single tyres, trailing
# arm suspension with steering by tie rod, 4 rails x 2 ball bearings, sine profile 2.5 m /
# 50 mm on the left track at 10 km/h, Fiala tyres, resistances by eqs. 4-5.
# Unpublished, chosen here:
#  - masses: 12.24 t in all (W_tot/g), 400 kg unsprung per side (wheel 140 kg, hub/brake,
#    half trailing arm); inertias of a 11.4 t box 3.0 x 2.5 x 1.0 m; sprung CG 1.1 m high.
#  - suspension wheel rate 60 kN/m and 8 kN s/m per side (hydro-pneumatic): heave 0.52 Hz,
#    damping ratio 0.22, wheel hop 8.2 Hz. Calibrated to the paper's statement that with
#    independent trailing arms the right wheel is (nearly) unaffected by the left-track
#    sinusoid: the 1.11 Hz excitation (10 km/h / 2.5 m) must lie well above the heave mode,
#    and the bearings (not the springs) must carry the roll moment. With these values the
#    right/left wheel-load oscillation ratio is about 0.18 (stiff bar: about 0.9).
#  - tyre: 1 MN/m radial, 2 kN s/m; cornering and slip stiffness as apt_static (800 kN/rad,
#    1.5 MN per axle at the static load, scaled with each tyre's load); Fiala mu 0.9 / 0.75;
#    contact half length 0.12 m (pneumatic trail 4 cm).
#  - steering: 0.25 m steering arm, 3 cm mechanical trail, tie rod + hydraulic actuator
#    20 MN/m; kingpin inertia 30 kg m^2 and damping give a 32 Hz steer mode.
#  - bearings: 50 MN/m per bearing and direction (ball recirculation carriage in series with
#    its mount; bare carriages reach 1e9), rails at +-1.2 m x +-1.1 m, bearings 0.2 m below
#    and 0.4 m above the CG. rail_misalignment = 0 (fig. 12 cases set 0.2 mm to show how a
#    too stiff, statically indeterminate bearing set loads itself).
#  - stiff bar (fig. 17): bar_stiffness = 5e7 N/m on the difference of the two arm travels.
# Modelling choice: profile_slope_force = true. The road reaction on a point follower acts
# along the profile normal, so it has a travel-direction component -Fz dz_r/ds (s = arc
# length along the wheel's own track); it makes the drive supply the power the profile
# feeds into the vertical motion and dominates the drive-torque oscillation (fig. 14).
# false = vertical tyre force only (task version 2), kept for comparison.
v: 2.7777777777777777   # m/s, trolley speed (10 km/h, paper figs. 15-17)
R: 10.0                 # m, trajectory radius, paper sec. 3
profile: flat           # flat (figs. 10-13) | sine_left (figs. 15-17)
wavelength: 2.5         # m, sine profile wavelength, paper sec. 5
amplitude: 0.05         # m, sine profile amplitude, paper sec. 5
steer_mode: sideslip    # sideslip: solve tie-rod travel for sideslip_deg | tie_rod: impose it
sideslip_deg: 3.0       # deg, static sideslip target, paper fig. 10
tie_rod_disp: 0.0       # m, imposed tie-rod displacement (steer_mode tie_rod, fig. 13)
steer_ramp_time: 0.0    # s, 0 start steered; > 0 start unsteered and ramp the tie rod (fig. 11)
s: 0.0                  # 1, imposed braking slip (Fiala longitudinal force)
profile_slope_force: true  # -, road reaction along the profile normal: + travel component -Fz dz_r/ds
W_tot: 120000.0         # N, static load, paper sec. 3
m_u: 400.0              # kg, unsprung mass per side, calibrated
I_xx: 6900.0            # kg m^2, chassis roll inertia, calibrated
I_yy: 9500.0            # kg m^2, chassis pitch inertia, calibrated
I_zz: 14500.0           # kg m^2, trolley yaw inertia, calibrated
h_g: 1.1                # m, sprung CG height above road, calibrated
r_w: 0.54               # m, wheel radius (385/65 R22.5)
track: 2.0              # m, wheel track, calibrated
x_a: 0.0                # m, axle ahead of the CG
k_s: 60000.0            # N/m, suspension wheel rate per side, calibrated (see above)
c_s: 8000.0             # N s/m, suspension damping per side, calibrated
bar_stiffness: 0.0      # N/m, bar joining the arms: 0 independent (fig. 16), 5e7 stiff (fig. 17)
k_t: 1000000.0          # N/m, tyre radial stiffness
c_t: 2000.0             # N s/m, tyre radial damping
C_alpha: 800000.0       # N/rad, axle cornering stiffness at static load (as apt_static)
C_s: 1500000.0          # N, axle longitudinal slip stiffness at static load (as apt_static)
mu0: 0.9                # 1, Fiala peak friction
mu1: 0.75               # 1, Fiala sliding friction
contact_half_length: 0.12  # m, contact half length (aligning moment)
f0: 0.010               # 1, rolling resistance, eq. 4 (as apt_static)
K: 6.5e-6               # s^2/m^2, speed-dependent rolling resistance, eq. 4
rho: 1.225              # kg/m^3, air density, eq. 5
S: 3.0                  # m^2, front surface, eq. 5
C_x: 0.9                # 1, drag coefficient, eq. 5
r_s: 0.25               # m, steering arm
t_m: 0.03               # m, mechanical trail
I_k: 30.0               # kg m^2, wheels about kingpins
c_k: 500.0              # N m s/rad, kingpin damping
k_tr: 20000000.0        # N/m, tie rod + actuator stiffness
c_tr: 5000.0            # N s/m, tie rod + actuator damping
K_b: 50000000.0         # N/m, bearing horizontal stiffness (fig. 12 sweeps it)
c_b: 5000.0             # N s/m, bearing damping
rail_x: 1.2             # m, rail longitudinal offset from CG
rail_y: 1.1             # m, rail lateral offset from CG
h_b_low: -0.2           # m, lower bearing height w.r.t. CG
h_b_high: 0.4           # m, upper bearing height w.r.t. CG
rail_misalignment: 0.0  # m, lateral misfit of the front-left rail
method: Radau           # scipy solve_ivp method (stiff model)
rtol: 1.0e-6            # 1, integrator relative tolerance
t_settle: 6.0           # s, time before the measuring window
n_periods: 3            # 1, measuring window in periods wavelength/v
sample_dt: 0.005        # s, output sampling step
