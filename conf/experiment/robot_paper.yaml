# @package _global_
# The 4R SIDEMAR design paper's headline cases alone (also meant for experiment=paper).
defaults:
  - /study@studies.robot_design: robot_design_paper
