# Headline cases of the LARM cam test-bed (paper sec. 6.2, fig. 7-8, Table II).
# "176 rpm + onset" also locates the first contact-loss speed (coarse scan from 150 rpm in
# 25 rpm steps, then brentq on the contact margin, 0.5 rpm tolerance).
# "DC drive ..." cases replace the constant-speed motor by the open-loop DC gearmotor
# (drive: dc_motor); "+ low limit" also locates the lowest set speed with continuous motion
# (scan down from 140 rpm in 20 rpm steps, then brentq on the motion margin, 0.1 rpm).
# "fig. 2 model ..." cases run the 5-dof model with gap (model: five_dof_gap) with the same
# preload, calibrated on the fig. 7 model.
# Kinds: the spring preload F0 = 22 N was calibrated on the paper's "continuous contact from
# ~100 to ~200 rpm, jump above ~200 rpm", so every contact row is `calibrated` (F0); the DC
# motor gain b was calibrated on "no continuous motion below ~100 rpm", so every DC-drive
# motion row is `calibrated` (b); 0.34 s per revolution is 60/176 s (`by_construction`).
defaults:
  - /task@params: cam_follower
  - _self_
cases:
  - {label: "176 rpm + onset", speed_rpm: 176.0, find_onset: true, onset_lo_rpm: 150.0}
  - {label: "120 rpm", speed_rpm: 120.0}
  - {label: "250 rpm", speed_rpm: 250.0}
  - {label: "DC drive 176 rpm + low limit", speed_rpm: 176.0, drive: dc_motor,
     find_low_limit: true, low_lo_rpm: 60.0, low_hi_rpm: 140.0}
  - {label: "DC drive 60 rpm", speed_rpm: 60.0, drive: dc_motor}
  - {label: "fig. 2 model 176 rpm + onset", model: five_dof_gap, speed_rpm: 176.0,
     find_onset: true, onset_lo_rpm: 150.0}
  - {label: "fig. 2 model 250 rpm", model: five_dof_gap, speed_rpm: 250.0}
paper:
  - {case: "176 rpm + onset", column: period, paper: 0.34, unit: s, atol: 0.005,
     kind: by_construction, source: "sec. 6.2: 'a complete rotation of the cam is obtained
     in 0.34 sec' at 176 rpm", note: "60/176 s, follows from the input speed"}
  - {case: "176 rpm + onset", column: contact_lost, paper: false, unit: "",
     kind: calibrated, source: "sec. 6.2", note: "continuous contact between ~100 and ~200
     rpm; spring preload F0 calibrated to this regime"}
  - {case: "120 rpm", column: contact_lost, paper: false, unit: "",
     kind: calibrated, source: "sec. 6.2", note: "continuous contact between ~100 and ~200
     rpm; spring preload F0 calibrated to this regime"}
  - {case: "250 rpm", column: contact_lost, paper: true, unit: "",
     kind: calibrated, source: "sec. 6.2", note: "above ~200 rpm the spring cannot keep
     contact (jump); spring preload F0 calibrated to this regime"}
  - {case: "176 rpm + onset", column: onset_speed_rpm, paper: 200.0, unit: rpm, rtol: 0.05,
     kind: calibrated, source: "sec. 6.2: 'greater than about 200 rpm'",
     note: "spring preload F0 = 22 N calibrated to it (203.9 rpm)"}
  - {case: "DC drive 176 rpm + low limit", column: low_limit_rpm, paper: 100.0, unit: rpm,
     rtol: 0.1, kind: calibrated, source: "sec. 6.2: 'less than about 100 rpm'",
     note: "actuator cannot keep the cam turning below it; DC motor gain b = 0.0135 N m s/rad
     calibrated to it"}
  - {case: "DC drive 176 rpm + low limit", column: continuous_motion, paper: true, unit: "",
     kind: calibrated, source: "sec. 6.2: the test-bed runs at 176 rpm",
     note: "motor gain b calibrated to the ~100 rpm limit"}
  - {case: "DC drive 60 rpm", column: continuous_motion, paper: false, unit: "",
     kind: calibrated, source: "sec. 6.2", note: "no continuous motion below ~100 rpm; motor
     gain b calibrated to it"}
  - {case: "fig. 2 model 176 rpm + onset", column: onset_speed_rpm, paper: 200.0, unit: rpm,
     rtol: 0.05, kind: calibrated, source: "sec. 6.2: 'greater than about 200 rpm'",
     note: "fig. 2 model with the preload F0 calibrated on the fig. 7 model; its other
     elements are chosen, not fitted"}
  - {case: "fig. 2 model 176 rpm + onset", column: contact_lost, paper: false, unit: "",
     kind: calibrated, source: "sec. 6.2", note: "continuous contact between ~100 and ~200
     rpm; preload F0 calibrated on the fig. 7 model"}
  - {case: "fig. 2 model 250 rpm", column: contact_lost, paper: true, unit: "",
     kind: calibrated, source: "sec. 6.2", note: "jump above ~200 rpm; preload F0
     calibrated on the fig. 7 model"}
# The paper's Delta = 0.2 m/s^2 compares its model with its measured signal (fig. 8); there is
# no measured LARM signal here, see cam_identify_paper for the virtual counterpart.
