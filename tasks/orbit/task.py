"""Low-thrust relative orbit transfer (seed paper "Optimization of relative orbit transfer
with low thrust propulsion", eq. 1-38, Table I, figs 6-10). Task ``orbit_transfer``.

One case: a spacecraft (100 kg, Isp 4000 s, |u| <= 2 mN) moves from a start state (a
bounded relative orbit or a fixed point) to a state on a target relative orbit in a given
number of reference periods, minimising J = int |u|^2 dt (eq. 34). The dynamics are CW
(eq. 5, circular reference, time) or the eccentric LTV model (eq. 10, true anomaly); the
transcription is parallel multiple shooting (tasks/orbit/transcription.py) and the NLP is
solved by the paper's barrier method (tasks/orbit/barrier.py). Afterwards the control is
replayed through the full nonlinear model (eq. 4) to measure the linearisation error.
``model: nonlinear`` optimises on eq. 4 itself (warm-started from its linearisation);
with ``j2: true`` the reference and the chaser also feel the Earth's J2 (relative state in
the LVLH frame of the J2-perturbed reference, dynamics.J2Reference; replay of both
spacecraft in the inertial frame).

Every case also reports U* (``thrust_peak_min_N``), the smallest peak thrust any control
needs for the transfer on the linear model (minimum-norm duality,
dynamics.min_peak_thrust): a request with U_max < U* is impossible whatever the
transcription, and the infeasible message says so.

Relative orbit family (both references): at pericentre / phase 0 the state is x = rho,
x' = 0, y = 0, z = rho tan(incl), z' = 0, and y' follows from the bounded-motion condition
(eq. 7 for CW, the periodicity conditions of eq. 13 for the eccentric model). The orbit is
an ellipse of radial amplitude rho (along-track 2 rho on CW) in a plane that contains the
along-track axis and is tilted by ``incl`` from the orbital plane.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from contextlib import nullcontext
from dataclasses import dataclass
from typing import Literal

import numpy as np
from pydantic import model_validator

from tasks.orbit.aside import Aside, Piece
from tasks.orbit.barrier import BarrierOptions, BarrierResult, barrier_solve, solve_subproblem
from tasks.orbit.dynamics import (
    G0,
    J2Reference,
    LTVTransitions,
    ReferenceOrbit,
    cw_closed_form,
    cw_min_energy,
    cw_min_energy_thrust,
    cw_relative_orbit_state,
    frame_from_states,
    ltv_relative_orbit_state,
    ltv_to_time_velocity,
    min_peak_thrust,
)
from tasks.orbit.outputs import ORBIT_TRANSFER_OUTPUTS
from tasks.orbit.replay import LINEARISED, NONLINEAR, replay_eq4, replay_j2
from tasks.orbit.transcription import (
    ElementIntegrator,
    Grid,
    LinearModel,
    ShootingNLP,
    lagrange_basis,
    lagrange_values,
    rk4_elements,
)
from tasks.params import P, Params
from tasks.registry import TaskSpec
from tasks.result import CaseResult, RunContext, Series

try:  # keep BLAS single-threaded inside a case: cases and segments are the parallel level
    from threadpoolctl import threadpool_limits
except ImportError:  # pragma: no cover
    threadpool_limits = None




class OrbitParams(Params):
    """Relative orbit transfer with low thrust (seed paper sections 2-4)."""

    model: Literal["cw", "ltv", "nonlinear"] = P(
        "cw", "", "relative dynamics: Clohessy-Wiltshire (eq. 5, circular reference, time), "
        "eccentric LTV (eq. 10, true anomaly), or the nonlinear two-body relative motion "
        "(eq. 4, time, any reference eccentricity; warm-started from its linearisation)")
    ref_a_m: float = P(7378.0e3, "m", "reference semi-major axis (Table I: 7378 km circular, "
                       "26570 km eccentric)", ge=6.5e6, le=1.0e8)
    ref_e: float = P(0.0, "1", "reference eccentricity (Table I: 0 circular, 0.7 eccentric)",
                     ge=0.0, le=0.9)
    j2: bool = P(False, "", "model='nonlinear' only: add the Earth's J2 zonal perturbation "
                 "(J2 = 1.08262668e-3, R_E = 6378137 m) to the reference and the chaser. The "
                 "reference is flown with point-mass + J2 gravity in the Earth-centred inertial "
                 "frame (z: the Earth's axis) from the Keplerian reference's state at "
                 "pericentre (osculating a, e, ref_incl_deg, ref_argp_deg, node 0); the "
                 "relative state is in that perturbed reference's LVLH frame (x radial, z "
                 "along its angular momentum, y = z x x), the chaser's dynamics the exact "
                 "differential point-mass + J2 gravity plus the frame's rotation terms; "
                 "boundary states as without J2; the replay flies both spacecraft in the "
                 "inertial frame")
    ref_incl_deg: float = P(63.4, "deg", "inclination of the reference orbit to the Earth's "
                            "equator; matters only with j2 (eq. 4 has none). Chosen: 63.4 "
                            "deg, the critical inclination at which J2 leaves the perigee "
                            "fixed: the paper's eccentric reference (26570 km, e = 0.7) is "
                            "the Molniya orbit, flown there; on the circular reference it is "
                            "a mid inclination where J2's out-of-plane frame rotation "
                            "(~ sin 2i) is 80 % of its largest", ge=0.0, le=180.0)
    ref_argp_deg: float = P(0.0, "deg", "argument of pericentre of the reference (circular: "
                            "argument of latitude where the transfer starts) from the "
                            "ascending node; matters only with j2", ge=-360.0, le=360.0)
    start_kind: Literal["orbit", "point"] = P("orbit", "", "start on a relative orbit "
                                              "(rho0, incl0) or at rest at start_point_m "
                                              "(orbit initialisation, fig. 8)")
    size_measure: Literal["radial_amplitude", "along_track_amplitude",
                          "ground_projection_radius"] = P(
        "radial_amplitude", "", "what rho0_m / rho1_m measure: the radial amplitude of an "
        "orbit tilted by incl about the along-track axis, its along-track semi-axis (same "
        "tilt), or the radius of a circular ground projection (fig. 2: along-track and "
        "cross-track amplitudes rho, radial rho/2; the tilt fields do not apply; circular "
        "reference only). The paper (sec. 4, figs 9-10) names the ground-projection radius "
        "and prints no sizes")
    phase0_deg: float = P(0.0, "deg", "phase on the start orbit where the transfer starts "
                          "(0: radial maximum, x = a_x, y = 0; x = a_x cos(phase), "
                          "y = -2 a_x sin(phase)); CW only", ge=-360.0, le=360.0)
    phase1_deg: float = P(0.0, "deg", "phase on the target orbit where the transfer ends, "
                          "counted at the start time: the end state is the target orbit's "
                          "state of that phase carried along the target orbit for the "
                          "transfer duration (whole periods: the end phase); CW only",
                          ge=-360.0, le=360.0)
    rho0_m: float = P(100.0, "m", "size of the start relative orbit, in the reading of "
                      "size_measure (chosen: ~100 m orbits make the 2 mN limit matter, "
                      "issue 4)", ge=0.0, le=1.0e4)
    incl0_deg: float = P(0.0, "deg", "tilt of the start orbit plane about the along-track "
                         "axis, in degrees", ge=-80.0, le=80.0)
    start_point_m: tuple[float, float, float] = P(
        (0.0, -100.0, 0.0), "m", "fixed start position (x, y, z), zero relative velocity "
        "(chosen: 100 m behind the reference, a CW equilibrium); each in [-1e4, 1e4] m")
    rho1_m: float = P(100.0, "m", "size of the target relative orbit, in the reading of "
                      "size_measure", ge=0.0, le=1.0e4)
    incl1_deg: float = P(30.0, "deg", "tilt of the target orbit plane, in degrees (fig. 6: "
                         "inclination change)", ge=-80.0, le=80.0)
    revolutions: float = P(1.0, "1", "transfer duration in reference periods (paper: 1; "
                           "multi-revolution fig. 10: 4)", gt=0.05, le=20.0)
    mass0_kg: float = P(100.0, "kg", "initial spacecraft mass (paper sec. 4)", gt=0.0,
                        le=1.0e4)
    isp_s: float = P(4000.0, "s", "specific impulse (paper sec. 4, ion engine)", gt=0.0,
                     le=1.0e5)
    thrust_max_N: float = P(2.0e-3, "N", "thrust magnitude limit U_MAX (eq. 37, paper: 2 mN)",
                            gt=0.0, le=10.0)
    n_phases: int = P(8, "1", "N, phases of the multiple shooting grid (eq. 16)", ge=1, le=256)
    n_elements: int = P(2, "1", "M, elements per phase (eq. 16)", ge=1, le=64)
    control_basis: Literal["piecewise_linear", "lagrange_gauss"] = P(
        "piecewise_linear", "", "thrust in each element: linear between its two ends (the "
        "node bound then holds at every instant, eq. 37, by convexity of the norm), or the "
        "paper's Lagrange polynomial through control_nodes Gauss points (eq. 25-27; bounded "
        "only at the nodes: such a case is ok only if its dense peak is within the limit)")
    control_nodes: int = P(2, "1", "p, nodal values per element (eq. 25-27): 2 for "
                           "piecewise_linear; polynomial order p-1 for lagrange_gauss",
                           ge=1, le=8)
    rk4_steps: int = P(4, "1", "fixed RK4 steps per element (paper sec. 3.1.1)", ge=1, le=200)
    segment_mode: Literal["auto", "rk4_matrices", "vectorized", "threads", "processes",
                          "sequential"] = P(
        "auto", "", "how element integrations run: auto (rk4_matrices on the linear models; "
        "on the nonlinear model threads with ctx.inner_n_jobs >= 2 from 8192 element RK4 "
        "steps, else vectorized), the RK4 map as precomputed matrices (linear models), one "
        "vectorised batch of all elements (nonlinear: one call of the compiled kernel), "
        "threads/processes (ctx.inner_n_jobs workers; nonlinear: element chunks to the "
        "compiled GIL-free kernel, a thread pool or loky workers), or a sequential loop; "
        "the same results in every mode (linear: to round-off; nonlinear: bit for bit)")
    gradient: Literal["exact", "fd"] = P("exact", "", "sensitivities: exact derivative of the "
                                         "RK4 map, or central finite differences")
    fd_step: float = P(1.0e-6, "1", "relative finite-difference step (gradient = fd)", gt=0.0,
                       le=1e-2)
    nlp_solver: Literal["barrier", "ipopt_peer"] = P(
        "barrier", "", "NLP solver: the paper's barrier method, or the CasADi+IPOPT peer of "
        "the same transcription (optional package casadi)")
    sqp_engine: Literal["newton", "slsqp", "trust-constr"] = P(
        "newton", "", "SQP engine of the equality-constrained subproblems: newton (ours: "
        "exact-Hessian Newton steps on the sparse KKT system, l1-merit line search), or "
        "scipy's SLSQP (dense quasi-Newton, like the paper's Harwell SQP) or trust-constr "
        "(exact Hessian, sparse) for comparison")
    barrier_mu0: float = P(1.0e-2, "1", "initial barrier weight (scaled cost units; chosen)",
                           gt=0.0, le=1e3)
    barrier_b: float = P(0.3, "1", "barrier reduction mu_{k+1} = b mu_k (eq. 33, 0.25 < b < 1)",
                         gt=0.25, lt=1.0)
    barrier_update: Literal["adaptive", "superlinear", "linear"] = P(
        "adaptive", "", "decrease of the barrier weight once feasible: adaptive (ours: "
        "Mehrotra predictor-corrector steps choose the weight at every Newton step down to "
        "barrier_mu_final, then that subproblem is solved as in the other rules; needs the "
        "newton engine with barrier_primal_dual, else it runs as superlinear), superlinear "
        "mu_{k+1} = min(b mu_k, mu_k^1.5) (IPOPT's monotone Fiacco-McCormick rule, ours: "
        "5 instead of 11 weights from 1e-2 to 1e-7) or linear mu_{k+1} = b mu_k (eq. 33)")
    barrier_primal_dual: bool = P(
        True, "", "newton engine: the log barrier's curvature from multipliers of the "
        "thrust constraints (lambda / c, carried from one barrier weight to the next: the "
        "primal-dual step of interior-point methods; ours) instead of the primal mu / c^2 "
        "(false: the paper's primal barrier; same optimum, ~30 % more Newton steps with "
        "the limit active)")
    barrier_mu_final: float = P(1.0e-7, "1", "last barrier weight (duality gap ~ mu * nodes; "
                                "chosen for J to ~1e-5)", gt=0.0, le=1.0)
    barrier_mu_max: float = P(1.0e3, "1", "largest weight tried while infeasible before "
                              "declaring the request infeasible (our addition)", gt=0.0,
                              le=1e8)
    restoration: bool = P(True, "", "when the modified barrier (eq. 32) leaves a violation "
                          "at barrier_mu_max, run an exterior-penalty feasibility "
                          "restoration before giving up (our addition; false: the paper's "
                          "barrier alone)")
    ineq_scale: float = P(10.0, "1", "kappa in c = kappa (1 - |u|^2/U_MAX^2) (chosen: tanh "
                          "branch of eq. 32 saturates inside the feasible set)", gt=0.0,
                          le=1e4)
    state_var_scale: float = P(100.0, "1", "beta: NLP state variables are X / (beta x_scale) "
                               "(chosen: shrinks the states' share of the SQP engine's initial "
                               "Hessian; 100 halves SLSQP iterations on the eccentric cases)",
                               gt=0.0, le=1e6)
    max_outer: int = P(40, "1", "maximum outer (barrier) iterations", ge=1, le=1000)
    sqp_maxiter: int = P(400, "1", "maximum SQP iterations per subproblem", ge=1, le=100000)
    sqp_tol: float = P(1.0e-12, "1", "SQP tolerance (SLSQP ftol / trust-constr gtol)", gt=0.0,
                       le=1e-3)
    sqp_tol_mu: float = P(0.25, "1", "intermediate subproblems are solved to tolerance "
                          "max(sqp_tol, sqp_tol_mu * mu), the last one to sqp_tol (newton: "
                          "Newton decrement dz'H dz <= 0.25 mu, i.e. lambda <= 1/2 for the "
                          "barrier function scaled by 1/mu, inside Newton's quadratic region; "
                          "same J to 1e-10 as 0.01 with 20 % fewer steps)", ge=0.0, le=1.0)
    defect_tol: float = P(1.0e-8, "1", "converged when every continuity/boundary defect is "
                          "below this fraction of the state scale (issue 4)", gt=0.0, le=1e-2)
    time_limit_s: float = P(600.0, "s", "wall-time safeguard of the barrier loop: beyond it the "
                            "case ends not_converged (the only non-deterministic exit)",
                            gt=0.0, le=1e6)
    initial_guess: Literal["blend", "drift", "unconstrained"] = P(
        "blend", "", "element start states: blend of start and target orbits (zero thrust), "
        "coast on the start orbit, or the unconstrained optimum (may violate the limit)")
    nonlinear_check: bool = P(True, "", "replay the control through eq. 4 (scipy DOP853)")

    @model_validator(mode="after")
    def _check(self) -> OrbitParams:
        if self.model == "cw" and self.ref_e != 0.0:
            raise ValueError(f"model='cw' needs ref_e = 0 (circular reference, eq. 5), got "
                             f"ref_e={self.ref_e}; use model='ltv'")
        if max(abs(c) for c in self.start_point_m) > 1.0e4:
            raise ValueError(f"start_point_m={self.start_point_m} m: each coordinate must lie "
                             "in [-1e4, 1e4] m (linearised relative dynamics)")
        if self.control_basis == "piecewise_linear" and self.control_nodes != 2:
            raise ValueError(f"control_nodes={self.control_nodes}: control_basis="
                             "'piecewise_linear' has exactly 2 nodes per element (its ends); "
                             "use control_basis='lagrange_gauss' for other counts")
        if self.j2 and self.model != "nonlinear":
            raise ValueError(f"j2=true needs model='nonlinear' (J2 perturbs the full relative "
                             f"dynamics of eq. 4), got model={self.model!r}")
        if not self.j2:
            for name in ("ref_incl_deg", "ref_argp_deg"):  # defaults: their fields'
                default = type(self).model_fields[name].default
                if getattr(self, name) != default:
                    raise ValueError(f"{name}={getattr(self, name)} applies only with j2=true "
                                     f"(the Keplerian reference needs no orientation); leave "
                                     f"it at its default {default}")
        if self.model == "nonlinear" and self.gradient != "exact":
            raise ValueError("gradient='fd' is not available with model='nonlinear' (exact "
                             "variational sensitivities only)")
        circular = self.model == "cw" or (self.model == "nonlinear" and self.ref_e == 0.0)
        if self.size_measure == "ground_projection_radius":
            if not circular:
                raise ValueError("size_measure='ground_projection_radius' needs model='cw': "
                                 "on an eccentric reference no ground-projection radius is "
                                 "defined (paper sec. 4); use along_track_amplitude")
            for name, default in (("incl0_deg", 0.0), ("incl1_deg", 30.0)):
                if getattr(self, name) != default:
                    raise ValueError(
                        f"{name}={getattr(self, name)} does not apply with size_measure="
                        "'ground_projection_radius' (the circular ground projection fixes "
                        f"the orbit plane, z = 2x); leave {name} at its default {default}")
        for name in ("phase0_deg", "phase1_deg"):
            if not circular and getattr(self, name) != 0.0:
                raise ValueError(f"{name}={getattr(self, name)}: the eccentric transfer "
                                 "starts at pericentre on the symmetric periodic orbit (paper "
                                 f"sec. 4); {name} must be 0 with model='ltv'")
        if self.ref_a_m * (1.0 - self.ref_e) < 6.5e6:
            raise ValueError(f"ref_a_m={self.ref_a_m} and ref_e={self.ref_e} put the pericentre "
                             "below 6500 km")
        return self


# --------------------------------------------------------------------------------------
@dataclass(frozen=True)
class TransferSetup:
    """One transfer before transcription: reference orbit and model, the domain [s0, sf]
    of the independent variable (s for time, rad for the LTV true anomaly), start and
    target-orbit states x0, x1 (model variables: m, m/s or m/rad), the state scales xs
    (7,) and the linear model's transition matrix stm(s) (..., 6, 6) from s0."""

    ref: ReferenceOrbit
    model: LinearModel
    s0: float
    sf: float
    x0: np.ndarray
    x1: np.ndarray
    xs: np.ndarray
    stm: Callable[[np.ndarray], np.ndarray]


