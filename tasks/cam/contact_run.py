"""Piecewise integration of a cam-follower with unilateral contact (seed paper sec. 6).

Both follower models (the two-dof model of eq. 17 and the five-dof model of fig. 2) are
integrated segment by segment: in contact until the contact force would turn tensile
(contact loss), in free flight until the gap closes (impact), each switch an event of
solve_ivp. :class:`ContactRun` is the log of such a run (the state at the current segment
start, the kept samples, the switches and the energy they exchange); :class:`Integration`
the integrator settings both models take.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import brentq


@dataclass(frozen=True)
class Integration:
    """How a follower run is integrated.

    ``sample_rate`` (Hz) of the output grid; ``rtol`` (1) of the integrator; ``method`` of
    solve_ivp; ``max_events`` contact changes before the run counts as chattering;
    ``max_step_fraction`` (1) of the shortest contact period as the largest step (events
    are looked for at step ends only).
    """

    sample_rate: float = 20000.0
    rtol: float = 1e-7
    method: str = "DOP853"
    max_events: int = 2000
    max_step_fraction: float = 0.5


DEFAULT_INTEGRATION = Integration()


@dataclass
class ContactRun:
    """State and log of a piecewise run: t (s, absolute), z, mode, samples and switches."""

    t: float
    z: np.ndarray
    contact: bool = True
    out_t: list[np.ndarray] = field(default_factory=list)
    out_z: list[np.ndarray] = field(default_factory=list)
    out_c: list[np.ndarray] = field(default_factory=list)
    loss: list[float] = field(default_factory=list)       # s, absolute contact-loss times
    impact_t: list[float] = field(default_factory=list)   # s, absolute impact times
    impact_v: list[float] = field(default_factory=list)   # m/s, impact speeds
    nfev: int = 0
    n_events: int = 0
    n_missed: int = 0
    d_switch: float = 0.0   # J, energy removed at the switches
    status: str = "ok"
    message: str = ""

    def keep_samples(self, ts: np.ndarray, zs: np.ndarray, t_until: float, t0: float
                     ) -> None:
        """Keep the grid samples of a segment before ``t_until`` (segment ends excluded,
        except the run's first point t0)."""
        keep = (ts < t_until) & ((ts > self.t) | (ts == t0))
        if keep.any():
            self.out_t.append(ts[keep])
            self.out_z.append(zs[:, keep])
            self.out_c.append(np.full(int(keep.sum()), self.contact))

    def switch(self, t: float, z: np.ndarray, energy: Callable[[float, np.ndarray, bool],
                                                               float],
               impact_speed: Callable[[float, np.ndarray], float]) -> None:
        """Change mode at (t, z): log a loss or an impact and the energy the switch removes."""
        self.t, self.z = t, z
        e_before = energy(t, z, self.contact)
        if self.contact:
            self.loss.append(t)
        else:
            self.impact_t.append(t)
            self.impact_v.append(impact_speed(t, z))
        self.contact = not self.contact
        self.d_switch += e_before - energy(t, z, self.contact)
        self.n_events += 1

    def fail(self, t0: float, message: str) -> None:
        """The integrator failed at the current segment start."""
        self.status = "failed"
        self.message = f"integrator failed at t={self.t - t0:.6g} s: {message}"

    def samples(self, n_state: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Kept samples: times T (s, absolute), states Z (n_state, k), contact flags C."""
        if not self.out_t:
            return np.empty(0), np.empty((n_state, 0)), np.empty(0, bool)
        return (np.concatenate(self.out_t), np.concatenate(self.out_z, axis=1),
                np.concatenate(self.out_c))


def integrate_segment(run: ContactRun, rhs: Callable[[float, np.ndarray, bool], np.ndarray],
                      fn: Callable[[float, np.ndarray], float], tf: float, t_grid: np.ndarray,
                      method: str, rtol: float, atol: float | np.ndarray, max_step: float,
                      stops: list | None = None) -> Any:
    """One segment of ``run`` from ``run.t`` to at most ``tf`` (s) in its contact mode: stops
    at the mode switch ``fn`` (leaving contact: falling through 0; impact: rising), sampled at
    the ``t_grid`` instants inside the segment and at its ends; ``stops``: further terminal
    events. Adds the evaluations to ``run.nfev``; returns solve_ivp's solution."""
    contact = run.contact

    def ev(tt, zz, fn=fn):
        return fn(tt, zz)

    ev.terminal = True  # type: ignore[attr-defined]
    ev.direction = -1.0 if contact else 1.0  # type: ignore[attr-defined]
    sel = np.r_[run.t, t_grid[(t_grid > run.t) & (t_grid < tf)], tf]  # ends, samples
    sol = solve_ivp(lambda tt, zz, c=contact: rhs(tt, zz, c), (run.t, tf), run.z,
                    method=method, rtol=rtol, atol=atol, t_eval=sel,
                    events=[ev, *stops] if stops else ev, max_step=max_step,
                    dense_output=True)
    run.nfev += sol.nfev
    return sol


def locate_hidden_switch(fn: Callable[[float, np.ndarray], float], sol, ts: np.ndarray,
                         zs: np.ndarray, bad: int, contact: bool,
                         need_sign_change: bool = False) -> float:
    """Time of a switch that hid inside one step (sample ``bad`` is in the other mode).

    brentq on the dense output between the last sample still in the current mode and the
    first in the wrong one; a switch right at the segment start gives ts[bad].
    ``need_sign_change``: also require the switching function to have changed sign at
    ts[bad] before using brentq.
    """
    sgn = 1.0 if contact else -1.0      # sign of fn while in the current mode
    j = bad - 1
    while j > 0 and not sgn * fn(ts[j], zs[:, j]) > 0.0:
        j -= 1
    bracketed = sgn * fn(ts[j], zs[:, j]) > 0.0
    if need_sign_change:
        bracketed = bracketed and sgn * fn(ts[bad], zs[:, bad]) < 0.0
    if bracketed:
        return brentq(lambda tt: fn(tt, sol.sol(tt)), ts[j], ts[bad], xtol=1e-13,
                      rtol=4 * np.finfo(float).eps)
    return ts[bad]
