# @package _global_
# Simplified hydraulic system (paper sec. 4): the paper's cases plus a fine Q_u grid
# from -3 to 7 l/s (SI: m^3/s).
defaults:
  - /study@studies.relief_paper: hydraulic_relief_paper
  - /study@studies.relief_qu: hydraulic_relief_qu
