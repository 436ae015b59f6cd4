# @package _global_
# The robot part of the nightly suite (the robot rows of experiment=nightly), to check and
# re-bless tests/baselines/robot_design*.parquet alone:
#   python -m pipeline experiment=robot_nightly force=true output_dir=/tmp/robot-nightly
#   python -m pipeline regress --results /tmp/robot-nightly/results --tasks robot_design
defaults:
  - /study@studies.robot_design_paper: robot_design_paper
  - /study@studies.nightly_robot: nightly_robot