@dataclass
class TransferProblem:
    """A transcribed case (:func:`build_problem`): setup, grid, scaled NLP and barrier
    options, the transition matrices Phi at the element bounds, the target state at sf
    (x_final, m and m/s or m/rad), the blend start z_blend and a note for the message."""

    setup: TransferSetup
    grid: Grid
    nlp: ShootingNLP
    opt: BarrierOptions
    Phi: np.ndarray
    x_final: np.ndarray
    z_blend: np.ndarray
    note: str


def _setup(p: OrbitParams) -> TransferSetup:
    """Reference orbit, model, boundary states (model variables) and state scales."""
    ref = ReferenceOrbit(p.ref_a_m, p.ref_e)
    j2ref = (J2Reference(ref, math.radians(p.ref_incl_deg), math.radians(p.ref_argp_deg))
             if p.j2 else None)
    model = LinearModel(p.model, ref, j2ref)
    i0, i1 = math.radians(p.incl0_deg), math.radians(p.incl1_deg)
    ph0, ph1, sm = math.radians(p.phase0_deg), math.radians(p.phase1_deg), p.size_measure
    point = np.r_[np.array(p.start_point_m), 0.0, 0.0, 0.0]
    trans = LTVTransitions(ref.e)  # eccentric: one DOP853 run for the grid and U*'s points
    if p.model == "nonlinear":  # eq. 4 in time; boundary orbits of the linear families
        s0, sf = 0.0, p.revolutions * ref.period
        if ref.e == 0.0:
            x1 = cw_relative_orbit_state(ref.n, p.rho1_m, i1, sm, ph1)
            x0 = cw_relative_orbit_state(ref.n, p.rho0_m, i0, sm, ph0)
        else:
            x1 = ltv_to_time_velocity(ref, 0.0, ltv_relative_orbit_state(ref.e, p.rho1_m, i1,
                                                                         sm))
            x0 = ltv_to_time_velocity(ref, 0.0, ltv_relative_orbit_state(ref.e, p.rho0_m, i0,
                                                                         sm))
        x0 = x0 if p.start_kind == "orbit" else point
        vel = ref.n

        def stm(s: np.ndarray) -> np.ndarray:  # linearisation at the reference, in time
            if ref.e == 0.0:
                return np.stack([cw_closed_form(e, ref.n, s) for e in np.eye(6)], axis=-1)
            th = np.atleast_1d(np.asarray(ref.theta_of(np.asarray(s, dtype=float))))
            uq, inv = np.unique(np.r_[0.0, th], return_inverse=True)
            Pt = trans(uq)[inv[1:]]
            D = np.ones(th.shape + (6,))
            D[..., 3:] = np.asarray(ref.theta_dot(th))[..., None]
            D0 = np.r_[np.ones(3), np.full(3, 1.0 / ref.theta_dot(0.0))]
            return D[..., :, None] * Pt * D0[None, :]
    elif p.model == "cw":
        s0, sf = 0.0, p.revolutions * ref.period
        x1 = cw_relative_orbit_state(ref.n, p.rho1_m, i1, sm, ph1)
        x0 = (cw_relative_orbit_state(ref.n, p.rho0_m, i0, sm, ph0) if p.start_kind == "orbit"
              else np.r_[np.array(p.start_point_m), 0.0, 0.0, 0.0])
        vel = ref.n

        def stm(s: np.ndarray) -> np.ndarray:
            return np.stack([cw_closed_form(e, ref.n, s) for e in np.eye(6)], axis=-1)
    else:
        s0, sf = 0.0, 2.0 * math.pi * p.revolutions
        x1 = ltv_relative_orbit_state(ref.e, p.rho1_m, i1, sm)
        x0 = (ltv_relative_orbit_state(ref.e, p.rho0_m, i0, sm) if p.start_kind == "orbit"
              else np.r_[np.array(p.start_point_m), 0.0, 0.0, 0.0])
        vel = 1.0

        def stm(s: np.ndarray) -> np.ndarray:
            return trans(s)
    L = max(p.rho0_m, p.rho1_m, float(np.max(np.abs(x0[:3]))), float(np.max(np.abs(x1[:3]))),
            1.0)
    xs = np.array([L, L, L, L * vel, L * vel, L * vel, p.mass0_kg])
    return TransferSetup(ref=ref, model=model, s0=s0, sf=sf, x0=x0, x1=x1, xs=xs, stm=stm)


