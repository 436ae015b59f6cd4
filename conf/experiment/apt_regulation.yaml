# @package _global_
# APT regulation diagrams (paper figs. 5-8): speed 0-20 m/s x sideslip 0-6 deg.
defaults:
  - /study@studies.apt_regulation: apt_regulation
