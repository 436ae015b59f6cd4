# cam_indexing over inverter speeds and inertial loads (5 x 3 = 15 cases): platform
# acceleration peaks, backlash impacts, motor speed dip. Added inertia on top of Table I J_t.
defaults:
  - /task@params: cam_indexing
  - _self_
grid:
  motor_speed_rpm: [750.0, 1000.0, 1500.0, 2000.0, 2500.0]
  added_inertia: [0.0, 7250.0, 14500.0]