def _coast(ref: ReferenceOrbit, x: np.ndarray, T: float) -> np.ndarray:
    """State (m, m/s) after coasting T (s) from x under eq. 4 from pericentre (DOP853)."""
    y = replay_eq4(np.r_[x, 0.0, 1.0], (NONLINEAR,), np.array([0.0, T]), np.array([T]),
                   np.array([0.0, T]), np.zeros(1), np.zeros((1, 1, 3)), False, ref, 1.0,
                   rtol=1e-12, atol=1e-12 * max(1.0, float(np.max(np.abs(x[:3])))))
    return y[:6]


def _guess(kind: str, nlp: ShootingNLP, grid: Grid, S: TransferSetup, Phi: np.ndarray,
           p: OrbitParams) -> np.ndarray:
    """Initial NLP vector (see ``initial_guess``)."""
    drift = np.einsum("kij,j->ki", Phi[:-1], S.x0)
    target = np.einsum("kij,j->ki", Phi[:-1], S.x1)
    w = ((grid.bounds[:-1] - grid.s0) / (grid.sf - grid.s0))[:, None]
    X6 = drift if kind == "drift" else (1.0 - w) * drift + w * target
    X = np.c_[X6, np.full(grid.K, p.mass0_kg)]
    return nlp.pack(X, np.zeros((grid.K, grid.p, 3)))


