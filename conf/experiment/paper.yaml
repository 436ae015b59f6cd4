# @package _global_
# The main job (`python -m pipeline` with no arguments): every implemented paper's headline
# cases, and the paper-vs-ours table. Each study lives in conf/study/<task>_paper.yaml.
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
