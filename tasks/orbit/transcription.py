"""Parallel multiple-shooting transcription of the relative transfer (paper section 3.1).

The domain of the independent variable s (time t in s for CW, true anomaly theta in rad
for the eccentric LTV model) is split into N phases of M elements (eq. 16). On each element
the thrust is a Lagrange polynomial through p nodal values (eq. 25-27) placed at the
Gauss-Legendre points of the element, the state [r, v, m] is propagated by fixed-step
classical RK4 (the paper's choice), and continuity defects (eq. 17) join consecutive
elements. The cost J = int |u|^2 dt (eq. 34) is the Gauss quadrature of eq. 21 on the
control nodes (exact for CW, where |u|^2 is a polynomial of degree 2p-2 in t).

Element integrations are independent. ``segment_mode``:

* ``auto`` (default): ``rk4_matrices`` on the linear models; on the nonlinear model
  ``threads`` with two or more inner workers and enough work (:func:`resolve_segment_mode`),
  else ``vectorized``;
* ``rk4_matrices`` (linear models, fastest there): the same RK4 map written as matrices
  precomputed once per grid (:class:`RK4Matrices`; exact because the mass equation does not
  involve the position, velocity or mass), so an evaluation is a few einsums over all
  elements; on the nonlinear model it runs ``vectorized``;
* ``vectorized``: one numpy RK4 stepping all elements at once (linear: state and
  variational equations together; nonlinear: a state pass, then the derivatives of all RK4
  steps of all elements as batched products, :func:`rk4_nonlinear_batched`);
* ``threads``: linear: chunks of elements to joblib threads; nonlinear: one state pass,
  the batched step derivatives split over the threads (numpy releases the GIL in them);
* ``processes``: chunks of elements to joblib processes (each runs the vectorised path);
* ``sequential``: a loop over elements one by one (the baseline of the benchmark).

Sensitivities: ``exact`` differentiates the RK4 map itself (the discrete variational
equations), ``fd`` uses central finite differences of the same map.
"""

from __future__ import annotations

from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from typing import Literal

import numpy as np
from joblib import Parallel, delayed

from tasks.orbit.dynamics import (
    ReferenceOrbit,
    cw_matrix,
    differential_gravity,
    ltv_matrix,
    nonlinear_rhs_batch,
    reference_at,
)

SegmentMode = Literal["auto", "rk4_matrices", "vectorized", "threads", "processes",
                      "sequential"]
Gradient = Literal["exact", "fd"]
ControlBasis = Literal["piecewise_linear", "lagrange_gauss"]

_RK4_C = (0.0, 0.5, 0.5, 1.0)
_RK4_W = (1.0 / 6.0, 1.0 / 3.0, 1.0 / 3.0, 1.0 / 6.0)


# --------------------------------------------------------------------------------------
# linear models in a common form: dr/ds = v, dv/ds = A_rv(s) [r; v] + g(s) u/m
# --------------------------------------------------------------------------------------
@dataclass(frozen=True)
class LinearModel:
    """CW (s = t, s), eccentric LTV (s = theta, rad) or nonlinear (eq. 4, s = t since
    pericentre) relative dynamics with thrust. For ``nonlinear``, :meth:`A` is the
    linearisation at the reference (in time), used for guesses and bounds only."""

    kind: Literal["cw", "ltv", "nonlinear"]
    ref: ReferenceOrbit

    @property
    def in_time(self) -> bool:
        """True when s is time (CW, nonlinear)."""
        return self.kind != "ltv"

    def A(self, s: np.ndarray) -> np.ndarray:
        """State matrix (..., 6, 6) at s (eq. 5, eq. 10, or eq. 4 linearised in time)."""
        s = np.asarray(s, dtype=float)
        if self.kind == "cw":
            return np.broadcast_to(cw_matrix(self.ref.n), s.shape + (6, 6))
        if self.kind == "nonlinear":
            r0, thd, thdd = reference_at(self.ref, s)
            k = self.ref.mu / r0**3
            A = np.zeros(s.shape + (6, 6))
            A[..., 0, 3] = A[..., 1, 4] = A[..., 2, 5] = 1.0
            A[..., 3, 0] = thd**2 + 2 * k
            A[..., 3, 1] = thdd
            A[..., 3, 4] = 2 * thd
            A[..., 4, 0] = -thdd
            A[..., 4, 1] = thd**2 - k
            A[..., 4, 3] = -2 * thd
            A[..., 5, 2] = -k
            return A
        return ltv_matrix(self.ref.e, s)

    def gain(self, s: np.ndarray) -> np.ndarray:
        """Factor turning a thrust acceleration (m/s^2) into d v/ds: 1 (time), 1/theta_dot^2."""
        s = np.asarray(s, dtype=float)
        if self.in_time:
            return np.ones_like(s)
        return 1.0 / self.ref.theta_dot(s) ** 2

    def dtds(self, s: np.ndarray) -> np.ndarray:
        """dt/ds: 1 (time) or 1/theta_dot (s/rad) for the LTV model (eq. 9)."""
        s = np.asarray(s, dtype=float)
        if self.in_time:
            return np.ones_like(s)
        return 1.0 / self.ref.theta_dot(s)

    def time(self, s: np.ndarray) -> np.ndarray:
        """Time (s) at s; for LTV measured from pericentre (Kepler)."""
        return np.asarray(s, dtype=float) if self.in_time else self.ref.time_of(s)


# --------------------------------------------------------------------------------------
# grid and Lagrange control (eq. 16, 25-27)
# --------------------------------------------------------------------------------------
def lagrange_basis(nodes: np.ndarray, sigma: np.ndarray) -> np.ndarray:
    """Lagrange basis values L_j(sigma) (len(sigma), p) through ``nodes`` (eq. 27)."""
    sigma = np.asarray(sigma, dtype=float)
    p = len(nodes)
    L = np.ones(sigma.shape + (p,))
    for j in range(p):
        for k in range(p):
            if k != j:
                L[..., j] *= (sigma - nodes[k]) / (nodes[j] - nodes[k])
    return L


