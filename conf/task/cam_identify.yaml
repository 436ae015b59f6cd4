# cam_identify: the 8-step identification procedure of sec. 5 of "A characterization of
# cam transmissions through identification of lumped parameters" (IJMC 8(2) 2007) run on
# virtual experiments of the LARM test-bed (cam_follower model, fig. 7).
#
# A hidden true system (Table II values and our cam_follower choices, each scaled by
# 1 + spread*U(-1,1), drawn from seed) is read by virtual instruments: scale (0.1 g),
# static load-deflection of the spring and of the camshaft, free decay of the follower on
# its spring and of the cam on its shaft (log decrement, eq. 4-5), harmonic sweep of the
# camshaft (half power, eq. 6-7), Engler viscometer (eq. 9-10), and the follower
# accelerometer S1 at test and validation speeds, all with relative noise noise_level.
# The procedure sees only these readings (tasks/cam/measurements.py). Non-measurable
# parameters: k_c (start: Table II value), c_c (start: eq. 2 with the eq. 9-10 viscosity),
# mu_guide (start: handbook 0.05). Step 8 tunes the first n_tuned of
# (k_c, c_c, mu_guide, c_rfs, k_s, k_T) with scipy least_squares on log-parameters.
# epsilon: the paper's 0.2 m/s^2 (sec. 6.2), but never below 1.2 x the accelerometer noise
# rms that the procedure estimates on the dwell part of the record (the noise floor).
#
# truth_model: two_dof (default) makes the 'real' system the same fig. 7 model that the
# procedure fits: a self-consistency check of the fit (method check), not evidence that the
# procedure identifies a real transmission. five_dof_gap makes it the fig. 2 model (5 dof,
# Table II cam mass, roller-pin gap; values of conf/task/cam_follower.yaml five_dof_gap
# lines, each scaled by the same spread): the fitted 2-dof parameters are then compared with
# the richer model's equivalents (k_c: series 1/(1/k_f+1/k_r+1/k_g) and modal, the k_c whose
# 2-dof contact mode has the 5-dof contact-mode frequency; c_c: modal damping ratio), and
# the prediction error at holdout_speed_rpm (used by neither fit nor validation) is reported.
#
# Every field's default, unit, range and note is in the task's Params class
# (`python -m pipeline describe task=cam_identify`); below: only what differs from it.
defaults:
  - /task_defaults@_here_: cam_identify
  - _self_
