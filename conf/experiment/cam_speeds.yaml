# @package _global_
# Cam-speed sweeps: LARM follower 50-300 rpm, Brescia indexing cam over inverter speeds and
# inertial loads.
defaults:
  - /study@studies.cam_follower_speeds: cam_follower_speeds
  - /study@studies.cam_indexing_loads: cam_indexing_loads
  - /study@studies.cam_follower_drive_speeds: cam_follower_drive_speeds