@dataclass
class Grid:
    """Element boundaries, control nodes, cost quadrature and the RK4 stage data.

    ``basis``: ``piecewise_linear`` (p = 2 nodes at the element ends: the thrust is linear
    in each element, so |u| <= U_MAX at the nodes implies it at every instant, by convexity
    of the norm along a segment; eq. 37 holds exactly) or ``lagrange_gauss`` (the paper's
    Lagrange polynomial of eq. 25-27 through p Gauss-Legendre points; a node bound does not
    bound the polynomial between the nodes).
    """

    model: LinearModel
    s0: float
    sf: float
    n_phases: int
    n_elements: int
    p: int
    steps: int
    isp_g0: float
    basis: ControlBasis = "lagrange_gauss"
    bounds: np.ndarray = field(init=False)  # (K+1,) element boundaries in s
    sig: np.ndarray = field(init=False)  # (p,) control nodes on [-1, 1]

    def __post_init__(self) -> None:
        K = self.n_phases * self.n_elements
        self.bounds = np.linspace(self.s0, self.sf, K + 1)
        if self.basis == "piecewise_linear":
            if self.p != 2:
                raise ValueError(f"control_nodes={self.p}: control_basis='piecewise_linear' "
                                 "has exactly 2 nodes per element (its ends)")
            self.sig = np.array([-1.0, 1.0])
            # cost quadrature: 5 Gauss points (exact for |u|^2 of a linear u on CW; on LTV
            # the weight dt/dtheta varies within an element)
            self.sq, self.wq = np.polynomial.legendre.leggauss(5)
        else:
            self.sig, self.wq = np.polynomial.legendre.leggauss(self.p)
            self.sq = self.sig  # quadrature on the nodes: eq. 21 (exact on CW, degree 2p-2)
        self.h_el = np.diff(self.bounds)  # (K,)
        hs = self.h_el / self.steps
        # stage points: (K, steps, 4)
        loc = (np.arange(self.steps)[:, None] + np.array(_RK4_C)[None, :]) / self.steps
        self.s_stage = self.bounds[:-1, None, None] + self.h_el[:, None, None] * loc[None]
        self.hs = hs
        sigma = 2.0 * loc - 1.0
        self.L_stage = lagrange_basis(self.sig, sigma)  # (steps, 4, p)
        self.A_stage = np.ascontiguousarray(self.model.A(self.s_stage)[..., 3:, :])
        self.g_stage = self.model.gain(self.s_stage)
        self.cm_stage = self.model.dtds(self.s_stage) / self.isp_g0
        self.ref_stage = None  # nonlinear: (r0, theta_dot, theta_ddot) at the stages
        if self.model.kind == "nonlinear":
            self.ref_stage = np.stack(reference_at(self.model.ref, self.s_stage), axis=-1)
        # control nodes (K, p) in s
        self.s_ctrl = (self.bounds[:-1, None]
                       + 0.5 * (self.sig[None, :] + 1.0) * self.h_el[:, None])
        # cost J = sum_k U_k^T (Q_k kron I3) U_k (eq. 21), Q_k (p, p) in s (time weights):
        # Q_k = sum_q wt_q L(sigma_q) L(sigma_q)^T over the quadrature points of element k
        s_q = self.bounds[:-1, None] + 0.5 * (self.sq[None, :] + 1.0) * self.h_el[:, None]
        wt_q = 0.5 * self.h_el[:, None] * self.wq[None, :] * self.model.dtds(s_q)  # (K, nq)
        Lq = lagrange_basis(self.sig, self.sq)  # (nq, p)
        self.Q = np.einsum("kq,qi,qj->kij", wt_q, Lq, Lq)
        self.t_total = float(np.sum(wt_q))  # duration (s) by the same quadrature

    @property
    def K(self) -> int:
        """Total number of elements N*M."""
        return self.n_phases * self.n_elements

    def chunk(self, idx: np.ndarray) -> dict[str, np.ndarray]:
        """Stage data of the elements ``idx`` (for a worker)."""
        d = {"A": self.A_stage[idx], "g": self.g_stage[idx], "cm": self.cm_stage[idx],
             "hs": self.hs[idx]}
        if self.ref_stage is not None:
            d["ref"] = self.ref_stage[idx]
            d["mu"] = np.array(self.model.ref.mu)
        return d


# --------------------------------------------------------------------------------------
# vectorised RK4 with exact sensitivities
# --------------------------------------------------------------------------------------
def _rhs(X: np.ndarray, u: np.ndarray, A: np.ndarray, g: np.ndarray,
         cm: np.ndarray) -> np.ndarray:
    """d[r, v, m]/ds for k elements: X (k,7), u (k,3) N, A (k,3,6), g, cm (k,)."""
    out = np.empty_like(X)
    out[:, :3] = X[:, 3:6]
    out[:, 3:6] = (A @ X[:, :6, None])[..., 0] + (g / X[:, 6])[:, None] * u
    out[:, 6] = -cm * np.sqrt(np.einsum("ki,ki->k", u, u))
    return out


def rk4_elements(X0: np.ndarray, U: np.ndarray, A: np.ndarray, g: np.ndarray,
                 cm: np.ndarray, hs: np.ndarray, L: np.ndarray,
                 sens: bool) -> tuple[np.ndarray, np.ndarray | None]:
    """Propagate k elements with fixed-step RK4.

    X0 (k,7) start states [m, m/s or m/rad, kg]; U (k,p,3) nodal thrusts (N); A (k,S,4,3,6),
    g, cm (k,S,4) stage data; hs (k,) step in s; L (S,4,p) Lagrange values at the stages.
    Returns X_end (k,7) and, if ``sens``, d X_end / d[X0, U] as (k, 7, 7 + 3p).
    """
    if sens:
        return _rk4_augmented(X0, U, A, g, cm, hs, L)
    X = X0.copy()
    for st in range(L.shape[0]):
        acc = np.zeros_like(X)
        kq = None
        for q in range(4):
            Xq = X if q == 0 else X + (_RK4_C[q] * hs)[:, None] * kq
            kq = _rhs(Xq, L[st, q] @ U, A[:, st, q], g[:, st, q], cm[:, st, q])
            acc += (_RK4_W[q] * hs)[:, None] * kq
        X = X + acc
    return X, None


