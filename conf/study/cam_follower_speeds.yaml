# cam_follower speed sweep, 50 to 300 rpm in 10 rpm steps (26 cases): peak follower
# acceleration, minimum contact force, contact-loss flag, first loss time and angle.
defaults:
  - /task@params: cam_follower
  - _self_
grid:
  speed_rpm: {start: 50.0, stop: 300.0, step: 10.0}
