# @package _global_
# Headline cases of the orbit-transfer paper alone (the same study the main `paper` job uses).
defaults:
  - /study@studies.orbit_transfer: orbit_transfer_paper
