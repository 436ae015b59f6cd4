# @package _global_
# Nightly reference suite (python -m pipeline nightly runs it and compares it with
# tests/baselines/): every task's headline study plus a small sweep covering each solver
# path and each status the tasks produce (ok, not_converged, infeasible). Sized for well
# under 15 minutes on 2 cores.
defaults:
  - /study@studies.hydraulic_relief_paper: hydraulic_relief_paper
  - /study@studies.hydraulic_circuit_paper: hydraulic_circuit_paper
  - /study@studies.orbit_transfer_paper: orbit_transfer_paper
  - /study@studies.apt_static_paper: apt_static_paper
  - /study@studies.apt_trolley_paper: apt_trolley_paper
  - /study@studies.cam_follower_paper: cam_follower_paper
  - /study@studies.cam_indexing_paper: cam_indexing_paper
  - /study@studies.cam_identify_paper: cam_identify_paper
  - /study@studies.robot_design_paper: robot_design_paper
  - /study@studies.nightly_hydraulic_relief: nightly_hydraulic_relief
  - /study@studies.nightly_hydraulic_circuit: nightly_hydraulic_circuit
  - /study@studies.nightly_apt_static: nightly_apt_static
  - /study@studies.nightly_apt_trolley: nightly_apt_trolley
  - /study@studies.nightly_cam: nightly_cam
  - /study@studies.nightly_cam_indexing: nightly_cam_indexing
  - /study@studies.nightly_robot: nightly_robot
  - /study@studies.nightly_orbit: nightly_orbit
