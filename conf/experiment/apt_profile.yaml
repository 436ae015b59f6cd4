# @package _global_
# APT trolley on the sinusoidal left track, speed 1-20 km/h, independent arms vs stiff bar.
defaults:
  - /study@studies.apt_profile: apt_profile
