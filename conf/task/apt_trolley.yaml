# apt_trolley: reduced multibody model of one APT loading trolley (paper section 5, figs.
# 10-17; the paper used ADAMS, this is a 9-DOF scipy model, see tasks/apt/trolley_model.py).
#
# DOFs: chassis x, y (relative to the arm, held by the bearings), heave, roll, pitch, yaw;
# left and right trailing-arm travel (unsprung masses); steer angle of the tie-rod-linked
# wheels. Default case = fig. 10: flat road, 10 km/h, static sideslip 3 deg.
#
# Published: 120 kN static load, 20 m diameter, single axle with super-single tyres, trailing
# arm suspension with steering by tie rod, 4 rails x 2 ball bearings, sine profile 2.5 m /
# 50 mm on the left track at 10 km/h, Fiala tyres, resistances by eqs. 4-5.
# Unpublished, chosen here:
#  - masses: 12.24 t in all (W_tot/g), 400 kg unsprung per side (wheel 140 kg, hub/brake,
#    half trailing arm); inertias of a 11.4 t box 3.0 x 2.5 x 1.0 m; sprung CG 1.1 m high.
#  - suspension wheel rate 60 kN/m and 8 kN s/m per side (hydro-pneumatic): heave 0.52 Hz,
#    damping ratio 0.22, wheel hop 8.2 Hz. Calibrated to the paper's statement that with
#    independent trailing arms the right wheel is (nearly) unaffected by the left-track
#    sinusoid: the 1.11 Hz excitation (10 km/h / 2.5 m) must lie well above the heave mode,
#    and the bearings (not the springs) must carry the roll moment. With these values the
#    right/left wheel-load oscillation ratio is about 0.18 (stiff bar: about 0.9).
#  - tyre: 1 MN/m radial, 2 kN s/m; cornering and slip stiffness as apt_static (800 kN/rad,
#    1.5 MN per axle at the static load, scaled with each tyre's load); Fiala mu 0.9 / 0.75;
#    contact half length 0.12 m (pneumatic trail 4 cm).
#  - steering: 0.25 m steering arm, 3 cm mechanical trail, tie rod + hydraulic actuator
#    20 MN/m; kingpin inertia 30 kg m^2 and damping give a 32 Hz steer mode.
#  - bearings: 50 MN/m per bearing and direction (ball recirculation carriage in series with
#    its mount; bare carriages reach 1e9), rails at +-1.2 m x +-1.1 m, bearings 0.2 m below
#    and 0.4 m above the CG. rail_misalignment = 0 (fig. 12 cases set 0.2 mm to show how a
#    too stiff, statically indeterminate bearing set loads itself).
#  - stiff bar (fig. 17): bar_stiffness = 5e7 N/m on the difference of the two arm travels.
# Modelling choice: profile_slope_force = true. The road reaction on a point follower acts
# along the profile normal, so it has a travel-direction component -Fz dz_r/ds (s = arc
# length along the wheel's own track); it makes the drive supply the power the profile
# feeds into the vertical motion and dominates the drive-torque oscillation (fig. 14).
# false = vertical tyre force only (task version 2), kept for comparison.
#
# Every field's default, unit, range and note is in the task's Params class
# (`python -m pipeline describe task=apt_trolley`); below: only what differs from it.
defaults:
  - /task_defaults@_here_: apt_trolley
  - _self_
