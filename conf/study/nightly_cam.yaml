# Nightly reference sweep of the cam follower: continuous contact, near onset, jump.
defaults:
  - /task@params: cam_follower
  - _self_
grid:
  speed_rpm: [100.0, 200.0, 280.0]    # rpm
