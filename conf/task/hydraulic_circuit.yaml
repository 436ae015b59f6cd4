# Five-capacity hydraulic circuit of the seed paper, section 5 (figures 11-23, equation 7).
# SI units. The paper publishes only p* = 20 MPa of the VLP and the operating points of
# figures 14-23 (Q_n1 = 1 or 2 l/s, XSV = 0 or XSVM, a_St = 0 or 1); every other value is
# chosen (physically sound, small industrial valves) or calibrated so that those five
# figure cases behave as the paper describes (each is a test in tests/tasks/hydraulics):
#  * VLP: identical to hydraulic_relief (its KRV is calibrated to section 4, fig. 3). It
#    passes 1 l/s at 22.2 MPa (figs 14-15).
#  * SV: zero-lapped, XSVM = 0.5 mm. W_sv and R_ab are calibrated so that the fully open
#    valve (XSV = XSVM) passes 0.6 l/s at p_n1 = 20 MPa with half of the drop on the A-B
#    line and a quarter on each metering edge: below the 1 l/s of the pump, so with St shut
#    the VLP stays open (figs 16-17). Each edge also leaks laminarly (G_leak = 3e-13
#    m^3/s/Pa: null leakage ~6.6 ml/s at 22 MPa, ~1 % of the valve's 0.6 l/s, a typical
#    catalogue figure): a real critical-centre valve leaks, and without it p_A, p_B are
#    undetermined at XSV = 0. So "all flow through the VLP" (figs 14-15) holds to 0.7 %.
#  * RQ2: the compensator holds dp_SM = p_svp = 1 MPa; RQ_sm is calibrated so that this
#    corresponds to a setting of 1.1 l/s. 1 l/s is then below the setting (RQ2 idle in
#    figs 18-21), 2 l/s above it (RQ2 regulating in figs 22-23). The SVP closes over a
#    0.5 MPa band (Ksvp = AR_svp 0.5 MPa / Xsvpm).
#  * St: fully open (a_St = 1) the RQ2-St branch passes 1 l/s at about 11 MPa < p*
#    (figs 18-19: VLP shut); Q_st = a_St Q_1(dp) (area proportional to a_St).
#  * With 2 l/s and SV, St open the branches pass about 1.9 l/s at 20 MPa: the VLP opens and
#    drains 0.12 l/s (figs 22-23).
# Solver coefficients: c_i = dt x (largest |d balance_i / d p_i| over the 20 x 21 x 11 valve
# map) / 0.9, which by Gershgorin keeps the explicit update stable at every map solution
# with dt = 1 ms. The slow mode is the leak-only A-B pair at XSV = 0 (rate 2 G_leak dt / c_A
# = 3.5e-4 per step): those cases need ~3e4 explicit steps; max_steps = 400000.
# pseudo_transient starts at dt0_ptc = 10 ms (converges on the whole map; 0.1 s does not).
#
# Every field's default, unit, range and note is in the task's Params class
# (`python -m pipeline describe task=hydraulic_circuit`); below: only what differs from it.
defaults:
  - /task_defaults@_here_: hydraulic_circuit
  - _self_
