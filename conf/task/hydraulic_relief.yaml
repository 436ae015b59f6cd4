# Simplified hydraulic system of the seed paper, section 4 (figure 1, equations 4-6).
# All values SI. The paper publishes only p_S = 30 MPa and p* = 20 MPa; the rest is chosen
# (physically sound values for a small mineral-oil circuit) or calibrated:
#
# Calibration (tasks/hydraulics/relief.py: calibrate(); a test re-derives these values):
#  * St orifice, dp = RL Q + RQ Q|Q|, passes through two paper points:
#      - fig. 3 (Q_u = 0): Q_st = 1.4 l/s at p_C1 = 23 MPa, i.e. dp = 7 MPa;
#      - fig. 6 (Q_u = 5.95 l/s is the cavitation limit): the VLP is shut (p_C1 < p*), so
#        Q_st = Q_u = 5.95 l/s at p_C1 = p_vap, dp = p_S - p_vap.
#    Two linear equations for (RL, RQ): RL = 4.98712e+9 kg/s/m^4, RQ = 9.19753e+9 kg/m^7.
#    The orifice is mostly laminar (RL Q = 6.98 MPa of the 7 MPa at 1.4 l/s): the paper's
#    figures 3 and 6 together force an almost linear St characteristic.
#  * VLP: 8 mm poppet (A_vlp = 5.02655e-5 m^2), 10 mm seat, C_d = 0.61, preload
#    FRV0 = A_vlp (p* - p_R) = 1000.3 N (cracks at p* = 20 MPa). KRV is calibrated so that
#    at Q_u = 0 the VLP drains exactly the 1.4 l/s of St at 23 MPa (fig. 3):
#    KRV = Cd pi Phi A_vlp (23 MPa - p*) sqrt(2 (23 MPa - p_R)/rho) / 1.4 l/s = 4.79144e+5 N/m
#    (lift 0.31 mm there).
#  * XRVM = 0.5 mm: the poppet saturates at 24.8 MPa, so at p_C1 = p_S the VLP passes only
#    2.54 l/s; a backflow larger than that (here -3 l/s, the end of the paper's sweep range)
#    drives p_C1 above p_S and reverses Q_st (figs 9-10).
#  * p_R = 0.1 MPa absolute (atmospheric tank), p_vap = 1 kPa absolute (mineral oil).
# Consequences checked by tests: Q_u = 0.5 l/s lowers p_C1 and Q_vlp (fig. 4); at 2.5 l/s the
# VLP is shut, p_C1 = 17.5 MPa (fig. 5); Q_u = 7 l/s cavitates (fig. 7); -0.5 l/s raises p_C1
# and lowers Q_st (fig. 8).
#
# Solver: fictitious capacity C_C1 = 1e-12 m^3/Pa (1.5 l of oil at bulk modulus 1.5 GPa) and
# dt = 1 ms. The residual slope is bounded by L = 1/RL + max dQ_vlp/dp = 7.32e-10 m^3/s/Pa, so
# dt L / C = 0.73: the explicit update is monotone (limit 1) and stable (limit 2: dt < 2.73 ms).
#
# Every field's default, unit, range and note is in the task's Params class
# (`python -m pipeline describe task=hydraulic_relief`); below: only what differs from it.
defaults:
  - /task_defaults@_here_: hydraulic_relief
  - _self_
