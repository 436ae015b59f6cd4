"""Five-capacity hydraulic circuit of the seed paper, section 5 (figures 11-23, eq. 7).

Fixed-displacement pump GAQF (flow Q_n1) -> node n1. From n1: relief valve VLP to return R
(the valve of section 4); 4-way servo valve SV (edges S->A, B->R open for XSV > 0, S->B, A->R
for XSV < 0, areas proportional to |XSV|, plus a small laminar leakage on every edge; ports
A and B joined by a laminar line); 2-way flow control valve RQ2 = metering orifice SM
(n1 -> 2) and pressure compensator SVP (2 -> n2, eq. 7); adjustable laminar-turbulent
orifice St (n2 -> R) with opening a_St in [0, 1].

Unknowns: p_n1, p_2, p_n2, p_A, p_B, one fictitious capacity c_i each (paper sec. 5):
    c_n1 dp_n1/dt = Q_n1 - Q_vlp - Q_sm - Q_sa - Q_sb
    c_2  dp_2/dt  = Q_sm - Q_svp
    c_n2 dp_n2/dt = Q_svp - Q_st
    c_A  dp_A/dt  = Q_sa - Q_ar - Q_ab
    c_B  dp_B/dt  = Q_ab + Q_sb - Q_br
All elements are monotone and passive and the pump feeds n1 only, so every stationary
pressure lies between p_R and p_n1: this circuit cannot cavitate or reverse a flow (those
regimes are exercised by hydraulic_relief). p_vap is still enforced as a hard lower bound.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Literal

import numpy as np
from pydantic import model_validator

from tasks.hydraulics.batch import StationaryProblem
from tasks.hydraulics.elements import (
    laminar_turbulent,
    laminar_turbulent_area,
    relief_valve,
    turbulent,
)
from tasks.hydraulics.outputs import HYDRAULIC_CIRCUIT_OUTPUTS
from tasks.hydraulics.stationary import StationarySolution, solve_cases
from tasks.params import P, Params
from tasks.registry import TaskSpec
from tasks.result import CaseResult, RunContext, Series

Solver = Literal["pseudo_dynamic", "pseudo_transient", "newton_hybr", "newton_lm"]
NODES = ("p_n1", "p_2", "p_n2", "p_A", "p_B")
FLOWS = ("Q_vlp", "Q_sm", "Q_svp", "Q_st", "Q_sa", "Q_ab", "Q_br", "Q_sb", "Q_ar")
P_LIMIT = 1.0e9  # Pa, |p| beyond this is divergence


class CircuitParams(Params):
    """Circuit of figure 11 (paper sec. 5) and its solver settings."""

    Q_n1: float = P(1.0e-3, "m^3/s", "pump GAQF flow (paper figs 14-23: 1 or 2 l/s)", ge=0,
                    le=0.02)
    XSV: float = P(0.0, "m", "SV spool position, |XSV| <= XSVM (paper figs 14-23)",
                   ge=-0.01, le=0.01)
    a_St: float = P(0.0, "1", "St opening coefficient, 0 closed .. 1 fully open (paper sec. 5)",
                    ge=0, le=1)
    p_R: float = P(1.0e5, "Pa", "return pressure, absolute (chosen, as hydraulic_relief)",
                   ge=0, le=1e7)
    p_vap: float = P(1.0e3, "Pa", "vapour pressure, absolute; hard lower bound (chosen)",
                     ge=0, le=1e6)
    rho: float = P(850.0, "kg/m^3", "oil density (chosen, as hydraulic_relief)", gt=0, le=2000)
    Cd: float = P(0.61, "1", "efflux coefficient of every turbulent orifice (chosen)", gt=0,
                  le=1)
    # VLP: the valve of section 4 (hydraulic_relief defaults)
    p_set: float = P(20.0e6, "Pa", "VLP calibration pressure p* (paper sec. 5)", gt=0, le=1e8)
    A_vlp: float = P(5.02655e-5, "m^2", "VLP poppet area (as hydraulic_relief)", gt=0, le=1e-2)
    KRV: float = P(4.79144e5, "N/m", "VLP spring stiffness (as hydraulic_relief, calibrated "
                   "to paper fig. 3)", gt=0, le=1e9)
    XRVM: float = P(5.0e-4, "m", "VLP maximum lift (as hydraulic_relief)", gt=0, le=0.1)
    Phi_vlp: float = P(0.01, "m", "VLP orifice diameter (as hydraulic_relief)", gt=0, le=1)
    # SV: 4-way servo valve
    XSVM: float = P(5.0e-4, "m", "SV spool end of travel (chosen)", gt=0, le=0.01)
    W_sv: float = P(1.81e-2, "m", "SV metering-edge width (area gradient); calibrated: "
                    "0.6 l/s through S-A-B-R at 20 MPa with XSV = XSVM", gt=0, le=1)
    R_ab: float = P(1.667e10, "Pa s/m^3", "laminar resistance of the A-B line; calibrated "
                    "with W_sv (10 MPa of the 20 MPa at 0.6 l/s)", gt=0, le=1e15)
    G_leak: float = P(3.0e-13, "m^3/s/Pa", "laminar leakage conductance of each SV edge "
                      "(chosen: null leakage 6 ml/s at 20 MPa, ~1 % of the rated 0.6 l/s as "
                      "in servo-valve catalogues; makes the centred "
                      "valve regular)", ge=0, le=1e-9)
    # RQ2: metering orifice SM + pressure compensator SVP (eq. 7)
    RL_sm: float = P(5.0e8, "kg/s/m^4", "SM linear resistance (chosen)", gt=0, le=1e13)
    RQ_sm: float = P(3.71901e11, "kg/m^7", "SM quadratic resistance; calibrated: dp_SM = "
                     "p_svp at the RQ2 setting 1.1 l/s", ge=0, le=1e16)
    p_svp: float = P(1.0e6, "Pa", "SVP regulated differential pressure p* of eq. 7 "
                     "(chosen)", gt=0, le=1e8)
    AR_svp: float = P(5.0e-5, "m^2", "SVP poppet area (chosen)", gt=0, le=1e-2)
    Ksvp: float = P(1.25e4, "N/m", "SVP spring stiffness (chosen: closes fully over 0.5 MPa "
                    "above p_svp)", gt=0, le=1e9)
    Xsvp0: float = P(2.0e-3, "m", "SVP opening at zero lift (chosen)", gt=0, le=0.1)
    Xsvpm: float = P(2.0e-3, "m", "SVP maximum travel (chosen: = Xsvp0, can close fully)",
                     gt=0, le=0.1)
    W_svp: float = P(1.885e-2, "m", "SVP circumferential orifice width (chosen: 6 mm spool)",
                     gt=0, le=1)
    RL_svp: float = P(1.0e9, "kg/s/m^4", "SVP linear resistance (chosen)", ge=0, le=1e13)
    # St: adjustable laminar-turbulent orifice, Q = a_St Q_1(dp)
    RL_st: float = P(2.0e9, "kg/s/m^4", "St linear resistance at a_St = 1 (chosen: 2 MPa at "
                     "1 l/s)", gt=0, le=1e13)
    RQ_st: float = P(6.5e12, "kg/m^7", "St quadratic resistance at a_St = 1 (chosen: RQ2-St "
                     "passes 1 l/s at about 10 MPa)", ge=0, le=1e16)
    # solvers
    solver: Solver = P("pseudo_dynamic", "", "stationary solver: paper's explicit method, SER "
                       "pseudo-transient, or scipy.optimize.root hybr/lm")
    c_n1: float = P(3.6e-12, "m^3/Pa", "fictitious capacity of node n1; calibrated: dt x "
                    "largest |dQ/dp_n1| over the valve map / 0.9 (explicit stability)", gt=0,
                    le=1e-6)
    c_2: float = P(6.6e-12, "m^3/Pa", "fictitious capacity of node 2 (calibrated as c_n1)",
                   gt=0, le=1e-6)
    c_n2: float = P(1.3e-12, "m^3/Pa", "fictitious capacity of node n2 (calibrated as c_n1)",
                    gt=0, le=1e-6)
    c_A: float = P(1.7e-12, "m^3/Pa", "fictitious capacity of node A (calibrated as c_n1)",
                   gt=0, le=1e-6)
    c_B: float = P(1.7e-12, "m^3/Pa", "fictitious capacity of node B (calibrated as c_n1)",
                   gt=0, le=1e-6)
    dt: float = P(1.0e-3, "s", "explicit pseudo-time step (pseudo_dynamic)", gt=0, le=10)
    dt0_ptc: float = P(1.0e-2, "s", "first SER pseudo-time step (pseudo_transient; chosen: "
                       "converges on the whole valve map, 1e-1 does not)", gt=0, le=1e6)
    dt_max: float = P(1.0e3, "s", "largest SER pseudo-time step (pseudo_transient)", gt=0,
                      le=1e12)
    p_0: float = P(1.0e5, "Pa", "initial pressure of every node (paper: the return pressure)",
                   ge=0, le=1e8)
    ftol: float = P(1.0e-10, "m^3/s", "convergence: every node's flow imbalance below this",
                    gt=0, le=1e-3)
    max_steps: int = P(400000, "1", "step budget (explicit steps, PTC steps, root fevals)",
                       ge=1, le=10_000_000)

    @model_validator(mode="after")
    def _consistent(self) -> CircuitParams:
        if abs(self.XSV) > self.XSVM:
            raise ValueError(f"need |XSV| <= XSVM, got XSV={self.XSV}, XSVM={self.XSVM}")
        if not self.p_vap < self.p_R < self.p_set:
            raise ValueError(f"need p_vap < p_R < p_set, got p_vap={self.p_vap}, "
                             f"p_R={self.p_R}, p_set={self.p_set}")
        if self.Xsvpm > self.Xsvp0:
            raise ValueError(f"need Xsvpm <= Xsvp0, got Xsvpm={self.Xsvpm}, Xsvp0={self.Xsvp0}")
        return self


class CircuitBatch:
    """A batch of CircuitParams: its fields as (m,) arrays, the circuit equations and its
    stationary problem."""

    def __init__(self, ps: Sequence[CircuitParams]) -> None:
        self.ps = list(ps)
        for name in CircuitParams.model_fields:
            if name != "solver":
                setattr(self, name, np.array([getattr(p, name) for p in ps], dtype=float))
        self.FRV0 = self.A_vlp * (self.p_set - self.p_R)
        self.c = np.stack([self.c_n1, self.c_2, self.c_n2, self.c_A, self.c_B], axis=1)

    def problem(self) -> StationaryProblem:
        """The five node balances of every case, each node with its capacity c_i, all from
        p_0 (the paper starts from the return pressure), above p_vap."""
        return StationaryProblem(
            model=self.model, jacobian=self.jac, x0=np.repeat(self.p_0[:, None], 5, axis=1),
            capacities=self.c, ftol=self.ftol[:, None],
            max_steps=self.max_steps.astype(np.int64), dt=self.dt, dt0_ser=self.dt0_ptc,
            dt_max=self.dt_max, lower=self.p_vap[:, None], x_limit=P_LIMIT,
            x_scale=self.p_set[:, None], f_scale=1e-3, bound_name="p_vap")

    def results(self, solution: StationarySolution) -> list[CaseResult]:
        """One CaseResult per case (see :func:`_results`)."""
        return _results(self.ps, self, solution)

    _FIELDS = ("Q_n1", "XSV", "a_St", "p_R", "rho", "Cd", "A_vlp", "FRV0", "KRV", "XRVM",
               "Phi_vlp", "W_sv", "R_ab", "G_leak", "RL_sm", "RQ_sm", "p_svp", "AR_svp",
               "Ksvp", "Xsvp0", "Xsvpm", "W_svp", "RL_svp", "RL_st", "RQ_st")

    def _gather(self, idx: np.ndarray | slice) -> dict[str, np.ndarray]:
        """Parameter arrays for batch rows idx, cached while the solver passes the same idx."""
        cached = getattr(self, "_cache", None)
        if cached is not None and cached[0] is idx:
            return cached[1]
        g = {k: getattr(self, k)[idx] for k in self._FIELDS}
        # derived once per active set: SV edge areas, compensator gain
        g["a_pos"] = g["Cd"] * g["W_sv"] * np.maximum(g["XSV"], 0.0)
        g["a_neg"] = g["Cd"] * g["W_sv"] * np.maximum(-g["XSV"], 0.0)
        self._cache = (idx, g)
        return g

    def elements(self, x: np.ndarray, idx: np.ndarray | slice = slice(None)) -> dict:
        """All branch flows (m^3/s), partial derivatives and valve states at pressures x."""
        g = self._gather(idx)
        pn1, p2, pn2, pA, pB = x.T
        e: dict = {}
        e["Q_vlp"], e["d_vlp"], e["X_rv"] = relief_valve(
            pn1, g["p_R"], g["A_vlp"], g["FRV0"], g["KRV"], g["XRVM"], g["Cd"], g["Phi_vlp"],
            g["rho"])
        e["Q_sm"], e["d_sm"] = laminar_turbulent(pn1 - p2, g["RL_sm"], g["RQ_sm"])
        # eq. 7: compensator lift from the SM pressure drop, its area and flow
        xf = g["AR_svp"] * (pn1 - p2 - g["p_svp"]) / g["Ksvp"]
        e["X_svp"] = np.clip(xf, 0.0, g["Xsvpm"])
        dx = np.where((xf > 0) & (xf < g["Xsvpm"]), g["AR_svp"] / g["Ksvp"], 0.0)
        a_svp = g["Cd"] * (g["Xsvp0"] - e["X_svp"]) * g["W_svp"]
        e["Q_svp"], e["d_svp"], dq_da = laminar_turbulent_area(p2 - pn2, g["RL_svp"], a_svp,
                                                               g["rho"])
        e["d_svp_dsm"] = -dq_da * g["Cd"] * g["W_svp"] * dx  # dQ_svp / d(p_n1 - p_2)
        q1, d1 = laminar_turbulent(pn2 - g["p_R"], g["RL_st"], g["RQ_st"])
        e["Q_st"], e["d_st"] = g["a_St"] * q1, g["a_St"] * d1
        a_pos, a_neg = g["a_pos"], g["a_neg"]
        for name, dp, area in (("sa", pn1 - pA, a_pos), ("br", pB - g["p_R"], a_pos),
                               ("sb", pn1 - pB, a_neg), ("ar", pA - g["p_R"], a_neg)):
            q, d, _ = turbulent(dp, area, g["rho"])
            e["Q_" + name] = q + g["G_leak"] * dp
            e["d_" + name] = d + g["G_leak"]
        e["Q_ab"] = (pA - pB) / g["R_ab"]
        e["d_ab"] = 1.0 / g["R_ab"]
        e["Q_n1"] = g["Q_n1"]
        return e

    @staticmethod
    def balances(e: dict) -> np.ndarray:
        """Net flow into n1, 2, n2, A, B (m^3/s), shape (m, 5)."""
        return np.stack([
            e["Q_n1"] - e["Q_vlp"] - e["Q_sm"] - e["Q_sa"] - e["Q_sb"],
            e["Q_sm"] - e["Q_svp"],
            e["Q_svp"] - e["Q_st"],
            e["Q_sa"] - e["Q_ar"] - e["Q_ab"],
            e["Q_ab"] + e["Q_sb"] - e["Q_br"],
        ], axis=1)

    def model(self, x: np.ndarray, idx: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Residuals (m, 5) and explicit flows (m, 9) in the order of FLOWS."""
        e = self.elements(x, idx)
        return self.balances(e), np.stack([e[k] for k in FLOWS], axis=1)

    def jac(self, x: np.ndarray, idx: np.ndarray) -> np.ndarray:
        """Analytic Jacobian d(balances)/d(p_n1, p_2, p_n2, p_A, p_B), shape (m, 5, 5)."""
        e = self.elements(x, idx)
        m = x.shape[0]
        J = np.zeros((m, 5, 5))
        N1, N2, NN2, A, B = range(5)
        # branch derivative w.r.t. its upstream/downstream pressures
        branches = [  # (flow name, from node or None, to node or None, dQ/d(dp))
            ("sm", N1, N2, e["d_sm"]), ("svp", N2, NN2, e["d_svp"]),
            ("st", NN2, None, e["d_st"]), ("sa", N1, A, e["d_sa"]), ("br", B, None, e["d_br"]),
            ("sb", N1, B, e["d_sb"]), ("ar", A, None, e["d_ar"]), ("ab", A, B, e["d_ab"]),
        ]
        for _, i, k, d in branches:
            d = np.broadcast_to(d, (m,))
            # the flow leaves node i and enters node k: dQ/dp_i = d, dQ/dp_k = -d
            J[:, i, i] -= d
            if k is not None:
                J[:, i, k] += d
                J[:, k, i] += d
                J[:, k, k] -= d
        J[:, N1, N1] -= e["d_vlp"]
        # compensator area depends on p_n1 - p_2 (flow Q_svp leaves 2, enters n2)
        s = e["d_svp_dsm"]
        J[:, N2, N1] -= s
        J[:, N2, N2] += s
        J[:, NN2, N1] += s
        J[:, NN2, N2] -= s
        return J


