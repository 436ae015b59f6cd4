# @package _global_
# Nightly reference suite (python -m pipeline nightly runs it and compares it with
# tests/baselines/): the main job's studies (experiment `paper`, included, not copied) plus
# a small sweep covering each solver path and each status the tasks produce (ok,
# not_converged, infeasible). Sized for well under 15 minutes on 2 cores.
defaults:
  - paper
  - /study@studies.nightly_hydraulic_relief: nightly_hydraulic_relief
  - /study@studies.nightly_hydraulic_circuit: nightly_hydraulic_circuit
  - /study@studies.nightly_apt_static: nightly_apt_static
  - /study@studies.nightly_apt_trolley: nightly_apt_trolley
  - /study@studies.nightly_cam: nightly_cam
  - /study@studies.nightly_cam_indexing: nightly_cam_indexing
  - /study@studies.nightly_robot: nightly_robot
  - /study@studies.nightly_orbit: nightly_orbit
