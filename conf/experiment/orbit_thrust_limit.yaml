# @package _global_
# Thrust-limit sweep across the smallest feasible peak thrust (conf/study/orbit_thrust_limit.yaml).
defaults:
  - /study@studies.orbit_thrust_limit: orbit_thrust_limit
