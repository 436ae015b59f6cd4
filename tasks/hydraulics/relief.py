"""Simplified hydraulic system of the seed paper, section 4 (figure 1, eqs. 4-6).

Supply tank S (constant p_S) -> laminar-turbulent orifice St -> node C1, where the relief valve
VLP drains Q_vlp to the return R and the user U absorbs Q_u (negative: backflow). The one
implicit unknown is p_C1; Q_st and Q_vlp are explicit (eq. 1bis/2bis), and the paper's
pseudo-dynamic form is eq. 6: C dp_C1/dt = Q_st - Q_u - Q_vlp.

Cavitation: p_C1 cannot fall below the vapour pressure p_vap (a hard lower bound). When the
requested Q_u exceeds what St passes at p_C1 = p_vap, the node rests at p_vap and the case
reports the flow actually delivered (Q_u_delivered < Q_u) and ``cavitating = True``.

Solvers (``solver`` field): ``pseudo_dynamic`` (paper, explicit Euler of eq. 6),
``pseudo_transient`` (SER pseudo-transient continuation), ``newton_hybr`` / ``newton_lm``
(scipy.optimize.root), all through the one driver :mod:`tasks.hydraulics.stationary`.
``run_batch`` solves many cases as one numpy array.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np
from pydantic import model_validator
from scipy.optimize import brentq

from tasks.hydraulics.batch import StationaryProblem
from tasks.hydraulics.elements import laminar_turbulent, relief_valve
from tasks.hydraulics.outputs import HYDRAULIC_RELIEF_OUTPUTS
from tasks.hydraulics.stationary import StationarySolution, solve_cases
from tasks.params import P, Params
from tasks.registry import TaskSpec
from tasks.result import CaseResult, RunContext, Series

Solver = Literal["pseudo_dynamic", "pseudo_transient", "newton_hybr", "newton_lm"]

# Paper operating points used by the calibration (section 4, figures 3 and 6).
PAPER_P_C1_AT_QU0 = 23.0e6      # Pa, fig. 3: p_C1 "about 23 MPa" at Q_u = 0
PAPER_Q_ST_AT_QU0 = 1.4e-3      # m^3/s, fig. 3: Q_st "about 1.4 l/s" at Q_u = 0
PAPER_Q_U_CAV_LIMIT = 5.95e-3   # m^3/s, fig. 6: cavitation limit
P_C1_LIMIT = 1.0e9              # Pa, |p_C1| beyond this is divergence


class ReliefParams(Params):
    """Simplified hydraulic system of figure 1 (paper section 4) and its solver settings."""

    p_S: float = P(30.0e6, "Pa", "supply tank pressure (paper sec. 4)", gt=0, le=1e8)
    p_R: float = P(1.0e5, "Pa", "return pressure, absolute (chosen: atmospheric tank)",
                   ge=0, le=1e7)
    p_vap: float = P(1.0e3, "Pa", "vapour pressure of the oil, absolute (chosen: mineral oil "
                     "< 1 kPa); hard lower bound of p_C1", ge=0, le=1e6)
    p_set: float = P(20.0e6, "Pa", "VLP calibration (cracking) pressure p* (paper sec. 4); "
                     "preload FRV0 = A_vlp (p_set - p_R)", gt=0, le=1e8)
    Q_u: float = P(0.0, "m^3/s", "user flow, + absorbed, - backflow (paper sec. 4, figs 3-10)",
                   ge=-0.02, le=0.02)
    RL_st: float = P(4.98712e9, "kg/s/m^4", "St linear resistance; calibrated to Q_st = 1.4 "
                     "l/s at p_C1 = 23 MPa (fig. 3) and cavitation at Q_u = 5.95 l/s (fig. 6)",
                     gt=0, le=1e13)
    RQ_st: float = P(9.19753e9, "kg/m^7", "St quadratic resistance; calibrated with RL_st "
                     "(same two paper points)", ge=0, le=1e16)
    A_vlp: float = P(5.02655e-5, "m^2", "VLP poppet area (chosen: 8 mm poppet)", gt=0, le=1e-2)
    KRV: float = P(4.79144e5, "N/m", "VLP spring stiffness; calibrated so the VLP passes "
                   "1.4 l/s at 23 MPa (fig. 3, Q_u = 0)", gt=0, le=1e9)
    XRVM: float = P(5.0e-4, "m", "VLP maximum poppet travel (chosen: saturates at 24.8 MPa "
                    "so a -3 l/s backflow reverses Q_st, figs 9-10)", gt=0, le=0.1)
    Cd_vlp: float = P(0.61, "1", "VLP efflux coefficient (chosen: sharp-edged orifice)",
                      gt=0, le=1)
    Phi_vlp: float = P(0.01, "m", "VLP orifice diameter (chosen: 10 mm seat)", gt=0, le=1)
    rho: float = P(850.0, "kg/m^3", "oil density (chosen: mineral hydraulic oil)", gt=0,
                   le=2000)
    solver: Solver = P("pseudo_dynamic", "", "stationary solver: paper's explicit method, SER "
                       "pseudo-transient, or scipy.optimize.root hybr/lm")
    C_C1: float = P(1.0e-12, "m^3/Pa", "fictitious capacity C of eq. 6 (chosen: V/beta = "
                    "1.5 l / 1.5 GPa); explicit step stable iff dt L / C < 2", gt=0, le=1e-6)
    dt: float = P(1.0e-3, "s", "pseudo-time step of the explicit method (chosen: dt L/C ~ 0.73,"
                  " monotone); also the first SER step of pseudo_transient", gt=0, le=10)
    dt_max: float = P(1.0e3, "s", "largest SER pseudo-time step (pseudo_transient)", gt=0,
                      le=1e12)
    p_C1_0: float = P(1.0e5, "Pa", "initial p_C1 (paper: the return pressure)", ge=0, le=1e8)
    ftol: float = P(1.0e-11, "m^3/s", "convergence: |Q_st - Q_u - Q_vlp| below this", gt=0,
                    le=1e-3)
    max_steps: int = P(20000, "1", "step budget (explicit steps, PTC steps, root fevals)",
                       ge=1, le=10_000_000)

    @model_validator(mode="after")
    def _pressures_ordered(self) -> ReliefParams:
        if not self.p_vap < self.p_R < self.p_set:
            raise ValueError(f"need p_vap < p_R < p_set, got p_vap={self.p_vap}, "
                             f"p_R={self.p_R}, p_set={self.p_set}")
        if not self.p_R < self.p_S:
            raise ValueError(f"need p_R < p_S, got p_R={self.p_R}, p_S={self.p_S}")
        return self

    @property
    def FRV0(self) -> float:
        """VLP spring preload (N) giving cracking at p_set."""
        return self.A_vlp * (self.p_set - self.p_R)


def calibrate(p_S: float = 30.0e6, p_R: float = 1.0e5, p_vap: float = 1.0e3,
              p_set: float = 20.0e6, rho: float = 850.0, Cd_vlp: float = 0.61,
              Phi_vlp: float = 0.01, A_vlp: float = 5.02655e-5,
              p_C1_0: float = PAPER_P_C1_AT_QU0, Q_st_0: float = PAPER_Q_ST_AT_QU0,
              Q_cav: float = PAPER_Q_U_CAV_LIMIT) -> dict[str, float]:
    """RL_st, RQ_st (St) and KRV (VLP) from the paper's operating points.

    St: dp = RL Q + RQ Q^2 through (Q_st_0, p_S - p_C1_0) [fig. 3] and (Q_cav, p_S - p_vap)
    [fig. 6: at the cavitation limit the VLP is shut, Q_st = Q_u, p_C1 = p_vap].
    VLP: at Q_u = 0 it must drain Q_st_0 at p_C1_0 (open, unsaturated lift).
    """
    M = np.array([[Q_st_0, Q_st_0**2], [Q_cav, Q_cav**2]])
    RL, RQ = np.linalg.solve(M, [p_S - p_C1_0, p_S - p_vap])
    k = Cd_vlp * np.pi * Phi_vlp
    KRV = k * A_vlp * (p_C1_0 - p_set) * np.sqrt(2.0 * (p_C1_0 - p_R) / rho) / Q_st_0
    return {"RL_st": float(RL), "RQ_st": float(RQ), "KRV": float(KRV)}


# ----------------------------------------------------------------------------- model
class ReliefBatch:
    """A batch of ReliefParams: its fields as (m,) arrays and its stationary problem."""

    def __init__(self, ps: Sequence[ReliefParams]) -> None:
        self.ps = list(ps)
        for name in ReliefParams.model_fields:
            if name != "solver":
                setattr(self, name, np.array([getattr(p, name) for p in ps], dtype=float))
        self.FRV0 = self.A_vlp * (self.p_set - self.p_R)

    def problem(self) -> StationaryProblem:
        """Eq. 6 for every case: one node C1 of capacity C_C1, from p_C1_0, above p_vap."""
        return StationaryProblem(
            model=self.model, jacobian=self.jac, x0=self.p_C1_0[:, None],
            capacities=self.C_C1[:, None], ftol=self.ftol[:, None],
            max_steps=self.max_steps.astype(np.int64), dt=self.dt, dt_max=self.dt_max,
            lower=self.p_vap[:, None], x_limit=P_C1_LIMIT, x_scale=self.p_S[:, None],
            f_scale=1e-3, bound_name="p_vap")

    def results(self, solution: StationarySolution) -> list[CaseResult]:
        """One CaseResult per case (see :func:`_results`)."""
        return _results(self.ps, self, solution)

    def flows(self, p_C1: np.ndarray, idx: np.ndarray | slice = slice(None)):
        """Q_st, dQ_st/dp_C1, Q_vlp, dQ_vlp/dp_C1, XRV at p_C1 (eq. 5/6 lines 1-2)."""
        q_st, dq_st = laminar_turbulent(self.p_S[idx] - p_C1, self.RL_st[idx], self.RQ_st[idx])
        q_v, dq_v, xrv = relief_valve(p_C1, self.p_R[idx], self.A_vlp[idx], self.FRV0[idx],
                                      self.KRV[idx], self.XRVM[idx], self.Cd_vlp[idx],
                                      self.Phi_vlp[idx], self.rho[idx])
        return q_st, -dq_st, q_v, dq_v, xrv

    def model(self, x: np.ndarray, idx: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Eq. 6: residual Q_st - Q_u - Q_vlp (m^3/s) and explicit (Q_st, Q_vlp, XRV)."""
        p = x[:, 0]
        q_st, _, q_v, _, xrv = self.flows(p, idx)
        return (q_st - self.Q_u[idx] - q_v)[:, None], np.stack([q_st, q_v, xrv], axis=1)

    def jac(self, x: np.ndarray, idx: np.ndarray) -> np.ndarray:
        """d(residual)/dp_C1, shape (m_a, 1, 1)."""
        _, dq_st, _, dq_v, _ = self.flows(x[:, 0], idx)
        return (dq_st - dq_v)[:, None, None]

    def lipschitz(self) -> np.ndarray:
        """Upper bound L of |d(residual)/dp_C1| over all p_C1 (m^3/s/Pa).

        |dQ_st/dp| <= 1/RL (at dp = 0); dQ_vlp/dp grows with p on the regulating range and
        falls after saturation, so its maximum is just below the saturation pressure.
        """
        p_sat = self.p_R + (self.FRV0 + self.KRV * self.XRVM) / self.A_vlp
        k = self.Cd_vlp * np.pi * self.Phi_vlp
        d = p_sat - self.p_R
        dq_v = k * (self.A_vlp / self.KRV * np.sqrt(2 * d / self.rho)
                    + self.XRVM / np.sqrt(2 * self.rho * d))
        return 1.0 / self.RL_st + dq_v


