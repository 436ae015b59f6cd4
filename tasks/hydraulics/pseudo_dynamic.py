"""The paper's explicit pseudo-dynamic method (seed paper section 3, eqs. 1-3, 1bis/2bis).

A stationary system f_i(x) = 0 (eq. 1) is replaced by c_i dx_i/dt = f_i(x) (eq. 2); the
derivatives dx_i/dt = f_i(x)/c_i (eq. 3) are integrated with explicit Euler steps of length
dt until every |f_i| is below its tolerance. Variables that the equations give in closed form
(eq. 1bis) are not integrated: the model evaluates them from the integrated ones at every step
(eq. 2bis) and returns them as ``y``.

The solver works on a *batch* of m independent cases at once (shape (m, n)); each case has its
own convergence mask and stops being updated (and evaluated) once converged, so a batch gives
the same numbers as m separate one-case calls.

Stability: for a scalar equation with |df/dx| <= L the explicit update
x <- x + dt/c f(x) is a contraction iff dt L / c < 2, and monotone (no overshoot) iff
dt L / c <= 1. Above 2 the iteration oscillates with growing or locked amplitude; the solver
then reports non-convergence (never an answer).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

# model(x_active, idx) -> (f, y): residuals f (m_a, n) in the units of c*dx/dt and explicit
# variables y (m_a, k) (k may be 0) for the batch rows ``idx``.
Model = Callable[[np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray]]


@dataclass
class BatchHistory:
    """Per-step records of a batch solve: for each evaluation, rows idx and their x, y."""

    idx: list[np.ndarray] = field(default_factory=list)
    x: list[np.ndarray] = field(default_factory=list)
    y: list[np.ndarray] = field(default_factory=list)
    t: list[np.ndarray] = field(default_factory=list)

    def append(self, idx: np.ndarray, t: np.ndarray, x: np.ndarray, y: np.ndarray) -> None:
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


@dataclass
class PseudoDynamicResult:
    """Outcome of a batch solve. Arrays have one row per case.

    ``history`` keeps every step of short runs and about HIST_POINTS_PER_OCTAVE points per
    doubling of the step count of long ones (always the first and last evaluation).
    ``status`` per case: "converged", "max_steps" (not converged in the step budget) or
    "diverged" (non-finite value or left the admissible box ``x_limit``). ``residual`` is the
    largest |f_i| / ftol_i at the last evaluation (projected on the bounds), so <= 1 when
    converged. ``steps`` counts Euler updates, ``nfev`` model evaluations per case.
    """

    x: np.ndarray
    y: np.ndarray
    f: np.ndarray
    status: np.ndarray
    steps: np.ndarray
    nfev: np.ndarray
    residual: np.ndarray
    history: BatchHistory | None


HIST_POINTS_PER_OCTAVE = 64


def record_mask(steps: np.ndarray, per_octave: int) -> np.ndarray:
    """Which steps to keep in a history: all of the first 2 per_octave, then every
    2^k-th step in [2^k per_octave, 2^(k+1) per_octave) (about per_octave points per
    doubling of the step count, so long runs stay small)."""
    ratio = np.maximum(steps, 1) / per_octave
    stride = np.where(steps < 2 * per_octave, 1, 2 ** np.floor(np.log2(ratio))).astype(np.int64)
    return steps % stride == 0


def projected(f: np.ndarray, x: np.ndarray, lower: np.ndarray, upper: np.ndarray) -> np.ndarray:
    """Residual with the components that push a variable out through an active bound zeroed."""
    at_lo = (x <= lower) & (f < 0)
    at_hi = (x >= upper) & (f > 0)
    return np.where(at_lo | at_hi, 0.0, f)


def solve_pseudo_dynamic(
    model: Model,
    x0: np.ndarray,
    c: np.ndarray,
    dt: np.ndarray,
    ftol: np.ndarray,
    max_steps: np.ndarray | int,
    *,
    lower: np.ndarray | float = -np.inf,
    upper: np.ndarray | float = np.inf,
    x_limit: np.ndarray | float = np.inf,
    record: bool = True,
) -> PseudoDynamicResult:
    """Integrate c_i dx_i/dt = f_i(x) (eq. 2) by explicit Euler (eq. 3) for a batch of cases.

    x0, c, ftol: (m, n) or broadcastable; dt, max_steps: (m,) or scalar. ``lower``/``upper``
    are hard bounds (e.g. vapour pressure): x is clipped to them after each step and a
    component resting on a bound with f pushing outwards counts as balanced. ``x_limit``:
    |x| beyond it means divergence.
    """
    x = np.array(x0, dtype=float, ndmin=2)
    m, n = x.shape
    c = np.broadcast_to(np.asarray(c, dtype=float), (m, n))
    ftol = np.broadcast_to(np.asarray(ftol, dtype=float), (m, n))
    dt = np.broadcast_to(np.asarray(dt, dtype=float), (m,))
    max_steps = np.broadcast_to(np.asarray(max_steps, dtype=np.int64), (m,))
    lower = np.broadcast_to(np.asarray(lower, dtype=float), (m, n))
    upper = np.broadcast_to(np.asarray(upper, dtype=float), (m, n))
    x_limit = np.broadcast_to(np.asarray(x_limit, dtype=float), (m, n))
    x = np.clip(x, lower, upper)

    steps = np.zeros(m, dtype=np.int64)
    nfev = np.zeros(m, dtype=np.int64)
    status = np.full(m, "running", dtype=object)
    residual = np.full(m, np.inf)
    f_last = np.full((m, n), np.nan)
    y_last: np.ndarray | None = None
    history = BatchHistory() if record else None
    active = np.arange(m)

    while active.size:
        xa = x[active]
        fa, ya = model(xa, active)
        fa = np.asarray(fa, dtype=float).reshape(active.size, n)
        ya = np.asarray(ya, dtype=float).reshape(active.size, -1)
        if y_last is None:
            y_last = np.full((m, ya.shape[1]), np.nan)
        nfev[active] += 1
        fp = projected(fa, xa, lower[active], upper[active])
        f_last[active] = fa
        y_last[active] = ya
        res = np.max(np.abs(fp) / ftol[active], axis=1)
        residual[active] = res
        bad = ~np.isfinite(res) | np.any(np.abs(xa) > x_limit[active], axis=1)
        done = res <= 1.0
        out = steps[active] >= max_steps[active]
        status[active[bad]] = "diverged"
        status[active[done & ~bad]] = "converged"
        status[active[out & ~done & ~bad]] = "max_steps"
        keep = ~(bad | done | out)
        if history is not None:
            rec = ~keep | record_mask(steps[active], HIST_POINTS_PER_OCTAVE)
            history.append(active[rec], steps[active[rec]] * dt[active[rec]], xa[rec], ya[rec])
        if not keep.all():  # same array object while the active set is unchanged
            active, xa, fp = active[keep], xa[keep], fp[keep]
        if not active.size:
            break
        # eq. 3 integrated by one explicit Euler step, then clipped to the hard bounds
        xa = xa + (dt[active, None] / c[active]) * fp
        x[active] = np.clip(xa, lower[active], upper[active])
        steps[active] += 1

    assert y_last is not None
    return PseudoDynamicResult(x=x, y=y_last, f=f_last, status=status, steps=steps, nfev=nfev,
                               residual=residual, history=history)
