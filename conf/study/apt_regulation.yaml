# Regulation diagrams of the APT facility (paper figs. 5-8): trolley speed 0-20 m/s crossed
# with sideslip 0-6 deg. Fig. 5: p_roll, p_air (alpha_deg = 0); fig. 6: alpha_max_deg vs v;
# fig. 7: v_max vs alpha_deg; fig. 8: arm_axial_force_full_power vs v. 41 x 25 closed-form
# cases, evaluated in one vectorised batch.
defaults:
  - /task@params: apt_static
  - _self_
grid:
  v: {start: 0.0, stop: 20.0, step: 0.5}
  alpha_deg: {start: 0.0, stop: 6.0, step: 0.25}
