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
  ``threads`` with two or more inner workers and at least AUTO_THREADS_MIN_STEPS element
  RK4 steps, otherwise ``vectorized`` (:func:`resolve_segment_mode`);
* ``rk4_matrices`` (linear models, fastest there): the same RK4 map written as matrices
  precomputed once per grid (:class:`RK4Matrices`; exact because the mass equation does not
  involve the position, velocity or mass), so an evaluation is a few einsums over all
  elements; on the nonlinear model it runs ``vectorized``;
* ``vectorized``: linear: one numpy RK4 stepping all elements at once (state and
  variational equations together); nonlinear: one call of the compiled kernel
  (:mod:`tasks.orbit.kernels`) over all elements;
* ``threads``: linear: chunks of elements to joblib threads; nonlinear: THREAD_TASKS
  chunks of elements per thread, each taken by the next free thread among the caller's
  and a pool's kept for the process (the kernel releases the GIL);
* ``processes``: linear: chunks of elements to joblib processes (each runs the vectorised
  path); nonlinear: one chunk per loky worker process, the first here
  (:class:`_ChunkProcesses`);
* ``sequential``: a loop over elements one by one (the baseline of the benchmark).

With J2 (``LinearModel.j2ref``) the grid also holds the J2 reference's frame data at the
stages (``frame_stage``) and every mode runs the J2 kernel
(:func:`~tasks.orbit.kernels.rk4_j2_elements`) instead.

On the nonlinear model the kernel computes every element by the same arithmetic whatever
elements share its call, so the results are bit-identical across modes (tested).
:class:`NonlinearRK4` and :func:`rk4_nonlinear` are the numpy forms of the same map: the
references the kernel is tested against (round-off), and the benchmark's baseline.

Sensitivities: ``exact`` differentiates the RK4 map itself (the discrete variational
equations), ``fd`` uses central finite differences of the same map.
"""

from __future__ import annotations

import hashlib
import os
import threading
import time
from collections.abc import Callable
from concurrent.futures import Future, ThreadPoolExecutor
from dataclasses import dataclass, field, replace
from functools import partial
from typing import Literal

import numpy as np
from joblib import Parallel, delayed

from tasks.orbit.dynamics import (
    J2Reference,
    ReferenceOrbit,
    cw_matrix,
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
    linearisation at the reference (in time), used for guesses and bounds only.
    ``j2ref`` (nonlinear only): the reference flown with J2 (its LVLH frame is the frame of
    the relative state; :meth:`A` stays the Keplerian linearisation: the warm start)."""

    kind: Literal["cw", "ltv", "nonlinear"]
    ref: ReferenceOrbit
    j2ref: J2Reference | None = None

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
        self.frame_stage = None  # nonlinear with J2: J2Reference.frame_data at the stages
        if self.model.kind == "nonlinear":
            self.ref_stage = np.stack(reference_at(self.model.ref, self.s_stage), axis=-1)
            if self.model.j2ref is not None:
                self.frame_stage = self.model.j2ref.frame_data(self.s_stage)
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


def chain_block_map(Y: np.ndarray | None, Mb: np.ndarray) -> np.ndarray:
    """The map of a block of steps after the map Y of the blocks before it (both
    (k, 7, 7 + 3p)); computed in Mb's storage."""
    if Y is None:
        return Mb
    Mb[..., 7:] += Mb[..., :7] @ Y[..., 7:]
    Mb[..., :7] = Mb[..., :7] @ Y[..., :7]
    return Mb


BATCH_STAGE_ELEMENTS = 512  # element RK4 steps per block of step derivatives (cache size)
MIN_BLOCKS = 4  # blocks of step derivatives a grid is split into at least (when S allows)


