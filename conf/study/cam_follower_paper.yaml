# Headline cases of the LARM cam test-bed (paper sec. 6.2, fig. 7-8, Table II).
# "176 rpm + onset" also locates the first contact-loss speed (coarse scan from 150 rpm in
# 25 rpm steps, then brentq on the contact margin, 0.5 rpm tolerance).
# "DC drive ..." cases replace the constant-speed motor by the open-loop DC gearmotor
# (drive: dc_motor); "+ low limit" also locates the lowest set speed with continuous motion
# (scan down from 140 rpm in 20 rpm steps, then brentq on the motion margin, 0.1 rpm).
defaults:
  - /task@params: cam_follower
  - _self_
task: cam_follower
params: {}
cases:
  - {label: "176 rpm + onset", speed_rpm: 176.0, find_onset: true, onset_lo_rpm: 150.0}
  - {label: "120 rpm", speed_rpm: 120.0}
  - {label: "250 rpm", speed_rpm: 250.0}
  - {label: "DC drive 176 rpm + low limit", speed_rpm: 176.0, drive: dc_motor,
     find_low_limit: true, low_lo_rpm: 60.0, low_hi_rpm: 140.0}
  - {label: "DC drive 60 rpm", speed_rpm: 60.0, drive: dc_motor}
paper:
  - {case: "176 rpm + onset", column: period, paper: 0.34, unit: s, atol: 0.005,
     source: "sec. 6.2", note: "one camshaft revolution at 176 rpm lasts 0.34 s"}
  - {case: "176 rpm + onset", column: contact_lost, paper: false, unit: "",
     source: "sec. 6.2", note: "continuous contact between ~100 and ~200 rpm"}
  - {case: "120 rpm", column: contact_lost, paper: false, unit: "",
     source: "sec. 6.2", note: "continuous contact between ~100 and ~200 rpm"}
  - {case: "250 rpm", column: contact_lost, paper: true, unit: "",
     source: "sec. 6.2", note: "above ~200 rpm the spring cannot keep contact (jump)"}
  - {case: "176 rpm + onset", column: onset_speed_rpm, paper: 200.0, unit: rpm, rtol: 0.05,
     source: "sec. 6.2", note: "'about 200 rpm'; spring preload calibrated to it (22 N)"}
  # rtol 0.1: the paper gives only "about 100 rpm"; agreement is by construction (the DC
  # motor gain b = 0.0135 N m s/rad is calibrated to it), the row guards the calibration
  - {case: "DC drive 176 rpm + low limit", column: low_limit_rpm, paper: 100.0, unit: rpm,
     rtol: 0.1, source: "sec. 6.2", note: "actuator cannot keep the cam turning below
     'about 100 rpm'; calibrated (motor gain b)"}
  - {case: "DC drive 176 rpm + low limit", column: continuous_motion, paper: true, unit: "",
     source: "sec. 6.2", note: "the test-bed runs at 176 rpm"}
  - {case: "DC drive 60 rpm", column: continuous_motion, paper: false, unit: "",
     source: "sec. 6.2", note: "no continuous motion below ~100 rpm"}
# The paper's Delta = 0.2 m/s^2 compares its model with its measured signal (fig. 8); there is
# no measured LARM signal here, see cam_identify_paper for the virtual counterpart.
