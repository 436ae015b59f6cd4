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

Q_n1: 1.0e-3         # m^3/s, pump flow (paper figs 14-23)
XSV: 0.0             # m, SV spool position, |XSV| <= XSVM (paper figs 14-23)
a_St: 0.0            # 1, St opening 0..1 (paper sec. 5)
p_R: 1.0e+5          # Pa, return pressure, absolute (chosen, as hydraulic_relief)
p_vap: 1.0e+3        # Pa, vapour pressure, absolute (chosen); lower bound
rho: 850.0           # kg/m^3, oil density (chosen)
Cd: 0.61             # 1, efflux coefficient of all turbulent orifices (chosen)
p_set: 20.0e+6       # Pa, VLP calibration pressure p* (paper sec. 5)
A_vlp: 5.02655e-5    # m^2, VLP poppet area (as hydraulic_relief)
KRV: 4.79144e+5      # N/m, VLP spring (as hydraulic_relief, calibrated to sec. 4 fig. 3)
XRVM: 5.0e-4         # m, VLP maximum lift (as hydraulic_relief)
Phi_vlp: 0.01        # m, VLP orifice diameter (as hydraulic_relief)
XSVM: 5.0e-4         # m, SV end of travel (chosen)
W_sv: 1.81e-2        # m, SV edge width (calibrated: 0.6 l/s at 20 MPa, see above)
R_ab: 1.667e+10      # Pa s/m^3, A-B laminar line (calibrated with W_sv)
G_leak: 3.0e-13      # m^3/s/Pa, SV edge leakage (chosen, ~1 % of rated SV flow)
RL_sm: 5.0e+8        # kg/s/m^4, SM linear resistance (chosen)
RQ_sm: 3.71901e+11   # kg/m^7, SM quadratic resistance (calibrated: RQ2 setting 1.1 l/s)
p_svp: 1.0e+6        # Pa, SVP regulated pressure drop p* of eq. 7 (chosen)
AR_svp: 5.0e-5       # m^2, SVP poppet area (chosen)
Ksvp: 1.25e+4        # N/m, SVP spring (chosen: 0.5 MPa proportional band)
Xsvp0: 2.0e-3        # m, SVP opening at zero lift (chosen)
Xsvpm: 2.0e-3        # m, SVP maximum travel (chosen = Xsvp0)
W_svp: 1.885e-2      # m, SVP orifice width (chosen: 6 mm spool)
RL_svp: 1.0e+9       # kg/s/m^4, SVP linear resistance (chosen)
RL_st: 2.0e+9        # kg/s/m^4, St linear resistance at a_St = 1 (chosen)
RQ_st: 6.5e+12       # kg/m^7, St quadratic resistance at a_St = 1 (chosen)
solver: pseudo_dynamic   # pseudo_dynamic | pseudo_transient | newton_hybr | newton_lm
c_n1: 3.6e-12        # m^3/Pa, fictitious capacity n1 (calibrated for stability, see above)
c_2: 6.6e-12         # m^3/Pa, fictitious capacity 2 (calibrated)
c_n2: 1.3e-12        # m^3/Pa, fictitious capacity n2 (calibrated)
c_A: 1.7e-12         # m^3/Pa, fictitious capacity A (calibrated)
c_B: 1.7e-12         # m^3/Pa, fictitious capacity B (calibrated)
dt: 1.0e-3           # s, explicit pseudo-time step
dt0_ptc: 1.0e-2      # s, first SER step (pseudo_transient)
dt_max: 1.0e+3       # s, largest SER step
p_0: 1.0e+5          # Pa, initial pressure of all nodes = p_R (paper sec. 5)
ftol: 1.0e-10        # m^3/s, convergence tolerance on every node's flow balance
max_steps: 400000    # 1, step / evaluation budget
