# @package _global_
# Headline cases of the cam paper only (three tasks) with the paper-vs-ours table; the main
# `paper` experiment should include the same three studies.
defaults:
  - /study@studies.cam_follower: cam_follower_paper
  - /study@studies.cam_indexing: cam_indexing_paper
  - /study@studies.cam_identify: cam_identify_paper