def _results(ps: Sequence[CircuitParams], a: CircuitBatch, sol: StationarySolution
             ) -> list[CaseResult]:
    """CaseResults of a batch from the stationary pressures (m, 5) and per-case histories."""
    x = sol.x
    e = a.elements(x)
    bal = a.balances(e)
    # Gershgorin bound of the spectral radius of dt C^-1 J at the final state: the explicit
    # update is stable there if it is below 2 (sufficient condition)
    with np.errstate(invalid="ignore", over="ignore"):
        J = a.jac(np.where(np.isfinite(x), x, 0.0), np.arange(len(ps)))
        gersh = np.max(a.dt[:, None] * np.abs(J).sum(axis=2) / a.c, axis=1)
    out = []
    for j, p in enumerate(ps):
        resid = float(np.max(np.abs(bal[j])))
        note = ""
        if not sol.converged(j) and p.solver == "pseudo_dynamic":
            note = (f"Gershgorin bound of dt C^-1 J at the last state = {gersh[j]:.3g} "
                    f"(explicit step stable below 2)")
        status, msg = sol.outcome(j, note)
        r = CaseResult(status=status, message=msg, iterations=int(sol.steps[j]),
                       nfev=int(sol.nfev[j]),
                       residual=resid if np.isfinite(resid) else float("nan"))
        for i, name in enumerate(NODES):
            r.add(name, float(x[j, i]), "Pa")
        for name in FLOWS:
            r.add(name, float(e[name][j]) + 0.0, "m^3/s")
        r.add("X_rv", float(e["X_rv"][j]), "m")
        r.add("X_svp", float(e["X_svp"][j]), "m")
        r.add("vlp_open", bool(e["X_rv"][j] > 0.0), "")
        r.add("rq2_regulating", bool(e["X_svp"][j] > 0.0), "")
        r.add("njev", int(sol.njev[j]), "1")
        r.add("gershgorin_ratio", float(gersh[j]), "1")
        for i, name in enumerate(("n1", "2", "n2", "A", "B")):
            r.add(f"imbalance_{name}", float(bal[j, i]), "m^3/s")
        t, xh, yh = sol.history[j]
        if xh.size:
            r.series["pressure"] = Series(x=t, values=xh, unit="Pa", axis=sol.axis,
                                          labels=NODES)
            r.series["flow"] = Series(x=t, values=yh, unit="m^3/s", axis=sol.axis,
                                      labels=FLOWS)
        out.append(r)
    return out


def run(p: CircuitParams, ctx: RunContext = RunContext()) -> CaseResult:
    """Stationary pressures and flows of the circuit for one case (see module doc)."""
    return solve_cases([p], CircuitBatch)[0]


def run_batch(ps: Sequence[CircuitParams], ctx: RunContext = RunContext()
              ) -> list[CaseResult]:
    """Solve many cases; the cases of each solver as one batch.

    Per-case masks keep results equal to one-case runs; Newton cases run one by one.
    """
    return solve_cases(ps, CircuitBatch)


TASK = TaskSpec(name="hydraulic_circuit", version="1", params=CircuitParams, run=run,
                run_batch=run_batch,
                doc="Five-capacity circuit (seed paper sec. 5): pump, VLP, SV, RQ2, St",
                outputs=HYDRAULIC_CIRCUIT_OUTPUTS)
