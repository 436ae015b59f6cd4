# @package _global_
# The cam part of the nightly reference suite (conf/experiment/nightly.yaml), with the same
# study names, so that `python -m pipeline experiment=cam_nightly output_dir=...` followed by
# `python -m pipeline regress --results <output_dir>/results --tasks
# cam_follower,cam_indexing,cam_identify` checks (or --bless re-blesses) the cam baselines
# alone.
defaults:
  - /study@studies.cam_follower_paper: cam_follower_paper
  - /study@studies.cam_indexing_paper: cam_indexing_paper
  - /study@studies.cam_identify_paper: cam_identify_paper
  - /study@studies.nightly_cam: nightly_cam
  - /study@studies.nightly_cam_indexing: nightly_cam_indexing