def _rk4_augmented(X0: np.ndarray, U: np.ndarray, A: np.ndarray, g: np.ndarray,
                   cm: np.ndarray, hs: np.ndarray,
                   L: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """RK4 of the state and its variational equations together.

    Y = [X | dX/dX0 | dX/dU] (k, 7, 1 + 7 + 3p) is propagated as one array, so every
    stage costs one batched matrix product for the state and all its sensitivities. The
    result is the exact derivative of the RK4 map (same arithmetic as the plain path).
    """
    k, p = U.shape[0], U.shape[1]
    nz = 7 + 3 * p
    Y = np.zeros((k, 7, 1 + nz))
    Y[:, :, 0] = X0
    Y[:, :, 1:8] = np.eye(7)
    DU = np.einsum("sqj,cd->sqcjd", L, np.eye(3)).reshape(L.shape[0], 4, 3, 3 * p)
    hw = [hs[:, None, None] * w for w in _RK4_W]
    ha = [hs[:, None, None] * a for a in _RK4_C]
    for st in range(L.shape[0]):
        acc = np.zeros_like(Y)
        kq = None
        for q in range(4):
            Yq = Y if q == 0 else Y + ha[q] * kq
            u = L[st, q] @ U  # (k, 3) N
            dudU = DU[st, q]  # (3, 3p)
            Aq, gq, cq = A[:, st, q], g[:, st, q], cm[:, st, q]
            m = Yq[:, 6, 0]
            gm = gq / m
            kq = np.empty_like(Y)
            kq[:, :3] = Yq[:, 3:6]
            kq[:, 3:6] = Aq @ Yq[:, :6]
            kq[:, 3:6, 0] += gm[:, None] * u
            kq[:, 3:6, 1:] -= (gm / m)[:, None, None] * u[:, :, None] * Yq[:, 6, None, 1:]
            kq[:, 3:6, 8:] += gm[:, None, None] * dudU[None]
            unorm = np.sqrt(np.einsum("ki,ki->k", u, u))
            safe = np.where(unorm > 0.0, unorm, 1.0)
            dnorm = np.where(unorm[:, None] > 0.0, u / safe[:, None], 0.0)
            kq[:, 6, :8] = 0.0
            kq[:, 6, 0] = -cq * unorm
            kq[:, 6, 8:] = -cq[:, None] * (dnorm @ dudU)
            acc += hw[q] * kq
        Y = Y + acc
    return Y[:, :, 0].copy(), Y[:, :, 1:].copy()


def rk4_nonlinear(X0: np.ndarray, U: np.ndarray, ref: np.ndarray, cm: np.ndarray,
                  hs: np.ndarray, L: np.ndarray, mu: float,
                  sens: bool) -> tuple[np.ndarray, np.ndarray | None]:
    """Fixed-step RK4 of eq. 4 (time domain) for k elements, with exact sensitivities.

    X0 (k,7); U (k,p,3) nodal thrusts (N); ref (k,S,4,3) = (r0, theta_dot, theta_ddot) at
    the stages; cm (k,S,4); hs (k,) step (s); L (S,4,p). Returns X_end (k,7) and, if
    ``sens``, d X_end / d[X0, U] (k, 7, 7 + 3p): the variational equations of the RK4 map
    itself (same arithmetic as the state), as in :func:`_rk4_augmented`.
    """
    k, p = U.shape[0], U.shape[1]
    X = X0.copy()
    Y = None
    if sens:
        Y = np.zeros((k, 7, 7 + 3 * p))
        Y[:, :, :7] = np.eye(7)
        DU = np.einsum("sqj,cd->sqcjd", L, np.eye(3)).reshape(L.shape[0], 4, 3, 3 * p)
    for st in range(L.shape[0]):
        accX = np.zeros_like(X)
        accY = None if Y is None else np.zeros_like(Y)
        kX = kY = None
        for q in range(4):
            a = (_RK4_C[q] * hs)
            Xq = X if q == 0 else X + a[:, None] * kX
            u = L[st, q] @ U
            r = ref[:, st, q]
            f, Jx, Ju = nonlinear_rhs_batch(mu, Xq, u, r[:, 0], r[:, 1], r[:, 2],
                                            cm[:, st, q], jac=sens)
            kX = f
            accX += (_RK4_W[q] * hs)[:, None] * kX
            if Y is not None:
                Yq = Y if q == 0 else Y + a[:, None, None] * kY
                kY = Jx @ Yq
                kY[:, :, 7:] += Ju @ DU[st, q]
                accY += (_RK4_W[q] * hs)[:, None, None] * kY
        X = X + accX
        if Y is not None:
            Y = Y + accY
    return X, Y


def rk4_nonlinear_states(X0: np.ndarray, U: np.ndarray, ref: np.ndarray, cm: np.ndarray,
                         hs: np.ndarray, L: np.ndarray, mu: float, block: int = 1,
                         on_block: Callable[[slice], None] | None = None,
                         out: tuple[np.ndarray, np.ndarray] | None = None,
                         ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """RK4 of eq. 4 for the states only, keeping every stage point.

    Same arguments as :func:`rk4_nonlinear` and the same map to round-off. Everything
    that does not depend on the state is formed once for all stages: the thrust, the
    mass flow -cm |u| (eq. 14 does not involve r, v, m) and the rotating-frame terms of
    eq. 4 as a (3, 6) matrix. Returns X_end (k,7), the stage states Xq (k,S,4,7) and the
    stage thrusts u (k,S,4,3) in N. ``on_block(steps)`` is called after every ``block``
    steps with the slice of steps whose stage states are complete; ``out`` = (Xq, u)
    arrays to fill (u already holding the stage thrusts).
    """
    k, S = X0.shape[0], L.shape[0]
    if out is None:
        u_all = np.einsum("sqj,kjc->ksqc", L, U)
        Xq_all = np.empty((k, S, 4, 7))
    else:
        Xq_all, u_all = out
    km = -cm * np.sqrt(np.einsum("ksqc,ksqc->ksq", u_all, u_all))
    r0, thd, thdd = ref[..., 0], ref[..., 1], ref[..., 2]
    A = np.zeros((k, S, 4, 3, 6))  # [x, y, z, vx, vy, vz] -> rotating-frame acceleration
    A[..., 0, 0] = A[..., 1, 1] = thd**2
    A[..., 0, 1], A[..., 1, 0] = thdd, -thdd
    A[..., 0, 4], A[..., 1, 3] = 2 * thd, -2 * thd
    X = X0.copy()
    for st in range(S):
        accX = np.zeros_like(X)
        kX = np.empty_like(X)
        for q in range(4):
            Xq = X if q == 0 else X + (_RK4_C[q] * hs)[:, None] * kX
            Xq_all[:, st, q] = Xq
            kX = np.empty_like(X)
            kX[:, :3] = Xq[:, 3:6]
            acc = (A[:, st, q] @ Xq[:, :6, None])[..., 0]
            acc += differential_gravity(mu, r0[:, st, q], Xq[:, :3])
            kX[:, 3:6] = acc + u_all[:, st, q] / Xq[:, 6:7]
            kX[:, 6] = km[:, st, q]
            accX += (_RK4_W[q] * hs)[:, None] * kX
        X = X + accX
        if on_block is not None and ((st + 1) % block == 0 or st == S - 1):
            on_block(slice(st - st % block, st + 1))
    return X, Xq_all, u_all


def rk4_step_maps(Xq: np.ndarray, u: np.ndarray, ref: np.ndarray, cm: np.ndarray,
                  hs: np.ndarray, L: np.ndarray, mu: float) -> np.ndarray:
    """Derivative of every RK4 step of eq. 4 w.r.t. its start state and the nodal thrusts.

    From the stage points of :func:`rk4_nonlinear_states` (Xq (k,S,4,7), u (k,S,4,3)):
    with J_q = df/dX and B_q = df/du dU/dU_nodes at stage q, the stage derivatives are
    D_1 = [J_1 | B_1], D_q = [J_q | B_q] + c_q h J_q D_(q-1), and the step map is
    M = [I | 0] + h sum_q w_q D_q, shape (k, S, 7, 7 + 3p). All steps of all elements go
    through each product at once (the chain rule of the RK4 map, exact); J_q D is formed
    from J's structure (kinematic rows, gravity gradient and Coriolis block, mass column).
    """
    k, S, p = Xq.shape[0], Xq.shape[1], L.shape[2]
    n = k * S * 4
    _, Jx, Ju = nonlinear_rhs_batch(mu, Xq.reshape(n, 7), u.reshape(n, 3),
                                    ref[..., 0].ravel(), ref[..., 1].ravel(),
                                    ref[..., 2].ravel(), cm.ravel(), jac=True)
    Jx = Jx.reshape(k, S, 4, 7, 7)
    DU = np.einsum("sqj,cd->sqcjd", L, np.eye(3)).reshape(S, 4, 3, 3 * p)
    B = Ju.reshape(k, S, 4, 7, 3) @ DU[None]  # (k, S, 4, 7, 3p)
    base = np.concatenate([Jx, B], axis=-1)  # [J_q | B_q], (k, S, 4, 7, 7 + 3p)
    h = hs[:, None, None, None]
    D = base[:, :, 0]
    M = (_RK4_W[0] * h) * D
    for q in range(1, 4):
        Jq = Jx[:, :, q]
        JD = np.empty_like(D)  # J_q D by blocks (rows 0-2: velocity, row 6: zero)
        JD[:, :, 0:3] = D[:, :, 3:6]
        JD[:, :, 3:6] = Jq[:, :, 3:6, 0:3] @ D[:, :, 0:3]
        JD[:, :, 3:6] += Jq[:, :, 3:6, 6, None] * D[:, :, 6, None, :]
        JD[:, :, 3] += Jq[:, :, 3, 4, None] * D[:, :, 4]
        JD[:, :, 4] += Jq[:, :, 4, 3, None] * D[:, :, 3]
        JD[:, :, 6] = 0.0
        JD *= _RK4_C[q] * h
        D = JD
        D += base[:, :, q]
        M += (_RK4_W[q] * h) * D
    M[..., :7] += np.eye(7)
    return M


def compose_step_maps(M: np.ndarray) -> np.ndarray:
    """Chain the step maps M (k, S, 7, 7 + 3p) into d X_end / d[X0, U] (k, 7, 7 + 3p).

    Step b after step a: [Phi_b Phi_a | Phi_b Psi_a + Psi_b]; pairs of neighbouring steps
    are composed at once (a tree over the S steps: ~log2 S batched products).
    """
    while M.shape[1] > 1:
        S = M.shape[1]
        a, b = M[:, 0:S - 1:2], M[:, 1:S:2]
        C = b[..., :7] @ a
        C[..., 7:] += b[..., 7:]
        M = np.concatenate([C, M[:, S - 1:]], axis=1) if S % 2 else C
    return M[:, 0]


BATCH_STAGE_ELEMENTS = 512  # element RK4 steps per batched block of step derivatives


def rk4_nonlinear_batched(X0: np.ndarray, U: np.ndarray, ref: np.ndarray, cm: np.ndarray,
                          hs: np.ndarray, L: np.ndarray, mu: float, sens: bool,
                          executor: ThreadPoolExecutor | None = None,
                          ) -> tuple[np.ndarray, np.ndarray | None]:
    """:func:`rk4_nonlinear` as a state pass plus batched step derivatives.

    The states go through RK4 once (all elements together, :func:`rk4_nonlinear_states`);
    the sensitivities are the step maps of :func:`rk4_step_maps` for blocks of steps
    (~BATCH_STAGE_ELEMENTS element steps each, so the arrays stay in cache), chained by
    :func:`compose_step_maps` and then block after block. With an ``executor`` (threads)
    each block's derivatives start as soon as its states are known, so they run beside the
    rest of the state pass and beside each other (numpy releases the GIL inside the
    batched products). Same map as :func:`rk4_nonlinear` to round-off (tested).
    """
    k, S = X0.shape[0], L.shape[0]
    block = int(max(1, min(S, BATCH_STAGE_ELEMENTS // max(1, k))))
    u_all = np.einsum("sqj,kjc->ksqc", L, U)
    Xq_all = np.empty((k, S, 4, 7))
    parts: list = []

    def block_map(sl: slice) -> np.ndarray:
        return compose_step_maps(rk4_step_maps(Xq_all[:, sl], u_all[:, sl], ref[:, sl],
                                               cm[:, sl], hs, L[sl], mu))

    def on_block(sl: slice) -> None:
        parts.append(executor.submit(block_map, sl) if executor is not None
                     else block_map(sl))

    Xe, _, _ = rk4_nonlinear_states(X0, U, ref, cm, hs, L, mu, block,
                                    on_block if sens else None, out=(Xq_all, u_all))
    if not sens:
        return Xe, None
    Y = None
    for part in parts:
        Mb = part.result() if executor is not None else part
        if Y is not None:  # block b after the blocks before it
            Mb[..., 7:] += Mb[..., :7] @ Y[..., 7:]
            Mb[..., :7] = Mb[..., :7] @ Y[..., :7]
        Y = Mb
    return Xe, Y


@dataclass
class RK4Matrices:
    """The RK4 map of every element written as precomputed matrices (exact, not an approximation).

    With d[r,v]/ds = A(s) [r,v] + g(s) u/m and dm/ds = -cm(s) |u|, the mass equation does
    not involve r, v or m, so the RK4 stage masses depend on m0 and U alone, and the RK4
    map of [r, v] is linear in [r0, v0] and in the stage accelerations g u/m:

        y_end = Phi y0 + sum_stages Gamma_stage (g u / m)_stage,
        m_stage = m0 + h C km,   km = -cm |u|   (C: RK4 stage/weight coefficients).

    Phi (k,6,6) and Gamma (k,6,4S,3) are computed once per grid by running the same RK4 on
    unit impulses; each evaluation then costs a few einsums, whatever the number of RK4
    steps, and the sensitivities follow in closed form. Matches :func:`rk4_elements` to
    round-off (tested).
    """

    Phi: np.ndarray  # (K, 6, 6)
    Gamma: np.ndarray  # (K, 6, 4S, 3)
    C: np.ndarray  # (4S, 4S) stage masses: m_stage = m0 + h C km
    wsum: np.ndarray  # (4S,) end mass: m_end = m0 + h wsum . km
    L: np.ndarray  # (4S, p) Lagrange values at the stages
    g: np.ndarray  # (K, 4S) gains
    cm: np.ndarray  # (K, 4S) mass-flow factors: dm/ds = -cm |u| (kg/s per N on CW)
    h: np.ndarray  # (K,) RK4 step

    @classmethod
    def build(cls, A: np.ndarray, g: np.ndarray, cm: np.ndarray, hs: np.ndarray,
              L: np.ndarray) -> RK4Matrices:
        """From the stage data of :class:`Grid` (A (K,S,4,3,6), g, cm (K,S,4), L (S,4,p))."""
        K, S = A.shape[0], A.shape[1]
        ns = 4 * S
        nc = 6 + 3 * ns
        W = np.zeros((K, 6, nc))
        W[:, :, :6] = np.eye(6)
        for st in range(S):
            acc = np.zeros_like(W)
            kq = None
            for q in range(4):
                Wq = W if q == 0 else W + (_RK4_C[q] * hs)[:, None, None] * kq
                kq = np.empty_like(W)
                kq[:, :3] = Wq[:, 3:6]
                kq[:, 3:6] = A[:, st, q] @ Wq
                col = 6 + 3 * (4 * st + q)
                kq[:, 3:6, col:col + 3] += np.eye(3)
                acc += (_RK4_W[q] * hs)[:, None, None] * kq
            W = W + acc
        C = np.zeros((ns, ns))
        w = np.tile(np.array(_RK4_W), S)
        for st in range(S):
            for q in range(4):
                i = 4 * st + q
                C[i, :4 * st] = w[:4 * st]
                if q > 0:
                    C[i, i - 1] += _RK4_C[q]
        return cls(Phi=W[:, :, :6].copy(), Gamma=W[:, :, 6:].reshape(K, 6, ns, 3).copy(),
                   C=C, wsum=w, L=L.reshape(ns, -1), g=g.reshape(K, ns),
                   cm=cm.reshape(K, ns), h=hs.copy())

    def __call__(self, X0: np.ndarray, U: np.ndarray,
                 sens: bool = False) -> tuple[np.ndarray, np.ndarray | None]:
        """X_end (K,7) and, if ``sens``, d X_end / d[X0, U] (K, 7, 7 + 3p), all elements."""
        Phi, Gam, g, cm, h = self.Phi, self.Gamma, self.g, self.cm, self.h
        k, p = U.shape[0], U.shape[1]
        u = np.einsum("sj,kjc->ksc", self.L, U)  # (k, 4S, 3) N
        un = np.sqrt(np.einsum("ksc,ksc->ks", u, u))
        km = -cm * un
        m = X0[:, 6:7] + h[:, None] * (km @ self.C.T)  # stage masses (k, 4S)
        gm = g / m
        acc = gm[:, :, None] * u
        Xe = np.empty((k, 7))
        Xe[:, :6] = np.einsum("kij,kj->ki", Phi, X0[:, :6]) + np.einsum("kisc,ksc->ki", Gam,
                                                                        acc)
        Xe[:, 6] = X0[:, 6] + h * (km @ self.wsum)
        if not sens:
            return Xe, None
        ns = self.L.shape[0]
        Sn = np.zeros((k, 7, 7 + 3 * p))
        Sn[:, :6, :6] = Phi
        v = np.einsum("kisc,ksc->kis", Gam, (gm / m)[:, :, None] * u)  # (k, 6, 4S)
        Sn[:, :6, 6] = -v.sum(axis=2)  # d m_stage / d m0 = 1
        safe = np.where(un > 0.0, un, 1.0)
        dn = np.where(un[:, :, None] > 0.0, u / safe[:, :, None], 0.0)  # d|u|/du
        # d km / d U_(j,c) = -cm dn_c L_j, laid out (k, 4S, p*3)
        Dkm = (-(cm[:, :, None, None] * self.L[None, :, :, None]) * dn[:, :, None, :]).reshape(
            k, ns, 3 * p)
        dm = h[:, None, None] * (self.C @ Dkm)  # d m_stage / dU (k, 4S, 3p)
        GL = np.swapaxes(Gam * gm[:, None, :, None], 2, 3) @ self.L  # (k, 6, 3, p)
        Sn[:, :6, 7:] = np.swapaxes(GL, 2, 3).reshape(k, 6, 3 * p) - v @ dm
        Sn[:, 6, 6] = 1.0
        Sn[:, 6, 7:] = h[:, None] * (self.wsum @ Dkm)
        return Xe, Sn


def _fd_sens(X0: np.ndarray, U: np.ndarray, A: np.ndarray, g: np.ndarray, cm: np.ndarray,
             hs: np.ndarray, L: np.ndarray, dX: np.ndarray, dU: float) -> np.ndarray:
    """Central finite-difference sensitivities (k, 7, 7 + 3p), all perturbations batched."""
    k, p = U.shape[0], U.shape[1]
    nz = 7 + 3 * p
    Xb = np.repeat(X0[None], 2 * nz, axis=0)  # (2nz, k, 7)
    Ub = np.repeat(U.reshape(k, 3 * p)[None], 2 * nz, axis=0)
    steps = np.concatenate([dX, np.full(3 * p, dU)])
    for i in range(nz):
        for sgn, row in ((1.0, 2 * i), (-1.0, 2 * i + 1)):
            if i < 7:
                Xb[row, :, i] += sgn * steps[i]
            else:
                Ub[row, :, i - 7] += sgn * steps[i]
    tile = (2 * nz,) + (1,) * (A.ndim - 1)
    Xe, _ = rk4_elements(Xb.reshape(-1, 7), Ub.reshape(-1, p, 3), np.tile(A, tile),
                         np.tile(g, (2 * nz, 1, 1)), np.tile(cm, (2 * nz, 1, 1)),
                         np.tile(hs, 2 * nz), L, sens=False)
    Xe = Xe.reshape(2 * nz, k, 7)
    S = (Xe[0::2] - Xe[1::2]) / (2.0 * steps[:, None, None])  # (nz, k, 7)
    return np.transpose(S, (1, 2, 0))


def _integrate_chunk(X0: np.ndarray, U: np.ndarray, data: dict[str, np.ndarray], L: np.ndarray,
                     sens: bool, gradient: str, dX: np.ndarray, dU: float,
                     stepwise: bool = False) -> tuple[np.ndarray, np.ndarray | None]:
    """Worker body: one chunk of elements (module-level so processes can pickle it).

    Nonlinear dynamics: the batched path, or with ``stepwise`` the RK4 of state and
    variational equations stage by stage (:func:`rk4_nonlinear`, the sequential baseline).
    """
    if "ref" in data:  # nonlinear dynamics (exact sensitivities only)
        f = rk4_nonlinear if stepwise else rk4_nonlinear_batched
        return f(X0, U, data["ref"], data["cm"], data["hs"], L, float(data["mu"]), sens)
    if not sens or gradient == "exact":
        return rk4_elements(X0, U, data["A"], data["g"], data["cm"], data["hs"], L, sens)
    Xe, _ = rk4_elements(X0, U, data["A"], data["g"], data["cm"], data["hs"], L, False)
    return Xe, _fd_sens(X0, U, data["A"], data["g"], data["cm"], data["hs"], L, dX, dU)


AUTO_THREADS_MIN_STEPS = 512  # element RK4 steps (K x steps) from which auto uses threads


def resolve_segment_mode(mode: SegmentMode, nonlinear: bool, n_jobs: int,
                         n_steps: int) -> SegmentMode:
    """The mode ``auto`` stands for: rk4_matrices on linear models; on the nonlinear model
    threads when n_jobs >= 2 and the grid has at least AUTO_THREADS_MIN_STEPS element RK4
    steps (the batched step derivatives then outweigh the serial state pass), else
    vectorized. Other modes are returned as given, rk4_matrices on the nonlinear model as
    vectorized."""
    if mode == "auto":
        if not nonlinear:
            return "rk4_matrices"
        return "threads" if n_jobs >= 2 and n_steps >= AUTO_THREADS_MIN_STEPS else "vectorized"
    if mode == "rk4_matrices" and nonlinear:
        return "vectorized"
    return mode


@dataclass
class ElementIntegrator:
    """Integrates all elements of a grid in the configured mode (``auto`` by default);
    ``mode_used`` is the mode that runs."""

    grid: Grid
    mode: SegmentMode = "auto"
    n_jobs: int = 1
    prefer: Literal["threads", "processes"] = "threads"
    gradient: Gradient = "exact"
    fd_dX: np.ndarray | None = None
    fd_dU: float = 1e-6
    linearised: bool = False  # nonlinear grid: integrate its linearisation at the reference

    def __post_init__(self) -> None:
        K = self.grid.K
        g = self.grid
        nonlin = g.ref_stage is not None and not self.linearised
        if nonlin and self.gradient != "exact":
            raise ValueError("gradient='fd' is not available for model='nonlinear'")
        mode = resolve_segment_mode(self.mode, nonlin, self.n_jobs, K * g.steps)
        if self.linearised:
            mode = "rk4_matrices"
        if mode == "processes" and self.prefer != "processes":
            mode = "threads"  # no processes inside a worker
        self.mode_used: SegmentMode = mode
        self._nonlin = nonlin
        self._maps = (RK4Matrices.build(g.A_stage, g.g_stage, g.cm_stage, g.hs, g.L_stage)
                      if mode == "rk4_matrices" else None)
        n_par = max(1, self.n_jobs) if mode in ("threads", "processes") else 1
        if mode == "sequential":
            self._chunks = [np.array([i]) for i in range(K)]
        elif mode == "processes" or (mode == "threads" and not nonlin):
            self._chunks = [c for c in np.array_split(np.arange(K), n_par) if len(c)]
        else:  # one batch (nonlinear threads split the batched derivatives inside)
            self._chunks = [np.arange(K)]
        self._data = [self.grid.chunk(c) for c in self._chunks]
        if not nonlin:
            for d in self._data:
                d.pop("ref", None)
        if self.fd_dX is None:
            self.fd_dX = np.full(7, 1e-6)
        self.backend = "processes" if mode == "processes" else "threads"
        self._pool = None
        self._executor = None
        if n_par > 1 and K > 1:
            if nonlin and mode == "threads":
                self._executor = ThreadPoolExecutor(n_par)
            else:
                self._pool = Parallel(n_jobs=n_par, prefer=self.backend)

    def __call__(self, X0: np.ndarray, U: np.ndarray,
                 sens: bool) -> tuple[np.ndarray, np.ndarray | None]:
        """X_end (K,7) and sensitivities (K,7,7+3p) or None."""
        if self._maps is not None and (not sens or self.gradient == "exact"):
            return self._maps(X0, U, sens=sens)
        L = self.grid.L_stage
        if self._nonlin and self.mode_used in ("vectorized", "threads"):
            d = self._data[0]
            return rk4_nonlinear_batched(X0, U, d["ref"], d["cm"], d["hs"], L,
                                         float(d["mu"]), sens, executor=self._executor)
        args = (sens, self.gradient, self.fd_dX, self.fd_dU, self.mode_used == "sequential")
        if self._pool is None and len(self._chunks) == 1:
            return _integrate_chunk(X0, U, self._data[0], L, *args)
        jobs = [delayed(_integrate_chunk)(X0[c], U[c], d, L, *args)
                for c, d in zip(self._chunks, self._data, strict=True)]
        outs = self._pool(jobs) if self._pool is not None else [
            j[0](*j[1], **j[2]) for j in jobs]
        Xe = np.concatenate([o[0] for o in outs])
        S = np.concatenate([o[1] for o in outs]) if sens else None
        return Xe, S


# --------------------------------------------------------------------------------------
# the NLP (eq. 21-23, 34-38)
# --------------------------------------------------------------------------------------
@dataclass
class ShootingNLP:
    """Scaled NLP of the transfer: variables z = [X_k / (beta xs), U_i / us_i].

    The node-wise control scale us_i = u_max / sqrt(2 W_i) makes the cost F = 1/2 |v|^2
    (unit Hessian, which is also the SQP engine's initial quasi-Newton matrix), and beta
    (``state_var_scale``) shrinks the states' share of the reduced Hessian.

    Equalities (scaled by xs): initial state incl. mass (eq. 35-36), continuity defects
    between consecutive elements (eq. 17), final position/velocity (eq. 35).
    Inequalities: c = kappa (1 - |U|^2/u_max^2) >= 0 at every control node (eq. 37-38);
    kappa scales c so that the modified barrier's tanh branch (eq. 32) saturates well inside
    the feasible region and only nodes near or past the limit are pushed.
    Objective: F = J / (u_max^2 (t_f - t_0)), J = sum w |u|^2 (eq. 21, 34).
    """

    grid: Grid
    integrator: ElementIntegrator
    x_init: np.ndarray  # (7,) [r, v, m] at s0
    x_final: np.ndarray  # (6,) [r, v] at sf
    u_max: float  # N
    xs: np.ndarray  # (7,) state scales
    ineq_scale: float = 10.0  # kappa in c = kappa (1 - |U|^2/u_max^2)
    state_var_scale: float = 1.0  # beta
    _cache_key: bytes | None = field(default=None, init=False)
    _cache: tuple | None = field(default=None, init=False)
    n_integrations: int = field(default=0, init=False)

    def __post_init__(self) -> None:
        g = self.grid
        self.K, self.p = g.K, g.p
        self.nX = 7 * self.K
        self.nU = 3 * self.p * self.K
        self.n = self.nX + self.nU
        self.n_eq = 7 * self.K + 6
        self.n_ineq = self.K * self.p
        self.t_total = g.t_total
        Qn = g.Q / self.t_total  # (K, p, p): F = sum_k U_k^T Qn_k U_k / u_max^2
        dg = np.einsum("kii->ki", Qn)
        self.us = self.u_max / np.sqrt(2.0 * dg.ravel())  # (K*p,) N per unit variable
        self.r = (self.us / self.u_max) ** 2  # |U_i/u_max|^2 = r_i |v_i|^2
        usk = self.us.reshape(self.K, self.p) / self.u_max
        self.Qs = Qn * usk[:, :, None] * usk[:, None, :]  # scaled: F = sum v_i.v_j Qs_ij
        off = self.Qs - np.einsum("ki,ij->kij", np.einsum("kii->ki", self.Qs),
                                  np.eye(self.p))
        self._cost_blocks = None
        if np.any(off != 0.0):  # non-diagonal quadrature (piecewise-linear controls)
            nu = 3 * self.p
            cols = self.nX + nu * np.arange(self.K)[:, None] + np.arange(nu)[None, :]
            self._cost_blocks = (cols, 2.0 * np.einsum("kij,cd->kicjd", off, np.eye(3))
                                 .reshape(self.K, nu, nu))
        self.zx = self.xs * self.state_var_scale
        self._jac_pattern()

    def _jac_pattern(self) -> None:
        """Row/column indices of the nonzeros of :meth:`eq_jac_sparse`, in data order."""
        K, nu = self.K, 3 * self.p
        rows, cols = [np.arange(7)], [np.arange(7)]  # initial state (eq. 35-36)
        for k in range(K):
            r = 7 + 7 * k
            nr = 7 if k < K - 1 else 6
            rr = r + np.arange(nr)
            rows.append(np.repeat(rr, 7))
            cols.append(np.tile(7 * k + np.arange(7), nr))
            rows.append(np.repeat(rr, nu))
            cols.append(np.tile(self.nX + nu * k + np.arange(nu), nr))
            if k < K - 1:
                rows.append(rr)
                cols.append(7 * (k + 1) + np.arange(7))
        self._jrows = np.concatenate(rows)
        self._jcols = np.concatenate(cols)
        self.eq_jac_pattern = (self._jrows, self._jcols)
        nc = self.K * self.p
        self.ineq_cols = self.nX + 3 * np.arange(nc)[:, None] + np.arange(3)[None, :]
        # KKT order element by element (X_k, U_k, defect rows of k): a banded KKT matrix
        order = [self.n + np.arange(7)]
        for k in range(K):
            nr = 7 if k < K - 1 else 6
            order += [7 * k + np.arange(7), self.nX + nu * k + np.arange(nu),
                      self.n + 7 + 7 * k + np.arange(nr)]
        self.kkt_order = np.concatenate(order)

    # ---- packing ------------------------------------------------------------------
    def unpack(self, z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Physical X (K,7) and U (K,p,3) in N from the scaled vector."""
        X = z[:self.nX].reshape(self.K, 7) * self.zx
        U = (z[self.nX:].reshape(-1, 3) * self.us[:, None]).reshape(self.K, self.p, 3)
        return X, U

    def pack(self, X: np.ndarray, U: np.ndarray) -> np.ndarray:
        """Scaled vector from physical X (K,7) and U (K,p,3)."""
        return np.concatenate([(X / self.zx).ravel(),
                               (U.reshape(-1, 3) / self.us[:, None]).ravel()])

    # ---- objective -----------------------------------------------------------------
    def cost(self, z: np.ndarray) -> tuple[float, np.ndarray]:
        """Scaled cost F and gradient."""
        v = z[self.nX:].reshape(self.K, self.p, 3)
        Qv = np.einsum("kij,kjc->kic", self.Qs, v)
        F = float(np.einsum("kic,kic->", v, Qv))
        gr = np.zeros(self.n)
        gr[self.nX:] = 2.0 * Qv.ravel()
        return F, gr

    def cost_hess_diag(self) -> np.ndarray:
        """Diagonal of the (constant) Hessian of F."""
        d = np.zeros(self.n)
        d[self.nX:] = np.repeat(2.0 * np.einsum("kii->ki", self.Qs).ravel(), 3)
        return d

    def cost_hess_blocks(self) -> tuple[np.ndarray, np.ndarray] | None:
        """Off-diagonal part of F's Hessian as blocks: (cols (K, 3p), values (K, 3p, 3p)).

        None when the Hessian is diagonal (controls on the Gauss nodes).
        """
        return self._cost_blocks

    def J_of(self, z: np.ndarray) -> float:
        """Physical cost J (N^2 s)."""
        return self.cost(z)[0] * self.u_max**2 * self.t_total

    # ---- inequalities ----------------------------------------------------------------
    def ineq(self, z: np.ndarray) -> np.ndarray:
        """c_i = kappa (1 - |U_i/u_max|^2) at every control node, (K*p,)."""
        v = z[self.nX:].reshape(-1, 3)
        return self.ineq_scale * (1.0 - self.r * np.einsum("ic,ic->i", v, v))

    def ineq_grad_blocks(self, z: np.ndarray) -> np.ndarray:
        """d c_i / d v_i (K*p, 3); c_i depends on its own node only."""
        return -2.0 * self.ineq_scale * self.r[:, None] * z[self.nX:].reshape(-1, 3)

    def ineq_jac(self, z: np.ndarray) -> np.ndarray:
        """Dense Jacobian (K*p, n) of :meth:`ineq`."""
        nc = self.n_ineq
        Jc = np.zeros((nc, self.n))
        cols = self.nX + 3 * np.arange(nc)[:, None] + np.arange(3)[None, :]
        Jc[np.arange(nc)[:, None], cols] = self.ineq_grad_blocks(z)
        return Jc

    def ineq_hess(self, z: np.ndarray, w: np.ndarray) -> np.ndarray:
        """sum_i w_i Hess(c_i) (n, n): -2 w_i on the 3 variables of node i."""
        d = np.zeros(self.n)
        d[self.nX:] = np.repeat(-2.0 * self.ineq_scale * self.r * np.asarray(w), 3)
        return np.diag(d)

    # ---- equalities ------------------------------------------------------------------
    def _propagate(self, z: np.ndarray, sens: bool) -> tuple:
        """Integrate all elements at z (cached on z; sensitivities if asked or cached)."""
        key = z.tobytes()
        if self._cache_key == key and (self._cache[3] is not None or not sens):
            return self._cache
        X, U = self.unpack(z)
        Xe, S = self.integrator(X, U, sens)
        self.n_integrations += 1
        self._cache_key, self._cache = key, (X, U, Xe, S)
        return self._cache

    def eq(self, z: np.ndarray) -> np.ndarray:
        """Scaled equality residuals (7K + 6,)."""
        X, U, Xe, _ = self._propagate(z, sens=False)
        xs = self.xs
        r0 = (X[0] - self.x_init) / xs
        d = ((Xe[:-1] - X[1:]) / xs).ravel()
        rf = (Xe[-1, :6] - self.x_final) / xs[:6]
        return np.concatenate([r0, d, rf])

    def eq_jac(self, z: np.ndarray) -> np.ndarray:
        """Dense Jacobian (7K + 6, n) of :meth:`eq`."""
        X, U, Xe, S = self._propagate(z, sens=True)
        K, p, xs = self.K, self.p, self.xs
        Jm = np.zeros((self.n_eq, self.n))
        beta = self.state_var_scale
        Jm[:7, :7] = beta * np.eye(7)
        # scaled sensitivities: rows / xs, X columns * beta xs, U columns * us
        Sx = S[:, :, :7] * self.zx[None, None, :] / xs[None, :, None]
        ucs = np.repeat(self.us.reshape(K, p), 3, axis=1)  # (K, 3p)
        Su = S[:, :, 7:] * ucs[:, None, :] / xs[None, :, None]
        nu = 3 * p
        for k in range(K):
            r = 7 + 7 * k
            ucol = self.nX + nu * k
            if k < K - 1:
                Jm[r:r + 7, 7 * k:7 * k + 7] = Sx[k]
                Jm[r:r + 7, 7 * (k + 1):7 * (k + 1) + 7] = -beta * np.eye(7)
                Jm[r:r + 7, ucol:ucol + nu] = Su[k]
            else:
                Jm[r:r + 6, 7 * k:7 * k + 7] = Sx[k, :6]
                Jm[r:r + 6, ucol:ucol + nu] = Su[k, :6]
        return Jm

    def eq_jac_values(self, z: np.ndarray) -> np.ndarray:
        """Nonzeros of the equality Jacobian in the order of ``eq_jac_pattern``."""
        X, U, Xe, S = self._propagate(z, sens=True)
        K, p, xs = self.K, self.p, self.xs
        beta = self.state_var_scale
        Sx = S[:, :, :7] * self.zx[None, None, :] / xs[None, :, None]
        ucs = np.repeat(self.us.reshape(K, p), 3, axis=1)
        Su = S[:, :, 7:] * ucs[:, None, :] / xs[None, :, None]
        parts = [np.full(7, beta)]
        mid = np.concatenate([Sx[:-1].reshape(K - 1, 49), Su[:-1].reshape(K - 1, 21 * p),
                              np.full((K - 1, 7), -beta)], axis=1)
        parts.append(mid.ravel())
        parts += [Sx[-1, :6].ravel(), Su[-1, :6].ravel()]
        return np.concatenate(parts)

    def ineq_hess_diag(self, z: np.ndarray, w: np.ndarray) -> np.ndarray:
        """Diagonal (n,) of sum_i w_i Hess(c_i) (the Hessians are diagonal)."""
        d = np.zeros(self.n)
        d[self.nX:] = np.repeat(-2.0 * self.ineq_scale * self.r * np.asarray(w), 3)
        return d

    # ---- helpers ---------------------------------------------------------------------
    def max_defect(self, z: np.ndarray) -> float:
        """Largest scaled continuity/boundary residual (fraction of the state scale)."""
        return float(np.max(np.abs(self.eq(z))))

    def max_continuity_defect(self, z: np.ndarray) -> float:
        """Largest scaled continuity defect between elements only (eq. 17)."""
        e = self.eq(z)
        return float(np.max(np.abs(e[7:7 + 7 * (self.K - 1)]))) if self.K > 1 else 0.0