def stability_ratio(p: ReliefParams) -> float:
    """dt L / C_C1: explicit pseudo-dynamic step is stable below 2, monotone below 1."""
    a = ReliefBatch([p])
    return float(p.dt * a.lipschitz()[0] / p.C_C1)


def brentq_solve(p: ReliefParams, xtol: float = 1e-6) -> tuple[float, int]:
    """Independent stationary p_C1 (Pa) and residual evaluations: brentq on eq. 5 reduced.

    r(p) = Q_st(p) - Q_u - Q_vlp(p) is strictly decreasing; if r(p_vap) < 0 the node
    cavitates and the answer is p_vap.
    """
    a = ReliefBatch([p])
    count = [0]

    def r(x: float) -> float:
        count[0] += 1
        q_st, _, q_v, _, _ = a.flows(np.array([x]))
        return float(q_st[0] - p.Q_u - q_v[0])

    if r(p.p_vap) <= 0.0:
        return p.p_vap, count[0]
    hi = max(p.p_S, p.p_set) * 2.0
    while r(hi) > 0.0:
        hi *= 2.0
    root = brentq(r, p.p_vap, hi, xtol=xtol, rtol=4 * np.finfo(float).eps, maxiter=500)
    return float(root), count[0]


def reference_brentq(p: ReliefParams, xtol: float = 1e-6) -> float:
    """Stationary p_C1 (Pa) from :func:`brentq_solve` (the independent reference)."""
    return brentq_solve(p, xtol)[0]


