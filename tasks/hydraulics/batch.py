"""The stationary problem both hydraulic tasks hand to the solvers (seed paper section 3).

A hydraulic stationary problem is the system f_i(x) = 0 (eq. 1) of the net flows into the
nodes, x the node pressures; the explicitly computable flows (eq. 1bis) are evaluated from x
at every step (eq. 2bis). The pseudo-dynamic method puts a fictitious capacity c_i at every
node, c_i dx_i/dt = f_i(x) (eq. 2). A task describes its problem, for a batch of m cases with
n nodes each, by a :class:`StationaryProblem`: ``model`` (net flows and explicit flows at
the nodes), ``jacobian``, ``x0`` (the paper starts from the return pressure) and
``capacities``, plus the per-case tolerances, step budgets and bounds.

Also here: the pieces the batch solvers share (broadcasting a problem to per-case arrays,
projecting the residual on the hard bounds, classifying finished cases, the step history).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

# model(x_active, idx) -> (f, y): residuals f (m_a, n) in the units of c*dx/dt (net flows
# into the nodes, m^3/s) and explicit variables y (m_a, k) (k may be 0) for batch rows idx.
Model = Callable[[np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray]]
# jacobian(x_active, idx) -> (m_a, n, n) Jacobian df/dx of the model's residuals.
Jacobian = Callable[[np.ndarray, np.ndarray], np.ndarray]
ArrayLike = np.ndarray | float

HIST_POINTS_PER_OCTAVE = 64


@dataclass(frozen=True)
class StationaryProblem:
    """m stationary problems f(x) = 0 of n unknowns each, and how to solve them.

    Per-case arrays are (m, n) / (m,) or broadcastable: ``capacities`` c_i (in the units of
    f / (dx/dt), m^3/Pa for pressures), ``ftol`` (units of f), ``max_steps`` (explicit steps,
    SER steps or root evaluations), ``dt`` (s, the explicit pseudo-time step), ``dt0_ser``
    (s, the first SER step; default ``dt``), ``dt_max`` (s, largest SER step), ``lower`` /
    ``upper`` (hard bounds of x, e.g. the vapour pressure), ``x_limit`` (|x| beyond it is
    divergence), ``x_scale`` / ``f_scale`` (Newton's non-dimensionalisation, units of x / f).
    ``record``: keep the step history; ``bound_name`` names ``lower`` in messages.
    """

    model: Model
    x0: np.ndarray
    capacities: ArrayLike
    ftol: ArrayLike
    max_steps: ArrayLike | int
    dt: ArrayLike
    jacobian: Jacobian | None = None
    dt0_ser: ArrayLike | None = None
    dt_max: ArrayLike = 1e6
    lower: ArrayLike = -np.inf
    upper: ArrayLike = np.inf
    x_limit: ArrayLike = np.inf
    x_scale: ArrayLike = 1.0
    f_scale: ArrayLike = 1.0
    record: bool = True
    bound_name: str = "the lower bound"

    def arrays(self) -> BatchArrays:
        """The problem broadcast to per-case arrays, x0 clipped to the bounds."""
        x = np.array(self.x0, dtype=float, ndmin=2)
        m, n = x.shape

        def mn(v: ArrayLike) -> np.ndarray:
            return np.broadcast_to(np.asarray(v, dtype=float), (m, n))

        def per_case(v: ArrayLike) -> np.ndarray:
            return np.broadcast_to(np.asarray(v, dtype=float), (m,))

        lower, upper = mn(self.lower), mn(self.upper)
        dt0 = self.dt if self.dt0_ser is None else self.dt0_ser
        return BatchArrays(
            x=np.clip(x, lower, upper), c=mn(self.capacities), ftol=mn(self.ftol),
            dt=per_case(self.dt), dt0_ser=per_case(dt0), dt_max=per_case(self.dt_max),
            max_steps=np.broadcast_to(np.asarray(self.max_steps, dtype=np.int64), (m,)),
            lower=lower, upper=upper, x_limit=mn(self.x_limit))


@dataclass
class BatchArrays:
    """A StationaryProblem's settings as per-case arrays: (m, n) or (m,)."""

    x: np.ndarray
    c: np.ndarray
    ftol: np.ndarray
    dt: np.ndarray
    dt0_ser: np.ndarray
    dt_max: np.ndarray
    max_steps: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    x_limit: np.ndarray

    @property
    def shape(self) -> tuple[int, int]:
        """(m cases, n unknowns)."""
        return self.x.shape  # type: ignore[return-value]


def evaluate(model: Model, x: np.ndarray, idx: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """model(x, idx) as float arrays of shapes (m_a, n) and (m_a, k)."""
    f, y = model(x, idx)
    return (np.asarray(f, dtype=float).reshape(idx.size, x.shape[1]),
            np.asarray(y, dtype=float).reshape(idx.size, -1))


def projected(f: np.ndarray, x: np.ndarray, lower: np.ndarray, upper: np.ndarray) -> np.ndarray:
    """Residual with the components that push a variable out through an active bound zeroed."""
    at_lo = (x <= lower) & (f < 0)
    at_hi = (x >= upper) & (f > 0)
    return np.where(at_lo | at_hi, 0.0, f)


def scaled_norm(f: np.ndarray, ftol: np.ndarray) -> np.ndarray:
    """Largest |f_i| / ftol_i of each case: <= 1 means converged."""
    return np.max(np.abs(f) / ftol, axis=1)


def classify(status: np.ndarray, active: np.ndarray, res: np.ndarray, bad: np.ndarray,
             out: np.ndarray) -> np.ndarray:
    """Mark finished cases of ``active``; returns the mask of those still running.

    ``bad`` (non-finite or out of the box) -> "diverged"; else residual norm ``res`` <= 1 ->
    "converged"; else ``out`` (step budget spent) -> "max_steps".
    """
    done = res <= 1.0
    status[active[bad]] = "diverged"
    status[active[done & ~bad]] = "converged"
    status[active[out & ~done & ~bad]] = "max_steps"
    return ~(bad | done | out)


def record_mask(steps: np.ndarray, per_octave: int) -> np.ndarray:
    """Which steps to keep in a history: all of the first 2 per_octave, then every
    2^k-th step in [2^k per_octave, 2^(k+1) per_octave) (about per_octave points per
    doubling of the step count, so long runs stay small)."""
    ratio = np.maximum(steps, 1) / per_octave
    stride = np.where(steps < 2 * per_octave, 1, 2 ** np.floor(np.log2(ratio))).astype(np.int64)
    return steps % stride == 0


@dataclass
class BatchHistory:
    """Per-step records of a batch solve: for each evaluation, rows idx and their x, y."""

    idx: list[np.ndarray] = field(default_factory=list)
    x: list[np.ndarray] = field(default_factory=list)
    y: list[np.ndarray] = field(default_factory=list)
    t: list[np.ndarray] = field(default_factory=list)

    def append(self, idx: np.ndarray, t: np.ndarray, x: np.ndarray, y: np.ndarray) -> None:
        """Record rows idx at pseudo time t (s) or iteration t."""
        self.idx.append(idx.copy())
        self.t.append(t.copy())
        self.x.append(x.copy())
        self.y.append(y.copy())

    def split(self, m: int) -> list[tuple[np.ndarray, np.ndarray, np.ndarray]]:
        """Per-case (t, x, y) histories, in evaluation order, for cases 0..m-1."""
        if not self.idx:
            return [(np.zeros(0), np.zeros((0, 0)), np.zeros((0, 0)))] * m
        idx = np.concatenate(self.idx)
        t = np.concatenate(self.t)
        x = np.concatenate(self.x)
        y = np.concatenate(self.y)
        order = np.argsort(idx, kind="stable")
        counts = np.bincount(idx, minlength=m)
        bounds = np.cumsum(counts)[:-1]
        return list(zip(np.split(t[order], bounds), np.split(x[order], bounds),
                        np.split(y[order], bounds), strict=True))
