# Nightly reference sweep of the trolley on the sinusoidal left track: below and above the
# heave mode, independent arms and stiff bar.
defaults:
  - /task@params: apt_trolley
  - _self_
params:
  profile: sine_left
  sideslip_deg: 0.0
grid:
  v: [1.3888888888888888, 4.166666666666667]   # m/s (5 and 15 km/h)
  bar_stiffness: [0.0, 5.0e+7]                 # N/m