def _min_peak(p: OrbitParams, S: TransferSetup, Phi_T: np.ndarray, x_final: np.ndarray) -> float:
    """Smallest peak thrust (N) any control can have for this transfer (linear model).

    Minimum-norm duality on the model's transition matrices (dynamics.min_peak_thrust),
    trapezoidal quadrature on 2000 points per reference period, constant mass.
    """
    ns = int(2000 * p.revolutions) + 1
    s = np.linspace(S.s0, S.sf, ns)
    Phi_s = S.stm(s)  # (ns, 6, 6): Phi(s, s0)
    # B^T Phi(T, s)^T = rows 3:6 of (Phi(T, s0) Phi(s, s0)^-1)^T
    PhiTs = np.einsum("ij,sjk->sik", Phi_T, np.linalg.inv(Phi_s))
    lam_map = np.swapaxes(PhiTs, 1, 2)[:, 3:6, :]
    w = np.full(ns, (S.sf - S.s0) / (ns - 1))
    w[[0, -1]] *= 0.5
    w = w * S.model.gain(s)
    d = x_final - Phi_T @ S.x0
    return min_peak_thrust(lam_map, w, d, p.mass0_kg)[0]


def _min_peak_transcription(nlp: ShootingNLP, mass: float) -> float:
    """Smallest peak nodal thrust (N) any control of this transcription needs (linear model).

    The same minimum-norm duality as :func:`_min_peak`, on the transcription's own map
    from nodal thrusts to the final state, x(T) = Phi x0 + sum_i G_i U_i (constant mass:
    the RK4 sensitivities at U = 0). With piecewise-linear controls the nodal peak is the
    peak at every instant, so a limit below this value is infeasible for the NLP.
    """
    X = np.tile(np.r_[nlp.x_init[:6], mass], (nlp.K, 1))
    U = np.zeros((nlp.K, nlp.p, 3))
    _, Sn = nlp.integrator(X, U, True)
    P = np.eye(6)
    G = np.empty((nlp.K, nlp.p, 6, 3))
    for k in range(nlp.K - 1, -1, -1):
        G[k] = (P @ Sn[k, :6, 7:]).reshape(6, nlp.p, 3).transpose(1, 0, 2)
        P = P @ Sn[k, :6, :6]
    d = nlp.x_final - P @ nlp.x_init[:6]
    lam_map = mass * np.swapaxes(G.reshape(-1, 6, 3), 1, 2)  # (K p, 3, 6)
    return min_peak_thrust(lam_map, np.ones(lam_map.shape[0]), d, mass)[0]


