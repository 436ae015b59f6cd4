# apt_static: static design calculations of a rotational APT facility
# (paper "Multi-body dynamic modelling of the expected performance of accelerated pavement
# testing facilities", IJMC 8(2) 2007, section 4, eqs. 1-15, figs. 5-8).
#
# Published: 4 trolleys, 120 kN static load per trolley, 20 m diameter (R = 10 m), design
# target of 3 deg sideslip reachable up to about 13 m/s, motor of "some hundreds of kW".
# Unpublished, chosen and calibrated here:
#  - C_alpha = 800 kN/rad per axle: two super-single tyres at 60 kN with a cornering
#    coefficient of 0.116 /deg (6.7 /rad), typical of truck tyres.
#  - f0 = 0.010, K = 6.5e-6 s^2/m^2 (rolling coefficient f0 + K v^2, Genta's form): truck tyre
#    on asphalt (~0.007) plus guide/bearing losses. With S = 3 m^2 (2.5 m x 1.2 m front) and
#    C_x = 0.9 (bluff box) rolling power stays at least 2.3 times the aerodynamic power over
#    0-20 m/s, as the paper states (rolling dominates).
#  - eta_t = 0.90 (motor + gearbox + slewing drive).
#  - P_mot = 220 kW: with the values above the energy balance eta_t P_mot = A v + B v^3 at
#    alpha = 3 deg gives v_max = 13.01 m/s (paper: "about 13 m/s"); round catalogue size.
#  - C_s = 1.5 MN per axle (2 tyres x 12.5 x 60 kN longitudinal slip stiffness). With eq. 7,
#    four trolleys at s = 0.02 and 13 m/s need 1.56 MW (7 x P_mot), at s = 0.05 3.9 MW,
#    whereas sideslip (eq. 6) at 3 deg needs 114 kW: the paper's argument for imposing
#    sideslip rather than longitudinal slip.
#  - alpha_cap_deg = 10: limit of the steering actuator / linear tyre range; alpha_max (eq. 9)
#    grows without bound as v -> 0, the fig. 8 full-power arm force uses min(alpha_max, cap).
# Sign of eq. 9: we use eta_t P_mot MINUS the resistive power (see tasks/apt/static.py).
v: 13.0              # m/s, trolley speed (case input)
alpha_deg: 3.0       # deg, tyre sideslip angle (paper design target 3 deg)
s: 0.0               # 1, longitudinal slip, eq. 7 (0 in figs. 5-7)
n_trolleys: 4        # 1, number of trolleys, paper sec. 3
W_tot: 120000.0      # N, static load per trolley, paper sec. 3
R: 10.0              # m, trajectory radius, paper sec. 3 (20 m diameter)
C_alpha: 800000.0    # N/rad, axle cornering stiffness, eq. 2, calibrated (see above)
C_s: 1500000.0       # N, axle longitudinal slip stiffness, eq. 7, calibrated (see above)
f0: 0.010            # 1, rolling resistance coefficient, eq. 4, calibrated
K: 6.5e-6            # s^2/m^2, speed-dependent rolling coefficient, eq. 4, calibrated
rho: 1.225           # kg/m^3, air density, eq. 5 (ISA)
S: 3.0               # m^2, trolley front surface, eq. 5, calibrated
C_x: 0.9             # 1, drag coefficient, eq. 5, calibrated
eta_t: 0.90          # 1, driveline efficiency, eqs. 9-10, calibrated
P_mot: 220000.0      # W, motor power, calibrated to v_max(3 deg) = 13 m/s
alpha_cap_deg: 10.0  # deg, sideslip cap for the full-power arm force (fig. 8), calibrated
