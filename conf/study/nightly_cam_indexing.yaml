# Nightly reference sweep of the indexing cam: two motor speeds, with and without added load.
defaults:
  - /task@params: cam_indexing
  - _self_
grid:
  motor_speed_rpm: [1000.0, 2000.0]   # rpm
  added_inertia: [0.0, 14500.0]       # kg*m^2, as in cam_indexing_loads
