# @package _global_
# Multiple-shooting resolution sweeps (issue 4): shooting node count N for every transfer type,
# and elements per phase M x control polynomial order on the active-limit case.
defaults:
  - /study@studies.orbit_nodes: orbit_nodes
  - /study@studies.orbit_order: orbit_order
