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
#
# Every field's default, unit, range and note is in the task's Params class
# (`python -m pipeline describe task=apt_static`); below: only what differs from it.
defaults:
  - /task_defaults@_here_: apt_static
  - _self_
