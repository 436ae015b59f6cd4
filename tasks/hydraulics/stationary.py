"""One driver for the hydraulic stationary problems of the seed paper (section 3).

A task states its stationary problem as a :class:`tasks.hydraulics.batch.StationaryProblem`
(the node flow balances, their Jacobian, the initial pressures and the fictitious
capacities, for a batch of cases) and the driver solves it by one of three methods:

- ``pseudo_dynamic``: the paper's method. Every node gets a fictitious capacity, so the
  stationary disequilibrium of each equation becomes a pressure derivative (eq. 2-3), which
  is time-integrated by explicit steps from the initial pressures until every flow balances;
- ``pseudo_transient``: the same capacities, linearly implicit steps whose length grows by
  switched evolution relaxation (SER) until the step is Newton's;
- ``newton_hybr`` / ``newton_lm``: scipy.optimize.root on the balances, case by case.

Every method accepts a case by the same test (every flow balance within ``ftol``, the
components on a hard bound pushing outwards counted as balanced) and reports it in the same
words (:meth:`StationarySolution.outcome`).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np

from tasks.hydraulics.batch import StationaryProblem, projected
from tasks.hydraulics.newton import solve_root
from tasks.hydraulics.pseudo_dynamic import solve_pseudo_dynamic
from tasks.hydraulics.pseudo_transient import solve_pseudo_transient
from tasks.result import CaseResult

ARRAY_SOLVERS = ("pseudo_dynamic", "pseudo_transient")
SOLVERS = (*ARRAY_SOLVERS, "newton_hybr", "newton_lm")
History = tuple[np.ndarray, np.ndarray, np.ndarray]
_NO_HISTORY: History = (np.zeros(0), np.zeros((0, 0)), np.zeros((0, 0)))


@dataclass
class StationarySolution:
    """Stationary state of a batch of m cases and how each was reached.

    ``status`` per case: "converged", "max_steps", "diverged" (pseudo-time methods) or
    "failed_root" (scipy). ``x`` (m, n) final unknowns; ``steps`` explicit / SER steps or
    root iterations, ``nfev`` model evaluations, ``njev`` Jacobian evaluations; ``history``
    per case (t, x, y) on ``axis`` "t" (pseudo time, s) or "iteration"; ``notes`` the
    solver's remarks per case (a clamped root, scipy's message), "" for none.
    """

    solver: str
    status: list[str]
    x: np.ndarray
    steps: np.ndarray
    nfev: np.ndarray
    njev: np.ndarray
    history: list[History]
    axis: str
    notes: list[str]

    def converged(self, j: int) -> bool:
        """Whether case j met the flow-balance test."""
        return self.status[j] == "converged"

    def outcome(self, j: int, task_note: str = "") -> tuple[str, str]:
        """Case j's status ("ok" / "not_converged") and message, with the task's own note."""
        steps, nfev = int(self.steps[j]), int(self.nfev[j])
        if self.converged(j):
            status, msg = "ok", f"{self.solver}: converged in {steps} steps, {nfev} evaluations"
        else:
            status = "not_converged"
            msg = f"{self.solver}: {self.status[j]} after {steps} steps, {nfev} evaluations"
        return status, "; ".join(s for s in (msg, task_note, self.notes[j]) if s)


def solve(problem: StationaryProblem, solver: str) -> StationarySolution:
    """Solve every case of ``problem`` with ``solver`` (one of SOLVERS)."""
    if solver not in SOLVERS:
        raise ValueError(f"solver must be one of {SOLVERS}, got {solver!r}")
    m = np.array(problem.x0, ndmin=2).shape[0]
    if solver in ARRAY_SOLVERS:
        explicit = solver == "pseudo_dynamic"
        sol = solve_pseudo_dynamic(problem) if explicit else solve_pseudo_transient(problem)
        njev = np.zeros(m, dtype=int) if explicit else sol.njev  # type: ignore[union-attr]
        hist = sol.history.split(m) if sol.history is not None else [_NO_HISTORY] * m
        return StationarySolution(solver, [str(s) for s in sol.status], sol.x, sol.steps,
                                  sol.nfev, njev, hist, "t", [""] * m)
    cases = [_newton_case(problem, j, solver.removeprefix("newton_")) for j in range(m)]
    return StationarySolution(
        solver, [c.status for c in cases], np.stack([c.x for c in cases]),
        np.array([c.iterations for c in cases]), np.array([c.nfev for c in cases]),
        np.array([c.njev for c in cases]), [c.history for c in cases], "iteration",
        [c.note for c in cases])



@dataclass
class _RootCase:
    """One case solved by scipy.optimize.root, judged by the flow-balance test."""

    status: str
    x: np.ndarray
    iterations: int
    nfev: int
    njev: int
    history: History
    note: str


def _newton_case(problem: StationaryProblem, j: int, method: str) -> _RootCase:
    """Case j by scipy.optimize.root(method); a root beyond a hard bound is clamped to it."""
    b = problem.arrays()
    m, n = b.shape
    idx = np.array([j])  # one object: a model may cache per-case data while idx is the same

    def fun(x: np.ndarray) -> np.ndarray:
        return problem.model(x[None, :], idx)[0][0]

    def jac(x: np.ndarray) -> np.ndarray:
        return problem.jacobian(x[None, :], idx)[0]  # type: ignore[misc]

    sol = solve_root(fun, jac if problem.jacobian is not None else None, b.x[j],
                     np.broadcast_to(np.asarray(problem.x_scale, dtype=float), (m, n))[j],
                     np.broadcast_to(np.asarray(problem.f_scale, dtype=float), (m, n))[j],
                     method, maxfev=int(b.max_steps[j]))
    notes = []
    clamped = (sol.x < b.lower[j]) | (sol.x > b.upper[j])
    x = np.clip(sol.x, b.lower[j], b.upper[j])
    if clamped.any():  # e.g. an unconstrained root below the vapour pressure
        vals = ", ".join(f"{v:.6g}" for v in sol.x[clamped])
        notes.append(f"unconstrained root {vals} Pa < {problem.bound_name}, clamped")
        f = np.asarray(fun(x), dtype=float)
    else:
        f = sol.f
    # the same acceptance as the pseudo-time methods: the flow balance, not MINPACK's flag
    good = bool(np.all(np.abs(projected(f, x, b.lower[j], b.upper[j])) <= b.ftol[j]))
    if not good or not sol.success:
        notes.append(f"scipy: {' '.join(sol.message.split())}")
    xs = sol.xs
    ys = problem.model(xs, np.full(len(xs), j))[1] if len(xs) else np.zeros((0, 0))
    return _RootCase("converged" if good else "failed_root", x, sol.iterations, sol.nfev,
                     sol.njev, (np.arange(len(xs), dtype=float), xs, np.asarray(ys)),
                     "; ".join(notes))


class StationaryBatch(Protocol):
    """What a hydraulic task supplies for a batch of its cases."""

    def problem(self) -> StationaryProblem:
        """The batch's stationary problem."""

    def results(self, solution: StationarySolution) -> list[CaseResult]:
        """One CaseResult per case from the solution."""



def solve_cases(ps: Sequence[Any], batch: Callable[[Sequence[Any]], StationaryBatch]
                ) -> list[CaseResult]:
    """One result per params object, in order: the cases of each solver as one batch.

    ``p.solver`` names the method; ``batch(group)`` states the group's problem and turns
    the solution into results. Per-case masks keep a batch equal to one-case runs.
    """
    out: list[CaseResult | None] = [None] * len(ps)
    for solver in SOLVERS:
        idx = [i for i, p in enumerate(ps) if p.solver == solver]
        if idx:
            group = batch([ps[i] for i in idx])
            for i, r in zip(idx, group.results(solve(group.problem(), solver)), strict=True):
                out[i] = r
    assert all(r is not None for r in out), "every case has a known solver"
    return out  # type: ignore[return-value]
