# @package _global_
# Headline cases of the APT paper only (both tasks) with the paper-vs-ours table; the main
# `paper` experiment includes the same two studies.
defaults:
  - /study@studies.apt_static: apt_static_paper
  - /study@studies.apt_trolley: apt_trolley_paper
