# Low-thrust relative orbit transfer (seed paper "Optimization of relative orbit transfer with
# low thrust propulsion", eq. 1-38, Table I, figs 6-10). All values SI unless a name ends in
# _deg (degrees, converted to rad inside the task).
#
# Published by the paper: spacecraft 100 kg, Isp 4000 s, |u| <= 2 mN (sec. 4); reference orbits
# of Table I (circular a = 7378 km; eccentric a = 26570 km, e = 0.7 - its i = 1.01 rad, omega and
# Omega do not enter the two-body relative dynamics of eq. 4/5/10); one reference period per
# transfer, four for the multi-revolution case; J = int |u|^2 dt (eq. 34); RK4 inside elements;
# mu_{k+1} = b mu_k with 0.25 < b < 1 (eq. 33).
#
# Not published, chosen here:
#  * relative-orbit family (size_measure radial_amplitude, the default): at phase 0 /
#    pericentre x = rho, x' = 0, y = 0, z = rho tan(incl), z' = 0, y' from eq. 7 (CW) or
#    eq. 13 (eccentric); plane contains the along-track axis. The paper names the size of its
#    figs 9-10 orbits "the radius of the ground projection" (sec. 4) and prints no sizes, so
#    two more readings exist: along_track_amplitude (along-track semi-axis rho, same tilt) and
#    ground_projection_radius (circular ground projection of fig. 2: along-track and
#    cross-track amplitudes rho, radial rho/2; CW only, tilt fields do not apply).
#    phase0_deg / phase1_deg move the start and end points along the orbits (CW only; the
#    paper states no phase: in-plane size changes cost more away from phase 0, e.g. 10 -> 100 m
#    radial in one period J = 5.10e-3 N^2 s at 0 deg, 8.92e-3 at 90 deg). The "about 1.8 / 1.1 /
#    0.17 mN" figures of issue 4 are not in the paper (it prints only plots).
#  * grid N = 8 phases x M = 2 elements, 4 RK4 steps per element; control_basis
#    piecewise_linear: the thrust is linear in each element between its two end nodes, so the
#    node bound |u| <= U_MAX implies eq. 37 at every instant (convexity of the norm along a
#    segment). 208 NLP variables ("hundreds", paper conclusions); J is within 4e-5 of the
#    analytic Gramian optimum when the limit is inactive (0 -> 30 deg). The paper's Lagrange
#    polynomials on Gauss nodes (lagrange_gauss, p = 3) bound the thrust only at the nodes:
#    0 -> 35 deg then flies 2.0245 mN between nodes, and such a case is not ok.
#  * barrier settings (scaled problem: cost J / (U_MAX^2 T), c = kappa (1 - |u|^2/U_MAX^2)):
#    mu0 = 1e-2, b = 0.3, mu_final = 1e-7 (duality gap mu * nodes ~ 5e-6 of the scaled cost),
#    kappa = 10 so that the tanh branch of eq. 32 saturates inside the feasible set;
#    mu_max = 1e3 is where an infeasible request is given up. While the modified barrier
#    (eq. 32, added to the cost: as printed its sign would reward violation) leaves a violation,
#    mu is raised by 1/b (our addition: the paper does not say how mu moves before feasibility).
#    Variable scaling: node-wise thrust scale so that the cost Hessian is the identity, state
#    variables divided by 100 x their scale (state_var_scale): cuts SLSQP iterations ~10x on the
#    eccentric cases. Intermediate subproblems to max(sqp_tol, 0.25 mu) (Newton decrement, i.e.
#    lambda <= 1/2 for the barrier function scaled by 1/mu); the last to 1e-12.
#    SQP engine "newton" (ours): each subproblem step solves the sparse KKT system with the exact
#    Hessian of cost + barrier (LAPACK banded LU, element-by-element order), l1-merit line search,
#    fraction to the boundary; each log subproblem starts on the barrier path extrapolated from
#    the two previous solutions. scipy's SLSQP (dense quasi-Newton, like the paper's SQP) and
#    trust-constr remain selectable and reach the same J (tests); measured in
#    tests/benchmarks/bench_orbit.py against them and against CasADi + IPOPT.
#    Element maps: segment_mode rk4_matrices writes the RK4 map as matrices precomputed per grid
#    (exact: the mass equation does not involve r, v, m), ~150x the sequential loop; auto (the
#    default) uses it on the linear models. On the nonlinear model a compiled, GIL-free RK4
#    kernel with exact sensitivities (numba, tasks/orbit/kernels.py) integrates each element
#    on its own: vectorized one call over all elements, threads chunks shared out to the
#    caller and a thread pool, processes one chunk per loky worker. auto, with >= 2 inner
#    workers and >= 8192 element RK4 steps: threads, else vectorized (every mode gives the
#    same bits, tested; below that, two threads made whole cases slower, 0.84-0.96x at
#    2560 steps, 2026-12-15).
#    Before declaring a request infeasible (modified barrier still violating at mu_max), an
#    exterior-penalty restoration phase (our addition) looks for a feasible point: eq. 32's tanh
#    branch rewards margin at satisfied nodes and can trade it for violation elsewhere. Checked
#    against U*, the smallest peak thrust of any control (minimum-norm duality, every case
#    reports it): infeasible at 0.99 U*, ok at 1.01 U* (tests, experiment orbit_thrust_limit).
#  * Consequence for the cases: with 2 mN a 0 -> 45 deg tilt of a 100 m orbit in one period is
#    infeasible (bang-bang z thrust grows the z amplitude by at most (2/pi) a T / n = 80.6 m <
#    100 m), so the "limit binds" case of the headline study is 0 -> 35 deg (needs 2.21 mN
#    unconstrained, feasible with 2 mN).
#
# Every field's default, unit, range and note is in the task's Params class
# (`python -m pipeline describe task=orbit_transfer`); below: only what differs from it.
defaults:
  - /task_defaults@_here_: orbit_transfer
  - _self_
