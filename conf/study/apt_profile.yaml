# Trolley speed sweep on the paper's road: left track sinusoidal (2.5 m, 50 mm), right track
# flat; v from 1 to 20 km/h (v is in m/s: 1/3.6 ... 20/3.6), with independent trailing arms
# (bar_stiffness 0) and with a stiff bar joining them (5e+7 N/m). Records wheel loads,
# displacements and arm forces (series on axis "t"). 40 cases, ~1-2 s each.
defaults:
  - /task@params: apt_trolley
  - _self_
params:
  profile: sine_left
  sideslip_deg: 0.0
grid:
  v: {start: 0.2777777777777778, stop: 5.555555555555555, num: 20}
  bar_stiffness: [0.0, 5.0e+7]
