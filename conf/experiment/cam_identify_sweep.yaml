# @package _global_
# Identification (sec. 5 procedure) over noise level x number of tuned parameters.
defaults:
  - /study@studies.cam_identify_sweep: cam_identify_sweep