def _peak_dense(grid: Grid, U: np.ndarray) -> float:
    """Largest |u| (N) of the flown control: every element sampled at >= 33 points incl.
    its ends (piecewise-linear controls peak at the ends, so this is exact for them)."""
    m = int(min(257, max(33, 2**16 // grid.K)))
    Lb = lagrange_basis(grid.sig, np.linspace(-1.0, 1.0, m))  # (m, p)
    u = lagrange_values(Lb, U)  # (K, m, 3)
    return float(np.sqrt(np.max(np.einsum("kmc,kmc->km", u, u))))


def _min_peak_one_period(p: OrbitParams, S: TransferSetup) -> float:
    """U* (N) of the same start and target orbits (and phases) in one reference period."""
    one = p.model_copy(update={"revolutions": 1.0})
    S1 = _setup(one)
    Phi = S1.stm(np.array([S1.s0, S1.sf]))
    return _min_peak(one, S1, Phi[-1], Phi[-1] @ S1.x1)


def _gramian(n: float, x0: np.ndarray, xf: np.ndarray, T: float,
             p: OrbitParams) -> tuple[float, float, float]:
    """CW minimum-energy optimum (constant mass): J (N^2 s), peak thrust (N), propellant (kg,
    int |u| dt / (Isp g0), trapezoid on 720 intervals per period)."""
    Jg, lam, _ = cw_min_energy(n, x0, xf, T, p.mass0_kg)
    tt = np.linspace(0.0, T, int(720 * T * n / (2.0 * math.pi)) + 1)
    mag = np.linalg.norm(cw_min_energy_thrust(n, lam, T, p.mass0_kg, tt), axis=1)
    return Jg, float(np.max(mag)), float(np.trapezoid(mag, tt)) / (p.isp_s * G0)


def _control_at(grid: Grid, U: np.ndarray, s: np.ndarray) -> np.ndarray:
    """Thrust (len(s), 3) in N of the element polynomials at s."""
    s = np.atleast_1d(s)
    k = np.clip(np.searchsorted(grid.bounds, s, side="right") - 1, 0, grid.K - 1)
    sig = 2.0 * (s - grid.bounds[k]) / grid.h_el[k] - 1.0
    Lb = lagrange_basis(grid.sig, sig)  # (n, p)
    return np.einsum("nj,njc->nc", Lb, U[k])


def _dense(grid: Grid, X: np.ndarray, U: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """States at every RK4 step (s grid (K*S+1,), states (K*S+1, 7))."""
    Xc = np.ascontiguousarray(X, dtype=float)
    out = [X[:, None, :]]
    if grid.ref_stage is not None or grid.frame_stage is not None:
        from tasks.orbit.kernels import rk4_j2_elements, rk4_nonlinear_elements
    idx = np.arange(grid.K)
    Uc = np.ascontiguousarray(U, dtype=float)
    c = np.ascontiguousarray
    for st in range(grid.steps):
        # nonlinear: the compiled kernel one step at a time (the same arithmetic as the
        # NLP's element maps)
        if grid.frame_stage is not None:  # with J2
            Xn = np.empty_like(Xc)
            rk4_j2_elements(idx, Xc, Uc, c(grid.frame_stage[:, st:st + 1]),
                            c(grid.cm_stage[:, st:st + 1]), grid.hs, c(grid.L_stage[st:st + 1]),
                            grid.model.ref.mu, grid.model.j2ref.k, False, Xn, None)
            Xc = Xn
        elif grid.ref_stage is not None:  # eq. 4
            Xn = np.empty_like(Xc)
            rk4_nonlinear_elements(idx, Xc, Uc, c(grid.ref_stage[:, st:st + 1]),
                                   c(grid.cm_stage[:, st:st + 1]), grid.hs,
                                   c(grid.L_stage[st:st + 1]), grid.model.ref.mu, False, Xn,
                                   None)
            Xc = Xn
        else:
            Xc, _ = rk4_elements(Xc, U, grid.A_stage[:, st:st + 1], grid.g_stage[:, st:st + 1],
                                 grid.cm_stage[:, st:st + 1], grid.hs, grid.L_stage[st:st + 1],
                                 sens=False)
        out.append(Xc[:, None, :])
    traj = np.concatenate(out, axis=1)  # (K, S+1, 7)
    s = grid.bounds[:-1, None] + grid.hs[:, None] * np.arange(grid.steps + 1)[None, :]
    s_all = np.r_[s[:, :-1].ravel(), grid.bounds[-1]]
    x_all = np.r_[traj[:, :-1].reshape(-1, 7), traj[-1, -1][None]]
    return s_all, x_all


def _replay(p: OrbitParams, S: TransferSetup, grid: Grid, U: np.ndarray,
            kinds: tuple[int, ...] = (NONLINEAR, LINEARISED)) -> list[np.ndarray]:
    """Integrate eq. 4 and/or its linearisation (``kinds``) in time with the optimal control
    (scipy DOP853, compiled right-hand side: tasks/orbit/replay.py).

    Returns the final [r (m), v (m/s), m (kg)] of each model of ``kinds``. Elements are
    integrated one by one (the control is only piecewise smooth); the reference true
    anomaly is carried as a state.
    """
    ref, model = S.ref, S.model
    x0 = S.x0
    if p.model == "ltv":
        x0 = ltv_to_time_velocity(ref, 0.0, x0)
    y0 = np.r_[x0, 0.0, p.mass0_kg]  # theta(0) = 0: phase 0 / pericentre
    y = replay_eq4(np.tile(y0, len(kinds)), kinds, grid.bounds, grid.h_el,
                   model.time(grid.bounds), grid.sig, U, p.model == "ltv", ref,
                   p.isp_s * G0, rtol=1e-10, atol=1e-10 * float(np.max(S.xs[:3])))
    return [np.r_[y[8 * b:8 * b + 6], y[8 * b + 7]] for b in range(len(kinds))]


def _replay_j2(p: OrbitParams, S: TransferSetup, grid: Grid, U: np.ndarray) -> np.ndarray:
    """j2: both spacecraft flown in the Earth-centred inertial frame with point-mass + J2
    gravity (scipy DOP853, rtol 1e-12; compiled right-hand side replay.j2_rhs), the thrust
    rotated from the reference's LVLH frame (R from the reference's r, v at every instant);
    returns the chaser's [r (m), v (m/s)] in the reference's LVLH frame at the end
    (rho = R^T dr, rho' = R^T dv - w x rho) and its mass (kg). A formulation independent of
    the kernel's (no rotating-frame terms)."""
    jr = S.model.j2ref
    mu, k = S.ref.mu, jr.k
    yr = jr.initial_state()
    f0 = frame_from_states(mu, k, yr)
    R0, w0 = f0[1:10].reshape(3, 3), f0[16:19]
    x0 = S.x0
    yc = np.r_[yr[:3] + R0 @ x0[:3], yr[3:] + R0 @ (x0[3:6] + np.cross(w0, x0[:3]))]
    vs = math.sqrt(mu / S.ref.a)
    atol = 1e-12 * np.r_[np.full(3, S.ref.a), np.full(3, vs), np.full(3, S.ref.a),
                         np.full(3, vs), p.mass0_kg]
    y = replay_j2(np.r_[yr, yc, p.mass0_kg], grid.bounds, grid.h_el, grid.sig, U, mu, k,
                  p.isp_s * G0, rtol=1e-12, atol=atol)
    fT = frame_from_states(mu, k, y[:6])
    RT, wT = fT[1:10].reshape(3, 3), fT[16:19]
    rho = RT.T @ (y[6:9] - y[:3])
    return np.r_[rho, RT.T @ (y[9:12] - y[3:6]) - np.cross(wT, rho), y[12]]


def _series(res: CaseResult, p: OrbitParams, S: TransferSetup, grid: Grid, X: np.ndarray,
            U: np.ndarray, hist: list[dict[str, float]]) -> None:
    """Trajectory, thrust, mass and solver-history series."""
    s_all, x_all = _dense(grid, X, U)
    t_all = S.model.time(s_all)
    res.series["trajectory/relative"] = Series(x=t_all, values=x_all[:, :3], unit="m",
                                               kind="points3d")
    # thrust on a finer grid than the nodes (polynomials evaluated between them)
    s_f = np.linspace(grid.s0, grid.sf, 16 * grid.K + 1)
    u_f = _control_at(grid, U, s_f)
    mag = np.linalg.norm(u_f, axis=1)
    res.series["thrust/u"] = Series(
        x=S.model.time(s_f), values=np.c_[u_f, mag, np.full_like(mag, p.thrust_max_N)],
        unit="N", labels=("u_x", "u_y", "u_z", "|u|", "U_max"))
    res.series["mass/m"] = Series(x=t_all, values=x_all[:, 6], unit="kg")
    it = np.arange(1, len(hist) + 1, dtype=float)
    for key, unit in (("mu", "1"), ("cost", "N^2 s"), ("max_defect", "1"),
                      ("max_violation", "1"), ("sqp_iterations", "1"), ("log_barrier", "1")):
        res.series[f"solver/{key}"] = Series(x=it, values=[h[key] for h in hist], unit=unit,
                                             axis="iteration")


def run(p: OrbitParams, ctx: RunContext = RunContext()) -> CaseResult:
    """Solve one transfer; see the module docstring."""
    limiter = threadpool_limits(1) if threadpool_limits is not None else nullcontext()
    with limiter:  # numeric errors propagate: the pipeline reports them with file:line
        return _run(p, ctx)


def build_problem(p: OrbitParams, ctx: RunContext = RunContext()) -> TransferProblem:
    """Setup, grid, NLP and barrier options of a case (also used by the peer/benchmark)."""
    S = _setup(p)
    grid = Grid(S.model, S.s0, S.sf, p.n_phases, p.n_elements, p.control_nodes,
                p.rk4_steps, p.isp_s * G0, basis=p.control_basis)
    mode = p.segment_mode
    note = ""
    if mode == "processes" and ctx.inner_prefer == "threads":
        note = " (segment_mode processes ran as threads: no processes inside a worker)"
    integ = ElementIntegrator(grid, mode=mode, n_jobs=max(1, ctx.inner_n_jobs),
                              prefer=ctx.inner_prefer, gradient=p.gradient,
                              fd_dX=p.fd_step * S.xs, fd_dU=p.fd_step * p.thrust_max_N)
    if p.model == "nonlinear" and mode == "rk4_matrices":
        note += " (segment_mode rk4_matrices is for the linear models: ran vectorized)"
    note += f" (segments: {integ.mode_used})" if mode == "auto" else ""
    x_init = np.r_[S.x0, p.mass0_kg]
    Phi = S.stm(grid.bounds)
    x_final = (Phi[-1] @ S.x1 if p.model != "nonlinear"
               else _coast(S.ref, S.x1, S.sf))
    nlp = ShootingNLP(grid, integ, x_init, x_final, p.thrust_max_N, S.xs,
                      ineq_scale=p.ineq_scale, state_var_scale=p.state_var_scale)
    engine = p.sqp_engine
    opt = BarrierOptions(mu0=p.barrier_mu0, b=p.barrier_b, mu_final=p.barrier_mu_final,
                         mu_max=p.barrier_mu_max, max_outer=p.max_outer, engine=engine,
                         sub_maxiter=p.sqp_maxiter, sub_tol=p.sqp_tol, sub_tol_mu=p.sqp_tol_mu,
                         eq_tol=p.defect_tol, time_limit=p.time_limit_s,
                         restore=p.restoration, mu_update=p.barrier_update,
                         primal_dual=p.barrier_primal_dual)
    z_blend = _guess("blend", nlp, grid, S, Phi, p)
    return TransferProblem(setup=S, grid=grid, nlp=nlp, opt=opt, Phi=Phi, x_final=x_final,
                           z_blend=z_blend, note=note)


def _solve_peer(nlp: ShootingNLP, z0: np.ndarray, opt: BarrierOptions) -> BarrierResult | None:
    """CasADi + IPOPT on the same NLP, reported in the barrier result's shape."""
    try:
        from tasks.orbit.peer import solve_ipopt
    except ImportError:
        return None
    try:
        r = solve_ipopt(nlp, z0, tol=opt.sub_tol)
    except ImportError:
        return None
    z = r["z"]
    c = nlp.ineq(z)
    viol = float(np.max(np.maximum(-c, 0.0)))
    defect = nlp.max_defect(z)
    st = str(r["status"])
    status = ("ok" if st == "Solve_Succeeded" and defect <= opt.eq_tol else
              "infeasible" if "Infeasible" in st else "not_converged")
    hist = [{"mu": 0.0, "cost": nlp.J_of(z), "max_defect": defect, "max_violation": viol,
             "sqp_iterations": r["iterations"], "log_barrier": 0.0, "sub_success": 1.0}]
    return BarrierResult(z=z, status=status, message=f"IPOPT: {st}", history=hist, n_outer=1,
                         n_inner=int(r["iterations"]), best_violation=viol)


@dataclass
class TransferSolution:
    """The solves of one case: the barrier (or IPOPT) result br on the case's model, and on
    the nonlinear model the linearised NLP lnlp with its optimum lin (the warm start); the
    unconstrained optimum is in :class:`References`."""

    br: BarrierResult
    lnlp: ShootingNLP | None = None
    lin: BarrierResult | None = None


@dataclass
class References:
    """What a case compares its optimum with, none of which feeds its solve (unless
    ``initial_guess: unconstrained``): the transcription's unconstrained optimum z_unc
    (found in ``n_unc`` integrations), U* (N) of the transfer, of the transcription and of
    the same orbits in one period."""

    z_unc: np.ndarray
    n_unc: int
    U_min: float
    U_min_h: float
    U_min_1: float


def _references(p: OrbitParams, B: TransferProblem) -> References:
    """:class:`References` of the case ``B`` (also computed beside the solve: aside.py)."""
    nlp = B.nlp
    n0 = nlp.n_integrations
    z_unc = solve_subproblem(nlp, B.z_blend, 0.0, "none", B.opt)[0]
    n_unc = nlp.n_integrations - n0
    U_min = _min_peak(p, B.setup, B.Phi[-1], B.x_final)
    U_min_h = _min_peak_transcription(nlp, p.mass0_kg)
    U_min_1 = U_min if p.revolutions == 1.0 else _min_peak_one_period(p, B.setup)
    return References(z_unc, n_unc, U_min, U_min_h, U_min_1)


def _references_of(p: OrbitParams) -> References:
    """:func:`_references` from the parameters alone (a side worker rebuilds the problem,
    while the case builds its own; BLAS on one thread, as in :func:`run`)."""
    limiter = threadpool_limits(1) if threadpool_limits is not None else nullcontext()
    with limiter:
        return _references(p, build_problem(p))


def _solve(p: OrbitParams, B: TransferProblem,
           z_unc: np.ndarray | None = None) -> TransferSolution | None:
    """Initial guess (``unconstrained``: ``z_unc``, solved here if not given), warm start
    (nonlinear: the same NLP on eq. 4 linearised, issue 15) and the constrained solve; None
    if the IPOPT peer is missing."""
    S, grid, nlp, opt = B.setup, B.grid, B.nlp, B.opt
    cost_scale = p.thrust_max_N**2 * nlp.t_total
    if z_unc is None and p.initial_guess == "unconstrained":
        z_unc = solve_subproblem(nlp, B.z_blend, 0.0, "none", opt)[0]
    z0 = {"unconstrained": z_unc, "blend": B.z_blend}.get(
        p.initial_guess, _guess("drift", nlp, grid, S, B.Phi, p))
    lnlp = lin = None
    if p.model == "nonlinear":
        lin_integ = ElementIntegrator(grid, linearised=True, n_jobs=nlp.integrator.n_jobs)
        lnlp = ShootingNLP(grid, lin_integ, nlp.x_init,
                           nlp.x_final, p.thrust_max_N, S.xs, ineq_scale=p.ineq_scale,
                           state_var_scale=p.state_var_scale)
        lin = barrier_solve(lnlp, z0, opt, cost_scale=cost_scale)
        z0 = lin.z
    br = (_solve_peer(nlp, z0, opt) if p.nlp_solver == "ipopt_peer"
          else barrier_solve(nlp, z0, opt, cost_scale=cost_scale))
    return None if br is None else TransferSolution(br, lnlp, lin)


def _status(p: OrbitParams, br: BarrierResult, peak: float, U_min: float,
            U_min_h: float) -> tuple[str, str]:
    """Status and message: a node-only bound flown above the limit is not ok; an
    'infeasible' request that U* shows feasible is not_converged; both say why."""
    status, message = br.status, br.message
    mn = 1e3  # N -> mN in messages
    if status == "ok" and peak > p.thrust_max_N * (1.0 + 1e-6):
        return "not_converged", (
            f"the limit holds at the control nodes but not between them: the flown "
            f"thrust peaks at {peak * mn:.5g} mN > U_MAX = {p.thrust_max_N * mn:.4g} mN "
            f"(control_basis='{p.control_basis}' with {p.control_nodes} nodes bounds "
            f"the polynomial only at its nodes; piecewise_linear bounds it everywhere)"
            f" ({br.message})")
    if status != "infeasible":
        return status, message
    peak_best = p.thrust_max_N * math.sqrt(1.0 + br.best_violation / p.ineq_scale)
    how = ("the paper's modified barrier (eq. 32) alone" if not p.restoration else
           "the modified barrier (eq. 32) and the restoration phase")
    facts = (f"any control needs a peak of at least U* = {U_min * mn:.4g} mN (minimum-norm "
             f"duality, continuous time), this transcription's controls at least "
             f"{U_min_h * mn:.4g} mN; the returned point is the least violating one "
             f"{how} found (peak {peak_best * mn:.4g} mN), not a minimum-peak control")
    if p.thrust_max_N > U_min_h * (1.0 + 1e-3):
        return "not_converged", (
            f"no feasible point found with |u| <= {p.thrust_max_N * mn:.4g} mN by "
            f"{how}, although the transfer is feasible: {facts} ({br.message})")
    return status, (f"infeasible with |u| <= {p.thrust_max_N * mn:.4g} mN in "
                    f"{p.revolutions:g} period(s): {facts} ({br.message})")


def _add_linearisation(res: CaseResult, grid: Grid, sol: TransferSolution, J: float,
                       peak: float) -> None:
    """Nonlinear model: J and peak of the linear optimum, and the relative cost of
    linearising (issue 15). With j2 the linear optimum is still eq. 4's Keplerian
    linearisation (the warm start), so these include J2's share."""
    if sol.lin is None or sol.lnlp is None:
        return
    J_lin = sol.lnlp.J_of(sol.lin.z)
    res.add("J_linearised_N2s", J_lin, "N^2 s")
    res.add("J_linearisation_rel", J / J_lin - 1.0 if J_lin > 0 else 0.0, "1")
    peak_lin = _peak_dense(grid, sol.lnlp.unpack(sol.lin.z)[1])
    res.add("thrust_peak_linearised_N", peak_lin, "N")
    res.add("thrust_peak_linearisation_rel", peak / peak_lin - 1.0 if peak_lin > 0 else 0.0,
            "1")


def _add_references(res: CaseResult, p: OrbitParams, S: TransferSetup,
                    x_final: np.ndarray, U_min: float, U_min_1: float) -> None:
    """The same orbits in one reference period (the paper's multi-revolution remark, sec.
    4: "the fuel consumption will remain almost the same", "the required level of thrust
    could be considerably lower") and, on CW, the Gramian optimum."""
    res.add("thrust_peak_min_one_period_N", U_min_1, "N")
    res.add("thrust_lower_than_one_period", bool(U_min < 0.5 * U_min_1), "")
    if p.model != "cw":
        return
    ref = S.ref
    Jg, peak_g, prop_g = _gramian(ref.n, S.x0, x_final, S.sf, p)
    res.add("J_gramian_N2s", Jg, "N^2 s")
    res.add("thrust_peak_gramian_N", peak_g, "N")
    res.add("propellant_gramian_kg", prop_g, "kg")
    xf1 = cw_closed_form(S.x1, ref.n, ref.period)[0]
    prop_1 = _gramian(ref.n, S.x0, xf1, ref.period, p)[2]
    res.add("propellant_gramian_one_period_kg", prop_1, "kg")
    res.add("propellant_close_to_one_period",
            bool(abs(prop_g / prop_1 - 1.0) <= 0.25) if prop_1 > 0 else True, "")


def _flown(p: OrbitParams, S: TransferSetup, grid: Grid,
           U: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Final states of the control flown on eq. 4 (j2: on the J2 dynamics,
    :func:`_replay_j2`) and on eq. 4's linearisation (Keplerian, without J2) (DOP853)."""
    if p.j2:  # the flown control on the J2 dynamics, in the inertial frame
        lin, = _replay(p, S, grid, U, (LINEARISED,))
        return _replay_j2(p, S, grid, U), lin
    nl, lin = _replay(p, S, grid, U)
    return nl, lin


def _add_replay(res: CaseResult, p: OrbitParams, S: TransferSetup, x_final: np.ndarray,
                flown: tuple[np.ndarray, np.ndarray]) -> None:
    """Misses of the flown control (:func:`_flown`)."""
    xf_si = ltv_to_time_velocity(S.ref, S.sf, x_final) if p.model == "ltv" else x_final
    nl, lin = flown
    res.add("linear_miss_m", float(np.linalg.norm(lin[:3] - xf_si[:3])), "m")
    res.add("nonlinear_miss_m", float(np.linalg.norm(nl[:3] - xf_si[:3])), "m")
    res.add("nonlinear_miss_mps", float(np.linalg.norm(nl[3:6] - xf_si[3:6])), "m/s")


def _run(p: OrbitParams, ctx: RunContext) -> CaseResult:
    # on eq. 4 the references beside the solve when a second worker may take them
    # (aside.py), started before the problem is built here (the worker builds its own
    # meanwhile); else here, first, as always. (On the linear models the references cost
    # about what the worker's rebuild of the problem does: eccentric LTV 32 phases 1.05x,
    # CW 1.08x beside, 2026-12-15 14:41-14:46 UTC.)
    beside = p.model == "nonlinear" and p.initial_guess != "unconstrained"
    started = Aside(ctx if beside else RunContext()).start(_references_of, p)
    B = build_problem(p, ctx)
    S, grid, nlp, opt = B.setup, B.grid, B.nlp, B.opt
    piece = Piece(lambda: _references(p, B), started)
    refs = None if piece.pending else piece.result()
    sol = _solve(p, B, None if refs is None else refs.z_unc)
    if sol is None:
        return CaseResult.failure("nlp_solver='ipopt_peer' needs the casadi package "
                                  "(pip install casadi)")
    br = sol.br
    X, U = nlp.unpack(br.z)
    J = nlp.J_of(br.z)
    peak = _peak_dense(grid, U)
    # the replay cannot be skipped unless the barrier found the request infeasible: fly it
    # here while the references may still be computed beside (flown beside, it waited for
    # them: 1.39x against 1.45-1.52x for the whole case, bench_orbit.py case, 12:38 UTC)
    flown = (_flown(p, S, grid, U) if p.nonlinear_check and br.status != "infeasible"
             else None)
    refs = piece.result()
    n_unc = refs.n_unc if piece.remote else 0  # (counted on this nlp when computed here)
    U_min, U_min_h = refs.U_min, refs.U_min_h
    status, message = _status(p, br, peak, U_min, U_min_h)
    res = CaseResult(status=status, message=message + B.note, iterations=br.n_inner,
                     nfev=nlp.n_integrations + n_unc, residual=nlp.max_defect(br.z))
    J_unc = nlp.J_of(refs.z_unc)
    res.add("J_N2s", J, "N^2 s")
    res.add("J_unconstrained_N2s", J_unc, "N^2 s")
    res.add("J_excess_rel", J / J_unc - 1.0 if J_unc > 0 else 0.0, "1")
    res.add("thrust_peak_N", peak, "N")
    res.add("thrust_peak_nodes_N", float(np.max(np.linalg.norm(U, axis=2))), "N")
    res.add("thrust_peak_unconstrained_N", _peak_dense(grid, nlp.unpack(refs.z_unc)[1]), "N")
    res.add("thrust_limit_active", bool(peak >= (1.0 - 1e-3) * p.thrust_max_N), "")
    res.add("max_violation_rel", max(0.0, peak / p.thrust_max_N - 1.0), "1")
    res.add("max_defect", nlp.max_defect(br.z), "1")
    res.add("max_continuity_defect", nlp.max_continuity_defect(br.z), "1")
    res.add("thrust_peak_min_N", U_min, "N")
    res.add("thrust_peak_min_transcription_N", U_min_h, "N")
    res.add("thrust_margin_rel", p.thrust_max_N / U_min - 1.0 if U_min > 0 else math.inf, "1")
    res.add("restoration_used", bool(br.restoration_used), "")
    _add_linearisation(res, grid, sol, J, peak)
    _add_references(res, p, S, B.x_final, U_min, refs.U_min_1)
    m_f = float(_dense(grid, X, U)[1][-1, 6])  # RK4 mass state at the end
    res.add("propellant_kg", p.mass0_kg - m_f, "kg")
    res.add("delta_v_mps", p.isp_s * G0 * math.log(p.mass0_kg / m_f), "m/s")
    res.add("duration_s", float(S.model.time(np.array(S.sf))), "s")
    res.add("n_nlp_variables", nlp.n, "1")
    res.add("sqp_engine_used", "ipopt" if p.nlp_solver == "ipopt_peer" else opt.engine, "")
    res.add("segment_mode_used", nlp.integrator.mode_used, "")
    res.add("n_eq_constraints", nlp.n_eq, "1")
    res.add("n_ineq_constraints", nlp.n_ineq, "1")
    res.add("n_elements_total", grid.K, "1")
    res.add("outer_iterations", br.n_outer, "1")
    res.add("sqp_iterations", br.n_inner, "1")
    res.add("best_violation_rel", br.best_violation / p.ineq_scale
            if math.isfinite(br.best_violation) else -1.0, "1")
    if p.nonlinear_check and status != "infeasible":
        _add_replay(res, p, S, B.x_final,
                    flown if flown is not None else _flown(p, S, grid, U))
    _series(res, p, S, grid, X, U, br.history)
    return res


TASK = TaskSpec(name="orbit_transfer", version="7", params=OrbitParams, run=run,
                doc="Low-thrust relative orbit transfer: multiple shooting + barrier method",
                outputs=ORBIT_TRANSFER_OUTPUTS)
