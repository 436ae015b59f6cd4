# cam_follower with the open-loop DC gearmotor (drive: dc_motor), set speed 50 to 250 rpm in
# 10 rpm steps (21 cases, 3 revolutions each from mid-dwell, outputs over the last): the
# continuous-motion flag and margin (stall below ~100 rpm), the shaft-speed dip, the mean
# speed (actual_period) and the contact loss at high speed under a speed-dependent drive.
defaults:
  - /task@params: cam_follower
  - _self_
params: {drive: dc_motor, n_revs: 3}
grid:
  speed_rpm: {start: 50.0, stop: 250.0, step: 10.0}
