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
#
# Every field's default, unit, range and note is in the task's Params class
# (`python -m pipeline describe task=cam_indexing`); below: only what differs from it.
defaults:
  - /task_defaults@_here_: cam_indexing
  - _self_