# ----------------------------------------------------------------------------- results
@dataclass(frozen=True)
class _Balance:
    """Node C1 of a batch at the solved p_C1 (m,): flows (m^3/s), lift (m), dt L / C (1)."""

    p_C1: np.ndarray
    q_st: np.ndarray
    q_vlp: np.ndarray
    x_rv: np.ndarray
    imbalance: np.ndarray
    stability_ratio: np.ndarray


def _results(ps: Sequence[ReliefParams], a: ReliefBatch, sol: StationarySolution
             ) -> list[CaseResult]:
    """CaseResults of a batch from the stationary p_C1 and the per-case histories."""
    p_C1 = sol.x[:, 0]
    q_st, _, q_v, _, xrv = a.flows(p_C1)
    bal = _Balance(p_C1, q_st, q_v, xrv, q_st - a.Q_u - q_v, a.dt * a.lipschitz() / a.C_C1)
    return [_one_result(p, j, bal, sol) for j, p in enumerate(ps)]


def _one_result(p: ReliefParams, j: int, bal: _Balance, sol: StationarySolution
                ) -> CaseResult:
    """Case j: cavitation at p_vap, the delivered flow, and the outcome in words."""
    p_C1, imbalance, ratio = float(bal.p_C1[j]), float(bal.imbalance[j]), \
        float(bal.stability_ratio[j])
    q_st, q_v, xrv = float(bal.q_st[j]) + 0.0, float(bal.q_vlp[j]) + 0.0, \
        float(bal.x_rv[j]) + 0.0
    cavitating = bool(p_C1 <= p.p_vap and imbalance < 0.0)
    delivered = q_st - q_v if cavitating else p.Q_u
    note = ""
    if sol.converged(j):
        residual = 0.0 if cavitating else abs(imbalance)
        if cavitating:
            note = (f"cavitation: p_C1 held at p_vap, delivers Q_u = {delivered:.6g} m^3/s "
                    f"of the {p.Q_u:.6g} requested")
    else:
        residual = abs(imbalance) if np.isfinite(imbalance) else float("nan")
        if p.solver == "pseudo_dynamic" and ratio >= 2.0:
            note = (f"explicit step unstable: dt*L/C_C1 = {ratio:.3g} >= 2 "
                    f"(reduce dt or raise C_C1)")
    status, msg = sol.outcome(j, note)
    res = CaseResult(status=status, message=msg, iterations=int(sol.steps[j]),
                     nfev=int(sol.nfev[j]), residual=residual)
    res.add("p_C1", p_C1, "Pa")
    res.add("Q_st", q_st, "m^3/s")
    res.add("Q_vlp", q_v, "m^3/s")
    res.add("X_rv", xrv, "m")
    res.add("Q_u_delivered", delivered, "m^3/s")
    res.add("Q_u_deficit", p.Q_u - delivered, "m^3/s")
    res.add("cavitating", cavitating, "")
    res.add("vlp_open", bool(xrv > 0.0), "")
    res.add("st_reversed", bool(q_st < 0.0), "")
    res.add("p_C1_above_p_S", bool(p_C1 > p.p_S), "")
    res.add("flow_imbalance", imbalance, "m^3/s")
    res.add("FRV0", p.FRV0, "N")
    res.add("stability_ratio", ratio, "1")
    t_hist, x_hist, y_hist = sol.history[j]
    res.add("pseudo_time", float(t_hist[-1]) if t_hist.size else 0.0, "s")
    if x_hist.size:
        res.series["pressure/p_C1"] = Series(x=t_hist, values=x_hist[:, 0], unit="Pa",
                                             axis=sol.axis)
        res.series["flow"] = Series(x=t_hist, values=y_hist[:, :2], unit="m^3/s",
                                    axis=sol.axis, labels=("Q_st", "Q_vlp"))
    return res


def run(p: ReliefParams, ctx: RunContext = RunContext()) -> CaseResult:
    """Stationary state of the simplified system for one case (see module doc)."""
    return solve_cases([p], ReliefBatch)[0]


def run_batch(ps: Sequence[ReliefParams], ctx: RunContext = RunContext()) -> list[CaseResult]:
    """Solve many cases; the cases of each solver as one vectorised batch.

    Cases may differ in any field; per-case convergence masks keep the results identical to
    one-case runs. Newton cases are solved one by one (scipy.optimize.root is scalar).
    """
    return solve_cases(ps, ReliefBatch)


TASK = TaskSpec(name="hydraulic_relief", version="2", params=ReliefParams, run=run,
                run_batch=run_batch,
                doc="Simplified hydraulic system (seed paper sec. 4): St orifice, VLP, user",
                outputs=HYDRAULIC_RELIEF_OUTPUTS)