def derivative_block(K: int, S: int) -> int:
    """RK4 steps per block of step derivatives for K elements of S steps: ~512 element
    steps (the arrays stay in cache), and at least MIN_BLOCKS blocks so that a worker can
    differentiate the first blocks while the state pass computes the next. A function of
    the grid only: every segment mode uses the same blocks (the same bits)."""
    return int(max(1, min(S, BATCH_STAGE_ELEMENTS // max(1, K), -(-S // MIN_BLOCKS))))


BlockData = tuple  # (slice of steps, positions, thrust, |thrust|, mass) of one block


class NonlinearRK4:
    """Fixed-step RK4 of eq. 4 (time domain) for k elements, with exact sensitivities, in
    numpy (the reference of the compiled kernel in tests, and the benchmark's baseline;
    the integrator runs :func:`~tasks.orbit.kernels.rk4_nonlinear_elements`).

    The same map as :func:`rk4_nonlinear` (to round-off, tested), computed in two parts:

    * the **state pass** (:meth:`states`): RK4 of [r, v] for all elements at once. Its
      4S stages are a chain of small numpy calls, so everything that does not depend on
      the state is formed before it: the stage thrusts and the mass (dm/dt = -cm |u|
      does not involve r, v or m, so the stage masses follow from m0 and U in closed
      form: the same RK4 sums), u/m, and the state-free factors of the gravity and of
      the rotating-frame terms, laid out so that every call in the loop works on
      contiguous arrays of the same shape (numpy's fast path);
    * the **step derivatives** (:meth:`block_map`): for a block of consecutive steps,
      the derivative of each RK4 step w.r.t. its start state and the nodal thrusts
      (D_1 = [J_1 | B_1], D_q = [J_q | B_q] + c_q h J_q D_(q-1), M = [I | 0] +
      h sum_q w_q D_q, with J_q = df/dX, B_q = df/du du/dU at stage q), all steps and
      elements of the block in each batched product, chained over the block's steps by
      :func:`compose_step_maps`; the blocks are chained in order by
      :func:`chain_block_map`. Only the gravity gradient depends on the state; the mass
      column and the thrust columns are state-free.

    A block needs only its own stage positions, thrusts and masses (:meth:`block_data`).
    Layouts: the state pass keeps stage (st, q) as a contiguous (7, k) slab of P (S, 4,
    7, k); the derivatives work on (4, component, steps, k) arrays.

    ref (k, S, 4, 3) = (r0, theta_dot, theta_ddot) at the stages (m, rad/s, rad/s^2);
    cm (k, S, 4) mass-flow factor 1/(Isp g0) (kg/s per N); hs (k,) step (s); L (S, 4, p)
    Lagrange values at the stages; mu (m^3/s^2); block: steps per derivative block.
    """

    def __init__(self, ref: np.ndarray, cm: np.ndarray, hs: np.ndarray, L: np.ndarray,
                 mu: float, block: int) -> None:
        K, S, p = ref.shape[0], ref.shape[1], L.shape[2]
        self.K, self.S, self.p, self.mu, self.block = K, S, p, float(mu), int(block)
        self.nc = 7 + 3 * p
        self.hs = np.ascontiguousarray(hs, dtype=float)
        self.L = np.ascontiguousarray(L, dtype=float)
        self.ch = [c * self.hs for c in _RK4_C]
        self.wh = [w * self.hs for w in _RK4_W]
        # state pass: per stage (S, 4, ..., K)
        r = np.transpose(np.asarray(ref, dtype=float), (1, 2, 3, 0))  # (S, 4, 3, K)
        r0, thd, thdd = r[:, :, 0], r[:, :, 1], r[:, :, 2]
        self._inv = np.ascontiguousarray(1.0 / (r0 * r0))
        self._r0x = np.zeros((S, 4, 3, K))  # [2 r0, 0, 0]
        self._r0x[:, :, 0] = 2.0 * r0
        self._r0s = np.ascontiguousarray(r0)
        self._kg = np.ascontiguousarray(-self.mu / r0**3)
        tk = np.empty((S, 4, 3, K))  # theta_dot^2 (x, y) - mu / r0^3
        tk[:, :, 0] = tk[:, :, 1] = thd * thd + self._kg
        tk[:, :, 2] = self._kg
        self._tk = tk
        self._tdd = np.ascontiguousarray(np.repeat(thdd[:, :, None], 2, axis=2))
        self._tth = np.ascontiguousarray(np.repeat(2.0 * thd[:, :, None], 2, axis=2))
        # the views of every stage's factors, taken once (the loop is overhead-bound)
        self._stage_factors = [(self._inv[st, q], self._r0x[st, q], self._kg[st, q],
                                self._tk[st, q], self._r0s[st, q], self._tdd[st, q],
                                self._tth[st, q]) for st in range(S) for q in range(4)]
        self._CH6 = [np.ascontiguousarray(np.broadcast_to(c, (6, K))) for c in self.ch]
        self._WH6 = [np.ascontiguousarray(np.broadcast_to(w, (6, K))) for w in self.wh]
        self._cm_s = np.ascontiguousarray(np.transpose(cm, (1, 2, 0)))  # (S, 4, K)
        # step derivatives: per stage (4, S, K)
        rq = np.transpose(np.asarray(ref, dtype=float), (2, 3, 1, 0))  # (4, 3, S, K)
        self._r0 = np.ascontiguousarray(rq[:, 0])
        self._thd2 = rq[:, 1] ** 2
        self._thdd = np.ascontiguousarray(rq[:, 2])
        self._tthd = 2.0 * rq[:, 1]
        self._cm_d = np.ascontiguousarray(np.transpose(cm, (2, 1, 0)))
        self._Lt = np.ascontiguousarray(np.transpose(self.L, (2, 1, 0)))  # (p, 4, S)

    def stage_inputs(self, X0: np.ndarray, U: np.ndarray) -> tuple[np.ndarray, ...]:
        """State-free stage data: thrust u (S,4,3,k) in N, |u| (S,4,k), mass (S,4,k) in kg,
        u/m (S,4,3,k) in m/s^2, and the end mass (k,) in kg."""
        S, K = self.S, self.K
        u = np.zeros((S, 4, 3, K))
        for j in range(self.p):
            u += self.L[:, :, j, None, None] * U[:, j, :].T[None, None]
        un = np.sqrt(u[:, :, 0] * u[:, :, 0] + u[:, :, 1] * u[:, :, 1]
                     + u[:, :, 2] * u[:, :, 2])
        km = -self._cm_s * un  # dm/dt at the stages (S, 4, K)
        inc = self.wh[0] * km[:, 0]  # RK4 mass increment of every step
        for q in range(1, 4):
            inc += self.wh[q] * km[:, q]
        mst = np.cumsum(np.concatenate([X0[None, :, 6], inc]), axis=0)  # (S+1, K)
        m = np.empty((S, 4, K))
        m[:, 0] = mst[:-1]
        for q in range(1, 4):
            np.multiply(self.ch[q], km[:, q - 1], out=m[:, q])
            m[:, q] += mst[:-1]
        return u, un, m, u / m[:, :, None], mst[-1]

    def states(self, X0: np.ndarray, U: np.ndarray,
               on_block: Callable[..., None] | None = None,
               ) -> tuple[np.ndarray, np.ndarray, tuple[np.ndarray, ...]]:
        """End states X_end (k, 7), stage states P (S, 4, 7, k) (rows 0-5: [r, v]) and the
        stage data (u, |u|, m) of :meth:`stage_inputs`. ``on_block(sl, P, u, un, m)`` is
        called as soon as the stage states of the steps ``sl`` of a block are known."""
        S, K = self.S, self.K
        u, un, m, au, m_end = self.stage_inputs(X0, U)
        P = np.empty((S, 4, 7, K))
        X = X0[:, :6].T.copy()  # (6, k); a copy even for k = 1 (updated in place)
        factors, CH6, WH6 = self._stage_factors, self._CH6, self._WH6
        b = self.block
        kX = np.empty((6, K))
        accX = np.empty((6, K))
        for st in range(S):
            Pst, aust = P[st], au[st]
            for q in range(4):
                inv, r0x, kg, tk, r0, tdd, tth = factors[4 * st + q]
                Xq = Pst[q]
                X6 = Xq[:6]
                if q == 0:
                    X6[...] = X
                else:
                    np.multiply(kX, CH6[q], out=X6)
                    X6 += X
                pos = Xq[:3]
                # differential gravity without the cancellation of its two ~7 m/s^2
                # terms (as dynamics.differential_gravity): w = (2 r0 x + |rel|^2) / r0^2,
                # s = (1 + w)^(-3/2) - 1, g = -mu/r0^3 [(1 + s) rel + s r0 e_x]
                Qp = pos + r0x
                Qp *= pos
                w = Xq[6]
                np.add.reduce(Qp, axis=0, out=w)
                w *= inv
                np.log1p(w, out=w)
                w *= -1.5
                np.expm1(w, out=w)
                t = kg * w
                acc = kX[3:]
                np.multiply(tk + t, pos, out=acc)  # gravity and theta_dot^2 terms
                t *= r0
                acc[0] += t
                R = tdd * pos[:2]  # theta_ddot and Coriolis terms of eq. 4
                R += tth * Xq[3:5]
                acc[0] += R[1]
                acc[1] -= R[0]
                acc += aust[q]
                kX[:3] = Xq[3:6]
                if q == 0:
                    np.multiply(WH6[0], kX, out=accX)
                else:
                    accX += WH6[q] * kX
            X += accX
            if on_block is not None and ((st + 1) % b == 0 or st == S - 1):
                on_block(slice(st - st % b, st + 1), P, u, un, m)
        Xe = np.empty((K, 7))
        Xe[:, :6] = X.T
        Xe[:, 6] = m_end
        return Xe, P, (u, un, m)

    @staticmethod
    def block_data(sl: slice, P: np.ndarray, u: np.ndarray, un: np.ndarray,
                   m: np.ndarray) -> BlockData:
        """What :meth:`block_map` needs of the steps sl (views into the pass' arrays)."""
        return sl, P[sl, :, :3], u[sl], un[sl], m[sl]

    def _stage_rows(self, sl: slice, Pb: np.ndarray, ub: np.ndarray, unb: np.ndarray,
                    mb: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Per stage of the steps sl: the velocity rows [J_q | B_q] (4, 3, nc, b, K) with the
        mass column's stage coupling applied, the mass rows d mdot / dU (4, 3p, b, K) and
        the frame rate terms (4, b, K); inputs as in :meth:`block_map`."""
        K, p, nc, mu = self.K, self.p, self.nc, self.mu
        b = Pb.shape[0]
        pos = np.ascontiguousarray(np.transpose(Pb, (1, 2, 0, 3)))  # (4, 3, b, K)
        u = np.ascontiguousarray(np.transpose(ub, (1, 2, 0, 3)))
        un = np.ascontiguousarray(np.transpose(unb, (1, 0, 2)))  # (4, b, K)
        m = np.ascontiguousarray(np.transpose(mb, (1, 0, 2)))
        x, y, z = pos[:, 0], pos[:, 1], pos[:, 2]
        thd2, thdd, tthd = self._thd2[:, sl], self._thdd[:, sl], self._tthd[:, sl]
        # [J_q | B_q] velocity rows, (4, 3, nc, b, K): gravity gradient + rotating frame
        base = np.zeros((4, 3, nc, b, K))
        Rx = x + self._r0[:, sl]
        rho2 = Rx * Rx
        rho2 += y * y
        rho2 += z * z
        i3 = np.sqrt(rho2)
        i3 *= rho2
        np.divide(mu, i3, out=i3)  # mu / rho^3
        f5 = 3.0 * i3
        f5 /= rho2  # 3 mu / rho^5
        fx = f5 * Rx
        np.multiply(fx, Rx, out=base[:, 0, 0])
        base[:, 0, 0] -= i3
        base[:, 0, 0] += thd2
        gxy = fx * y
        np.add(gxy, thdd, out=base[:, 0, 1])
        np.subtract(gxy, thdd, out=base[:, 1, 0])
        np.multiply(fx, z, out=base[:, 0, 2])
        base[:, 2, 0] = base[:, 0, 2]
        fy = f5 * y
        np.multiply(fy, y, out=base[:, 1, 1])
        base[:, 1, 1] -= i3
        base[:, 1, 1] += thd2
        np.multiply(fy, z, out=base[:, 1, 2])
        base[:, 2, 1] = base[:, 1, 2]
        np.multiply(f5 * z, z, out=base[:, 2, 2])
        base[:, 2, 2] -= i3
        base[:, 0, 4] = tthd
        np.negative(tthd, out=base[:, 1, 3])
        im = 1.0 / m
        am = u * (im * im)[:, None]  # -d(u/m)/dm
        np.negative(am, out=base[:, :, 6])
        Ls = self._Lt[:, :, sl]  # (p, 4, b)
        safe = np.where(un > 0.0, un, 1.0)
        cdn = self._cm_d[:, sl] * (np.where(un > 0.0, 1.0, 0.0) / safe)
        b6 = np.empty((4, 3 * p, b, K))  # mass row: d mdot / dU = -cm L_j u_c / |u|
        for j in range(p):
            Lj = Ls[j][:, :, None]
            Lm = Lj * im  # d(u_c/m)/dU_(j,c)
            for c in range(3):
                base[:, c, 7 + 3 * j + c] = Lm
            np.multiply(-(Lj * cdn)[:, None], u, out=b6[:, 3 * j:3 * j + 3])
        ch = self.ch
        for q in range(1, 4):  # c_q h (J_q's mass column) (mass row of stage q - 1)
            base[q, :, 7:] -= (ch[q] * am[q])[:, None] * b6[q - 1][None]
        return base, b6, tthd

    def block_map(self, sl: slice, Pb: np.ndarray, ub: np.ndarray, unb: np.ndarray,
                  mb: np.ndarray) -> np.ndarray:
        """d X(end of the steps sl) / d [X(start of sl), U] (k, 7, 7 + 3p).

        Pb (b, 4, 3, k) stage positions (m), ub (b, 4, 3, k) thrusts (N), unb, mb (b, 4, k)
        their norms (N) and the stage masses (kg), from :meth:`block_data`.
        """
        K, nc = self.K, self.nc
        b = Pb.shape[0]
        base, b6, tthd = self._stage_rows(sl, Pb, ub, unb, mb)
        ch, wh = self.ch, self.wh
        # D_q = base_q + c_q h J_q D_(q-1): position rows Dp, velocity rows Dv
        Dv = base[0]
        Mv = wh[0] * Dv
        Mp = np.zeros((3, nc, b, K))
        idx = np.arange(3)
        Mp[idx, 3 + idx] = wh[0]
        Dp = None
        for q in range(1, 4):
            A = base[q, :, :3]  # d acceleration / d position at stage q, (3, 3, b, K)
            if Dp is None:  # D_0's position rows are [0 I 0 | 0]
                Ad = np.zeros((3, nc, b, K))
                Ad[:, 3:6] = A
            else:
                Ad = A[:, 0, None] * Dp[0]
                Ad += A[:, 1, None] * Dp[1]
                Ad += A[:, 2, None] * Dp[2]
            Dp = ch[q] * Dv
            Dp[idx, 3 + idx] += 1.0
            Ad[0] += tthd[q] * Dv[1]
            Ad[1] -= tthd[q] * Dv[0]
            Ad *= ch[q]
            Ad += base[q]
            Dv = Ad
            Mp += wh[q] * Dp
            Mv += wh[q] * Dv
        M = np.zeros((K, b, 7, nc))
        Mt = np.transpose(M, (2, 3, 1, 0))  # (7, nc, b, K) view
        Mt[0:3] = Mp
        Mt[3:6] = Mv
        b6w = wh[0] * b6[0]
        for q in range(1, 4):
            b6w += wh[q] * b6[q]
        Mt[6, 7:] = b6w
        M[..., np.arange(7), np.arange(7)] += 1.0
        return compose_step_maps(M)

    def __call__(self, X0: np.ndarray, U: np.ndarray,
                 sens: bool) -> tuple[np.ndarray, np.ndarray | None]:
        """X_end (k, 7) and, if ``sens``, d X_end / d[X0, U] (k, 7, 7 + 3p), in one thread."""
        if not sens:
            return self.states(X0, U)[0], None
        maps: list[np.ndarray] = []
        Xe, _, _ = self.states(X0, U, lambda *a: maps.append(self.block_map(
            *self.block_data(*a))))
        Y = None
        for Mb in maps:
            Y = chain_block_map(Y, Mb)
        return Xe, Y


# ---- segment_mode processes (nonlinear): element chunks to worker processes ----------------
_WORKER_GRIDS: dict[str, tuple] = {}  # grid token -> a chunk's stage data, in a worker process


def _chunk_task(token: str, grid: tuple | None, X0: np.ndarray,
                U: np.ndarray) -> tuple[np.ndarray, np.ndarray] | None:
    """Worker body: X_end and d X_end / d[X0, U] of a chunk of elements (the compiled
    kernel named first in ``grid``, :func:`_kernel`). ``grid`` (the kernel's name and the
    chunk's stage data: ref or frame, cm, hs, L, mu[, kj]) comes with the first task of a
    grid only and is cached
    here by ``token`` (the 8 newest kept); a worker that has not seen it returns None (the
    caller then computes the chunk itself and sends the grid again)."""
    data = _WORKER_GRIDS.get(token)
    if data is None:
        if grid is None:
            return None
        while len(_WORKER_GRIDS) >= 8:
            _WORKER_GRIDS.pop(next(iter(_WORKER_GRIDS)))
        data = _WORKER_GRIDS[token] = grid
    name, *args = data
    k = X0.shape[0]
    Xe = np.empty((k, 7))
    Se = np.empty((k, 7, 7 + 3 * U.shape[1]))
    _kernel(name)(np.arange(k), X0, U, *args, True, Xe, Se)
    return Xe, Se


def _kernel(name: str) -> Callable[..., None]:
    """The compiled element kernel: ``eq4`` (eq. 4, kernels.rk4_nonlinear_elements),
    ``eq4_lin`` (eq. 4 linearised at the reference, the same with ``linearised=True``) or
    ``j2`` (with J2, kernels.rk4_j2_elements); numba is imported only when needed."""
    from tasks.orbit import kernels

    if name == "eq4_lin":
        return partial(kernels.rk4_nonlinear_elements, linearised=True)
    return kernels.rk4_j2_elements if name == "j2" else kernels.rk4_nonlinear_elements


def _worker_ready() -> bool:
    """First task of a worker process: import the task and load the compiled kernel
    (numba's cache), so that neither delays the worker's first real task."""
    from tasks.orbit import task  # noqa: F401 - what a side piece (aside.py) runs
    from tasks.orbit.kernels import rk4_nonlinear_elements

    rk4_nonlinear_elements(np.zeros(0, dtype=np.int64), np.zeros((0, 7)), np.zeros((0, 2, 3)),
                           np.zeros((0, 1, 4, 3)), np.zeros((0, 1, 4)), np.zeros(0),
                           np.zeros((1, 4, 2)), 1.0, True, np.zeros((0, 7)),
                           np.zeros((0, 7, 13)))
    return True


def lagrange_values(Lb: np.ndarray, U: np.ndarray) -> np.ndarray:
    """sum_j Lb[s, j] U[k, j, c] (k, n, 3): the element polynomials (nodal values U (k, p,
    3)) at n points (basis values Lb (n, p)). The same bits as np.einsum("sj,kjc->ksc")
    (products added in j order; tested), in a third of its time on the RK4 stage grids;
    a matmul would be faster still but rounds differently (fused multiply-adds)."""
    u = Lb[None, :, 0, None] * U[:, None, 0, :]
    for j in range(1, Lb.shape[1]):
        u += Lb[None, :, j, None] * U[:, None, j, :]
    return u


def _distinct_elements(A: np.ndarray, hs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Indices of the first of each group of elements with bit-identical stage matrices A
    (K, ...) and RK4 step hs (K,), and each element's group: (first (n,), inverse (K,))."""
    K = A.shape[0]
    rows = np.ascontiguousarray(np.c_[A.reshape(K, -1), hs.reshape(K, 1)], dtype=float)
    keys = rows.view(np.dtype((np.void, rows.shape[1] * rows.itemsize))).ravel()
    _, first, inv = np.unique(keys, return_index=True, return_inverse=True)
    return first, inv.reshape(K)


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
              L: np.ndarray, n_threads: int = 1) -> RK4Matrices:
        """From the stage data of :class:`Grid` (A (K,S,4,3,6), g, cm (K,S,4), L (S,4,p)).

        With ``n_threads`` > 1 and at least BUILD_THREADS_MIN_STEPS element RK4 steps, the
        elements are split into that many chunks, built by this thread and the pool's
        (numpy's loops release the GIL); every element's arithmetic is the same whatever
        the split, so the matrices have the same bits (tested). Phi and Gamma depend only on
        an element's A and RK4 step: elements whose stage data are bit for bit alike (a
        time-invariant model on equal elements, e.g. CW) are built once and shared (the
        same bits again, tested)."""
        K = A.shape[0]
        first, inv = _distinct_elements(A, hs)
        if len(first) < K:  # e.g. a circular reference: every element alike
            u = cls._build_split(A[first], g[first], cm[first], hs[first], L, n_threads)
            ns = u.C.shape[0]
            return replace(u, Phi=u.Phi[inv], Gamma=u.Gamma[inv], g=g.reshape(K, ns).copy(),
                           cm=cm.reshape(K, ns).copy(), h=hs.copy())
        return cls._build_split(A, g, cm, hs, L, n_threads)

    @classmethod
    def _build_split(cls, A: np.ndarray, g: np.ndarray, cm: np.ndarray, hs: np.ndarray,
                     L: np.ndarray, n_threads: int) -> RK4Matrices:
        """:meth:`build` of distinct elements, split over threads when worth it."""
        K, S = A.shape[0], A.shape[1]
        if n_threads > 1 and K > 1 and K * S >= BUILD_THREADS_MIN_STEPS:
            parts = [c for c in np.array_split(np.arange(K), n_threads) if len(c)]

            def one(c: np.ndarray) -> RK4Matrices:
                return cls._build(A[c], g[c], cm[c], hs[c], L)

            futs = [_thread_pool(len(parts) - 1).submit(one, c) for c in parts[1:]]
            outs = [one(parts[0])] + [f.result() for f in futs]
            return replace(outs[0], **{k: np.concatenate([getattr(o, k) for o in outs])
                                       for k in ("Phi", "Gamma", "g", "cm", "h")})
        return cls._build(A, g, cm, hs, L)

    @classmethod
    def _build(cls, A: np.ndarray, g: np.ndarray, cm: np.ndarray, hs: np.ndarray,
               L: np.ndarray) -> RK4Matrices:
        """:meth:`build` on one thread."""
        K, S = A.shape[0], A.shape[1]
        ns = 4 * S
        nc = 6 + 3 * ns
        W = np.zeros((K, 6, nc))
        W[:, :, :6] = np.eye(6)
        for st in range(S):
            # the impulse columns of later steps' stages are still zero: step st works on
            # the first n columns only (half the work of the whole width over the steps)
            n = 6 + 12 * (st + 1)
            Wa = np.ascontiguousarray(W[:, :, :n])
            acc = np.zeros_like(Wa)
            kq = None
            for q in range(4):
                Wq = Wa if q == 0 else Wa + (_RK4_C[q] * hs)[:, None, None] * kq
                kq = np.empty_like(Wa)
                kq[:, :3] = Wq[:, 3:6]
                kq[:, 3:6] = A[:, st, q] @ Wq
                col = 6 + 3 * (4 * st + q)
                kq[:, 3:6, col:col + 3] += np.eye(3)
                acc += (_RK4_W[q] * hs)[:, None, None] * kq
            W[:, :, :n] = Wa + acc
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
        u = lagrange_values(self.L, U)  # (k, 4S, 3) N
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
                     sens: bool, gradient: str, dX: np.ndarray,
                     dU: float) -> tuple[np.ndarray, np.ndarray | None]:
    """Worker body of the linear models: one chunk of elements (module-level so processes
    can pickle it)."""
    if not sens or gradient == "exact":
        return rk4_elements(X0, U, data["A"], data["g"], data["cm"], data["hs"], L, sens)
    Xe, _ = rk4_elements(X0, U, data["A"], data["g"], data["cm"], data["hs"], L, False)
    return Xe, _fd_sens(X0, U, data["A"], data["g"], data["cm"], data["hs"], L, dX, dU)


AUTO_THREADS_MIN_STEPS = 8192  # element RK4 steps (K x steps) from which auto uses threads
# (nonlinear, n_jobs >= 2). Measured on whole cases (task.run, 2 threads over 1, medians of
# 9 interleaved runs, 2026-12-15 14:57-15:00 UTC): 0.84-0.96x at 16x2x80 .. 32x2x40
# (2560 steps), 0.89-0.93x at 5120, 1.05-1.13x at 10240; one evaluation of the element
# maps alone gains from 512 steps (1.3-1.6x at 2560), but on this 2-vCPU machine the case's
# other, serial parts then run slower by more than the maps save
BUILD_THREADS_MIN_STEPS = 512  # element RK4 steps from which RK4Matrices.build splits


def resolve_segment_mode(mode: SegmentMode, nonlinear: bool, n_jobs: int, n_steps: int,
                         prefer: Literal["threads", "processes"] = "threads") -> SegmentMode:
    """The mode ``auto`` stands for, and the mode a given one runs as.

    auto: rk4_matrices on the linear models (an element is a matrix product there:
    nothing to split per evaluation; building the matrices, once per grid, is split over
    n_jobs threads, RK4Matrices.build). On the nonlinear model: threads with n_jobs >= 2
    and at least AUTO_THREADS_MIN_STEPS element RK4 steps (the compiled kernel releases
    the GIL, and threads hand over no data, so they beat processes), otherwise vectorized.
    Given modes:
    rk4_matrices on the nonlinear model runs vectorized, processes with
    ``prefer='threads'`` (inside a worker process) runs threads.
    """
    if mode == "auto":
        if not nonlinear:
            return "rk4_matrices"
        if n_jobs < 2 or n_steps < AUTO_THREADS_MIN_STEPS:
            return "vectorized"
        return "threads"
    if mode == "rk4_matrices" and nonlinear:
        return "vectorized"
    if mode == "processes" and prefer != "processes":
        return "threads"
    return mode


THREAD_TASKS = 4  # nonlinear threads: chunks per thread, taken as the threads come free
# (a thread that starts late or shares its core with another job takes fewer; a chunk
# costs ~3 us of dispatch)
_THREADS: dict[int, ThreadPoolExecutor] = {}  # thread count -> pool (this process)
_EXECUTORS: dict[int, object] = {}  # worker count -> loky executor (this process)
_EXECUTORS_LOCK = threading.Lock()
WORKER_IDLE_S = 300.0  # idle workers exit after this (s); a later solve starts new ones


def _thread_pool(n_threads: int) -> ThreadPoolExecutor:
    """A thread pool of ``n_threads`` kept for the whole process (no pool per call or per
    solve; the caller's thread computes one chunk itself)."""
    with _EXECUTORS_LOCK:
        ex = _THREADS.get(n_threads)
        if ex is None:
            ex = _THREADS[n_threads] = ThreadPoolExecutor(n_threads,
                                                          thread_name_prefix="orbit-seg")
        return ex


def _exit_with_parent(interval_s: float = 0.5) -> None:
    """Initializer of this module's worker processes: a daemon thread ends the worker
    within ``interval_s`` seconds of its parent's death (a killed caller would otherwise
    leave it running until its idle timeout, WORKER_IDLE_S)."""
    parent = os.getppid()

    def watch() -> None:
        while os.getppid() == parent:
            time.sleep(interval_s)
        os._exit(0)

    threading.Thread(target=watch, daemon=True, name="orbit-parent-watch").start()


def _process_executor(n_workers: int) -> object:
    """A loky process executor with ``n_workers`` workers, kept for the whole process.

    joblib's own loky executor (behind ``Parallel(backend="loky")``) is a process-wide
    singleton that joblib reconfigures at will, and ``Parallel`` polls its results every
    10 ms (an evaluation here takes ~1 ms); so the chunks go to a separate loky executor.
    """
    from joblib.externals.loky.process_executor import ProcessPoolExecutor

    with _EXECUTORS_LOCK:
        ex = _EXECUTORS.get(n_workers)
        if ex is None or ex._flags.broken or ex._flags.shutdown:
            ex = _EXECUTORS[n_workers] = ProcessPoolExecutor(
                max_workers=n_workers, timeout=WORKER_IDLE_S, initializer=_exit_with_parent)
        return ex


_WARM: dict[int, tuple[object, list[Future]]] = {}  # size -> (executor, its warm-up tasks)


def ready_executor(n_workers: int) -> object | None:
    """The process executor of ``n_workers`` (:func:`_process_executor`) once its workers
    have started (:func:`_worker_ready`), else None: their start is begun, and meanwhile the
    caller computes its piece itself. A new executor (after a worker died) warms up anew."""
    try:
        ex = _process_executor(n_workers)
        with _EXECUTORS_LOCK:
            had, warm = _WARM.get(n_workers, (None, []))
            if had is not ex or any(f.done() and f.exception() is not None for f in warm):
                _WARM[n_workers] = (ex, [ex.submit(_worker_ready) for _ in range(n_workers)])
                return None
        return ex if all(f.done() for f in warm) else None
    except Exception:  # noqa: BLE001 - no worker process here: compute in place
        return None


def warm_executor(n_workers: int, timeout_s: float = 60.0) -> bool:
    """Start :func:`ready_executor`'s workers and wait until they are ready (tests,
    benchmarks); False if they are not within ``timeout_s`` seconds."""
    end = time.monotonic() + timeout_s
    while ready_executor(n_workers) is None:
        if time.monotonic() > end:
            return False
        time.sleep(0.05)
    return True


class _ChunkProcesses:
    """Worker processes (a loky executor, :func:`_process_executor`) that integrate one
    chunk of elements each (:func:`_chunk_task`).

    A chunk's stage data is sent with its first task and cached in the worker by a token
    (a hash of its bytes: the same grid in a later solve is not sent again); a task then
    carries only the chunk's start states and thrusts. While the workers start (a spawned
    worker imports numpy, numba and this module and loads the compiled kernel: ~1 s), and
    whenever a worker cannot answer, the caller computes the chunk itself (same bits).
    """

    def __init__(self, grids: list[tuple], n_workers: int) -> None:
        self.tokens = []
        for grid in grids:
            h = hashlib.blake2b(digest_size=16)
            for a in grid:
                h.update(np.ascontiguousarray(a).tobytes() if isinstance(a, np.ndarray)
                         else repr(a).encode())
            self.tokens.append(h.hexdigest())
        self.grids = grids
        self.n_workers = n_workers
        self._send = [True] * len(grids)
        self.broken = False
        self.sent = 0  # tasks handed to a worker
        ready_executor(n_workers)  # start the workers now, beside the caller's set-up

    def submit(self, i: int, X0: np.ndarray, U: np.ndarray) -> Future | None:
        """Hand chunk i to a worker; None if the pool cannot, or while its workers are
        still starting (meanwhile everything runs here)."""
        ex = None if self.broken else ready_executor(self.n_workers)
        if ex is None:
            return None
        try:
            fut = ex.submit(_chunk_task, self.tokens[i],
                            self.grids[i] if self._send[i] else None, X0, U)
        except Exception:  # noqa: BLE001 - a pool that cannot start: compute locally
            self.broken = True
            return None
        self._send[i] = False
        self.sent += 1
        return fut

    def wait_started(self, timeout: float = 60.0) -> None:
        """Block until the workers have started (tests, benchmarks)."""
        if not warm_executor(self.n_workers, timeout):
            raise TimeoutError(f"the {self.n_workers} segment worker(s) did not start "
                               f"within {timeout} s")

    def result(self, i: int, fut: Future, local: Callable[[], object]) -> object:
        """The worker's answer for chunk i, or ``local()`` if the worker could not give it."""
        try:
            out = fut.result()
        except Exception:  # noqa: BLE001 - a worker died: this chunk here, later ones too
            self.broken = True
            out = None
        if out is None:
            self._send[i] = True
            out = local()
        return out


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
        # eq. 4 grids (also linearised, the warm start) run the compiled kernel
        nonlin = g.ref_stage is not None
        if nonlin and self.gradient != "exact":
            raise ValueError("gradient='fd' is not available for model='nonlinear'")
        mode = resolve_segment_mode(self.mode, nonlin, self.n_jobs, K * g.steps,
                                    self.prefer)
        self.mode_used: SegmentMode = mode
        self._nonlin = nonlin
        self._maps = (RK4Matrices.build(g.A_stage, g.g_stage, g.cm_stage, g.hs, g.L_stage,
                                        n_threads=max(1, self.n_jobs))
                      if mode == "rk4_matrices" else None)
        n_par = max(1, self.n_jobs) if mode in ("threads", "processes") else 1
        if self.fd_dX is None:
            self.fd_dX = np.full(7, 1e-6)
        self.backend = "processes" if mode == "processes" else "threads"
        self._pool = None
        self._procs: _ChunkProcesses | None = None
        self.parallel_evaluations = 0  # nonlinear: evaluations split over threads/processes
        if mode == "sequential":
            self._chunks = [np.array([i]) for i in range(K)]
        elif mode in ("processes", "threads"):
            self._chunks = [c for c in np.array_split(np.arange(K), n_par) if len(c)]
        else:
            self._chunks = [np.arange(K)]
        if nonlin:
            self._nonlinear_setup(mode, n_par)
            return
        self._data = [self.grid.chunk(c) for c in self._chunks]
        for d in self._data:
            d.pop("ref", None)
        if n_par > 1 and K > 1:
            self._pool = Parallel(n_jobs=n_par, prefer=self.backend)

    def _nonlinear_setup(self, mode: SegmentMode, n_par: int) -> None:
        """The compiled kernel's stage data (C-contiguous float64); threads: THREAD_TASKS
        chunks per thread, shared out as the threads come free; processes: the worker
        processes (one chunk per worker, the first chunk here)."""
        g = self.grid
        c = np.ascontiguousarray
        j2 = g.frame_stage is not None and not self.linearised
        self._kernel_name = "eq4_lin" if self.linearised else "j2" if j2 else "eq4"
        self._kernel = _kernel(self._kernel_name)
        self._stage = (c(g.frame_stage if j2 else g.ref_stage, dtype=float),
                       c(g.cm_stage, dtype=float), c(g.hs, dtype=float),
                       c(g.L_stage, dtype=float), float(g.model.ref.mu))
        if j2:  # the J2 kernel's extra argument: 3/2 mu J2 R_E^2 (m^5/s^2)
            self._stage += (float(g.model.j2ref.k),)
        if mode == "threads" and n_par > 1:
            self._chunks = [c for c in np.array_split(np.arange(g.K), THREAD_TASKS * n_par)
                            if len(c)]
        self._chunks = [np.ascontiguousarray(c, dtype=np.int64) for c in self._chunks]
        self._n_threads = n_par
        if mode == "processes" and len(self._chunks) > 1:
            ref, cm, hs, L, *consts = self._stage
            self._procs = _ChunkProcesses(
                [(self._kernel_name, np.ascontiguousarray(ref[c]), np.ascontiguousarray(cm[c]),
                  np.ascontiguousarray(hs[c]), L, *consts) for c in self._chunks[1:]],
                len(self._chunks) - 1)

    def __call__(self, X0: np.ndarray, U: np.ndarray,
                 sens: bool) -> tuple[np.ndarray, np.ndarray | None]:
        """X_end (K,7) and sensitivities (K,7,7+3p) or None."""
        if self._maps is not None and (not sens or self.gradient == "exact"):
            return self._maps(X0, U, sens=sens)
        if self._nonlin:
            return self._nonlinear(X0, U, sens)
        L = self.grid.L_stage
        args = (sens, self.gradient, self.fd_dX, self.fd_dU)
        if self._pool is None and len(self._chunks) == 1:
            return _integrate_chunk(X0, U, self._data[0], L, *args)
        jobs = [delayed(_integrate_chunk)(X0[c], U[c], d, L, *args)
                for c, d in zip(self._chunks, self._data, strict=True)]
        outs = self._pool(jobs) if self._pool is not None else [
            j[0](*j[1], **j[2]) for j in jobs]
        Xe = np.concatenate([o[0] for o in outs])
        S = np.concatenate([o[1] for o in outs]) if sens else None
        return Xe, S

    def _nonlinear(self, X0: np.ndarray, U: np.ndarray,
                   sens: bool) -> tuple[np.ndarray, np.ndarray | None]:
        """Eq. 4 by the compiled kernel in the mode used: vectorized one call over all
        elements, sequential one call per element, threads each chunk by the next free
        thread (this one or the pool's), processes the chunks in worker processes and the
        first here. An element's bits do not depend on the elements beside it (tested)."""
        K, p = self.grid.K, self.grid.p
        X0 = np.ascontiguousarray(X0, dtype=float)
        U = np.ascontiguousarray(U, dtype=float)
        Xe = np.empty((K, 7))
        Se = np.empty((K, 7, 7 + 3 * p)) if sens else None
        chunks, stage, kernel = self._chunks, self._stage, self._kernel

        def local(c: np.ndarray) -> None:
            kernel(c, X0, U, *stage, sens, Xe, Se)

        if len(chunks) == 1 or self.mode_used == "sequential":
            for c in chunks:
                local(c)
            return Xe, Se
        self.parallel_evaluations += 1
        if self.mode_used == "threads":  # this thread and the pool's take the next chunk
            order = iter(chunks)
            lock = threading.Lock()

            def work() -> None:
                while True:
                    with lock:
                        c = next(order, None)
                    if c is None:
                        return
                    local(c)

            futs = [_thread_pool(self._n_threads - 1).submit(work)
                    for _ in range(self._n_threads - 1)]
            work()
            for f in futs:
                f.result()
            return Xe, Se
        procs = self._procs  # processes
        assert procs is not None
        futs = [procs.submit(i, X0[c], U[c]) if sens else None
                for i, c in enumerate(chunks[1:])]
        local(chunks[0])
        for i, (c, f) in enumerate(zip(chunks[1:], futs, strict=True)):
            if f is None:
                local(c)
                continue

            def here(c: np.ndarray = c) -> tuple[np.ndarray, np.ndarray]:
                local(c)
                return Xe[c], Se[c]

            Xc, Sc = procs.result(i, f, here)
            Xe[c], Se[c] = Xc, Sc
        return Xe, Se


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
        """Row/column indices of the nonzeros of :meth:`eq_jac_sparse`, in data order: the
        initial state's 7 rows (eq. 35-36), then element by element its defect rows against
        X_k, against U_k and (all but the last element) against X_{k+1}; the last element's
        defect has 6 rows (its mass is free)."""
        K, nu = self.K, 3 * self.p
        k = np.arange(K)[:, None]
        i7, inu = np.arange(7), np.arange(nu)
        r = 7 + 7 * k  # first defect row of element k
        rows = np.concatenate([r + np.repeat(i7, 7), r + np.repeat(i7, nu), r + i7], axis=1)
        cols = np.concatenate([7 * k + np.tile(i7, 7), self.nX + nu * k + np.tile(inu, 7),
                               7 * (k + 1) + i7], axis=1)
        local = np.concatenate([np.repeat(i7, 7), np.repeat(i7, nu), np.full(7, 7)])
        keep = np.ones(rows.shape, dtype=bool)
        keep[-1] = local < 6  # the last element: 6 rows, and no next state
        self._jrows = np.concatenate([i7, rows[keep]])
        self._jcols = np.concatenate([i7, cols[keep]])
        self.eq_jac_pattern = (self._jrows, self._jcols)
        nc = self.K * self.p
        self.ineq_cols = self.nX + 3 * np.arange(nc)[:, None] + np.arange(3)[None, :]
        # KKT order element by element (X_k, U_k, defect rows of k): a banded KKT matrix
        order = np.concatenate([7 * k + i7, self.nX + nu * k + inu, self.n + 7 + 7 * k + i7],
                               axis=1)
        self.kkt_order = np.concatenate([self.n + i7, order.ravel()[:-1]])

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
