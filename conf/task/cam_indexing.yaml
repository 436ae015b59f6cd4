# cam_indexing: Brescia indexing cam of fig. 3-4, eq. 14-15, Table I (paper "A
# characterization of cam transmissions through identification of lumped parameters",
# IJMC 8(2) 2007, sec. 6.1). SI units except the named *_deg and *_rpm fields.
#
# Choices where the paper publishes nothing:
# - Output law beta(alpha): modified sine, one index of 360/8 = 45 deg of the platform per
#   cam revolution, during 120 deg of cam rotation, dwell for the rest.
# - Motor: induction motor on an open-loop V/f inverter, Kloss characteristic
#   T_m = 2 T_b u/(1+u^2), u = slip speed / breakdown slip speed (constant under V/f).
#   Sized as a 30 kW 4-pole motor: T_b = 450 N m, breakdown slip 150 rpm, rotor +
#   reducer input inertia J_m = 0.3 kg m^2. A 7.5 kW motor (T_b = 120 N m) was tried and
#   pulls out past breakdown during the platform deceleration at 3000 rpm.
# - Table bearing friction: 500 N m Coulomb torque (tanh regularised).
# - Backlash g1 = 0.8 deg at the cam shaft, g2 = 0 (paper sec. 6.1). Eq. 15 is used as
#   printed: the damper term acts as soon as the flanks touch.
motor_speed_rpm: 1500.0       # rpm, synchronous speed from the inverter; chosen (50 Hz, 4 poles)
k1: 6.5e+5                    # N*m/rad, Table I
k2: 3.5e+7                    # N*m/rad, Table I
c1: 2000.0                    # N*m*s/rad, Table I
c2: 70000.0                   # N*m*s/rad, Table I
tau: 0.008064516129032258     # 1, reducer ratio 1/124, Table I
J_t: 14500.0                  # kg*m^2, platform inertia, Table I
added_inertia: 0.0            # kg*m^2, extra inertial load on the platform (sweeps)
J_f: 92.0                     # kg*m^2, follower/output inertia, Table I
J_c: 7.6                      # kg*m^2, cam inertia, Table I
J_m: 0.3                      # kg*m^2, motor + reducer input; chosen (see top)
g1_deg: 0.8                   # deg, reducer backlash, sec. 6.1
g2_deg: 0.0                   # deg, table coupling clearance, sec. 6.1 (~0)
law: modified_sine            # indexing law; chosen
index_angle_in_deg: 120.0     # deg, cam rotation per index; chosen
stations: 8                   # 1, platform stations (45 deg index); chosen
motor: induction              # induction (Kloss) or ideal_speed (gamma known, eq. 14 first two rows)
T_break: 450.0                # N*m, breakdown torque; chosen (see top)
slip_break_rpm: 150.0         # rpm, breakdown slip speed; chosen (10 % of 1500 rpm)
T_friction: 500.0             # N*m, table Coulomb friction; chosen
omega_reg: 1.0e-3             # rad/s, friction regularisation; numerical
n_cycles: 2                   # 1, index cycles simulated, outputs over the last
rtol: 1.0e-8                  # 1, solve_ivp RK45 relative tolerance
sample_rate: 1000.0           # Hz, output sampling
