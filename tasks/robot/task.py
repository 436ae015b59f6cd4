"""Task ``robot_design``: multi-objective optimal design of the 4R SIDEMAR service robot.

Seed paper: "A multi-objective optimization design for a 4R service robot" (IJMC 8(2),
2007), eqs. 1-22, Tables I-II, figs. 4-6. Modes:
  evaluate    objectives and constraints of the start design (Table I row "initial guess"
              by default, any design via L_init/A_init);
  scalarized  the paper's scalarised problem solved by SLSQP from the start design, with the
              per-iteration history of objectives, constraints and design (figs. 4-6) and a
              KKT check at the optimum;
  pareto      NSGA-II Pareto front (pymoo), plus the scalarised optimum located on it;
  paper_check the paper's Tables I-II against its own eq. 15 (HIC of the optimum scaled from
              the start, for our readings and the infimum over all readings) and against
              the beam stiffness of its optimum links (tasks/robot/consistency.py).
"""

from __future__ import annotations

import numpy as np
from joblib import Parallel, delayed

from tasks.registry import TaskSpec
from tasks.result import CaseResult, RunContext, Series, Table
from tasks.robot import consistency as cons
from tasks.robot.kinematics import forward
from tasks.robot.objectives import CON_NAMES, OBJ_NAMES, Evaluation, evaluate
from tasks.robot.optimize import (
    Scalarization,
    non_dominated,
    pareto_front,
    solve_scalarized,
)
from tasks.robot.outputs import ROBOT_DESIGN_OUTPUTS
from tasks.robot.params import RobotParams
from tasks.robot.trajectory import joint_travel, min_time, profile

VIOLATION_TOL = 1e-6

_PHYS = (("reach", "m"), ("mass", "kg"), ("mass_links", "kg"), ("dS_x", "m"), ("dS_y", "m"),
         ("dS_z", "m"), ("t_path", "s"), ("hic", "1"), ("hic_at_vmax", "1"),
         ("k_cov", "N/m"), ("v_ee", "m/s"), ("kappa_min", "1"), ("q_path_margin", "rad"))


def _add_design(res: CaseResult, x: np.ndarray, e: Evaluation, suffix: str = "") -> None:
    """Scalars of one design: physical values, objectives, constraints, variables."""
    for name, unit in _PHYS:
        res.add(name + suffix, float(e.info[name]), unit)
    for name, v in zip(OBJ_NAMES, e.f, strict=True):
        res.add(name + suffix, float(v), "1")
    for name, v in zip(CON_NAMES, e.g, strict=True):
        res.add(name + suffix, float(v), "1")
    for i in range(4):
        res.add(f"L{i + 1}{suffix}", float(x[i]), "m")
        res.add(f"A{i + 1}{suffix}", float(x[4 + i]), "m^2")
    res.add("feasible" + suffix, bool(np.all(e.g >= -VIOLATION_TOL)), "")


def _trajectory_series(res: CaseResult, p: RobotParams, x: np.ndarray) -> None:
    """Joint profile and end-point path of the task move for design x (axis t)."""
    m = p.model()
    L = x[:4]
    ref = forward(m.q_ref[None, :], L)
    dq, _ = joint_travel(ref, m.dx_task)
    T, _, _, _ = min_time(dq, m.w_max, m.a_max, m.j_max, m.degree)
    t, off = profile(dq, T, m.degree)
    q = m.q_ref[None, :] - 0.5 * dq[None, :] + off
    res.series["trajectory/joints"] = Series(x=t, values=q, unit="rad",
                                             labels=("q1", "q2", "q3", "q4"))
    res.series["trajectory/H"] = Series(x=t, values=forward(q, L).tip, unit="m",
                                        kind="points3d")


def _history_series(res: CaseResult, hist: list[np.ndarray], F: list[float],
                    evals: list[Evaluation]) -> None:
    it = np.arange(len(hist), dtype=float)
    X = np.array(hist)
    res.series["objectives"] = Series(x=it, values=np.array([e.f for e in evals]), unit="1",
                                      axis="iteration", labels=OBJ_NAMES)
    res.series["scalarised"] = Series(x=it, values=np.array(F), unit="1", axis="iteration")
    res.series["constraints"] = Series(x=it, values=np.array([e.g for e in evals]), unit="1",
                                       axis="iteration", labels=CON_NAMES)
    res.series["design/lengths"] = Series(x=it, values=X[:, :4], unit="m", axis="iteration",
                                          labels=("L1", "L2", "L3", "L4"))
    res.series["design/areas"] = Series(x=it, values=X[:, 4:], unit="m^2", axis="iteration",
                                        labels=("A1", "A2", "A3", "A4"))
    for name, unit in (("reach", "m"), ("mass", "kg"), ("t_path", "s"), ("hic", "1")):
        res.series[f"physical/{name}"] = Series(
            x=it, values=np.array([e.info[name] for e in evals]), unit=unit,
            axis="iteration")
    res.series["physical/displacement"] = Series(
        x=it, values=np.array([[e.info["dS_x"], e.info["dS_y"], e.info["dS_z"]]
                               for e in evals]), unit="m", axis="iteration",
        labels=("dS_x", "dS_y", "dS_z"))


def _scalarized(p: RobotParams, res_init: Evaluation, ctx: RunContext
                ) -> tuple[CaseResult, np.ndarray, np.ndarray]:
    m = p.model()
    x0 = p.x_init()
    lb, ub = p.bounds()
    how = Scalarization(weights=np.array(p.weights), kind=p.scalarization,
                        max_iter=p.max_iter, ftol=p.ftol, solver=p.solver,
                        restarts=p.restarts, kkt_tol=p.kkt_tol)
    sol = solve_scalarized(m, x0, lb, ub, how)
    # optional extra starts (beyond the paper): seeded uniform designs within the bounds,
    # solved in parallel (ctx.inner_n_jobs); the best feasible KKT point wins and its
    # history is the one recorded
    rng = np.random.default_rng(p.seed)
    starts = [lb + rng.random(8) * (ub - lb) for _ in range(p.n_starts - 1)]
    others = Parallel(n_jobs=ctx.inner_n_jobs, prefer=ctx.inner_prefer)(
        delayed(solve_scalarized)(m, x0, lb, ub, how, x_start=xs)
        for xs in starts) if starts else []

    def good(s: object) -> bool:
        return s.max_violation <= VIOLATION_TOL and s.kkt_residual <= p.kkt_tol

    n_better = 0
    for other in others:
        if good(other) and (not good(sol) or other.F_history[-1] < sol.F_history[-1] - 1e-9):
            sol = other
            n_better += 1
    e = evaluate(sol.x, m)
    # convergence is certified by the KKT check, not by SLSQP's own stopping test (which
    # may stop on its iteration limit while creeping along a kink of a max-type objective)
    if sol.max_violation > VIOLATION_TOL:
        status, msg = "infeasible", f"constraint violation {sol.max_violation:.3g} at the end"
    elif sol.kkt_residual > p.kkt_tol:
        status, msg = "not_converged", (f"{p.solver} stopped after {sol.nit} iterations "
                                        f"({sol.message}); KKT residual "
                                        f"{sol.kkt_residual:.3g} exceeds {p.kkt_tol:g}")
    else:
        status, msg = "ok", (f"{p.solver}: {sol.message} after {sol.nit} iterations "
                             f"({sol.restarts} warm restarts); KKT residual "
                             f"{sol.kkt_residual:.2g}")
    res = CaseResult(status=status, message=msg, iterations=sol.nit, nfev=sol.nfev,
                     residual=sol.kkt_residual)
    _add_design(res, sol.x, e)
    _add_design(res, x0, res_init, "_init")
    res.add("scalarised_opt", float(sol.F_history[-1]), "1")
    res.add("kkt_residual", float(sol.kkt_residual), "1")
    res.add("solver_restarts", int(sol.restarts), "1")
    res.add("start_improvements", n_better, "1")
    res.add("max_violation", float(sol.max_violation), "1")
    res.add("n_active", int(sum(v > 0 for v in sol.multipliers.values())), "1")
    res.add("hic_active", bool(sol.multipliers.get("c0", 0.0) > 0.0), "")
    res.add("mass_ratio", e.info["mass"] / res_init.info["mass"], "1")
    res.add("hic_ratio", e.info["hic"] / res_init.info["hic"], "1")
    res.add("reach_ratio", e.info["reach"] / res_init.info["reach"], "1")
    res.add("t_path_ratio", e.info["t_path"] / res_init.info["t_path"], "1")
    # directions of Table II (start -> optimum), for qualitative rows
    res.add("reach_increased", bool(e.info["reach"] > res_init.info["reach"]), "")
    res.add("mass_reduced", bool(e.info["mass"] < res_init.info["mass"]), "")
    res.add("hic_reduced", bool(e.info["hic"] < res_init.info["hic"]), "")
    res.add("t_path_reduced", bool(e.info["t_path"] < res_init.info["t_path"]), "")
    evals = [evaluate(h, m, grad=False) for h in sol.history]
    _history_series(res, sol.history, sol.F_history, evals)
    _trajectory_series(res, p, sol.x)
    return res, sol.x, e.f


def _paper_check(p: RobotParams) -> CaseResult:
    """Eq. 15 scaling of the paper's own HIC and the beam deflection of its optimum links.

    cantilever_*_tube use tubes of wall ``p.wall`` (equal to the solid values if wall = 0).
    """
    res = CaseResult(status="ok", message="paper Tables I-II checked against eq. 15 and "
                     "a cantilever beam model")
    ours = cons.paper_hic_scaled(p.m_oper, p.kcov_model, "motor_speed")
    low = cons.paper_hic_scaled_min()
    res.add("hic_eq15_scaled", ours.hic, "1")
    res.add("hic_eq15_k_factor", ours.k_factor, "1")
    res.add("hic_eq15_m_factor", ours.m_factor, "1")
    res.add("hic_eq15_v_factor", ours.v_factor, "1")
    res.add("hic_eq15_scaled_min", low.hic, "1")
    L, A = np.array(cons.TABLE_I_OPT["L"]), np.array(cons.TABLE_I_OPT["A"])
    for tag, wall in (("solid", 0.0), ("tube", p.wall)):
        d = cons.cantilever_deflection(p.wrench, L, A, p.E, wall)
        res.add(f"cantilever_max_{tag}", float(d.max()), "m")
        res.add(f"cantilever_link_{tag}", int(np.argmax(d)) + 1, "1")
    return res


def run(p: RobotParams, ctx: RunContext = RunContext()) -> CaseResult:  # noqa: B008
    """Solve one case of the 4R design task (see the module docstring)."""
    if p.mode == "paper_check":
        return _paper_check(p)
    m = p.model()
    x0 = p.x_init()
    # numeric errors propagate: pipeline/execute.py stores them as failed with file:line
    e0 = evaluate(x0, m)
    if p.mode == "evaluate":
        feas = bool(np.all(e0.g >= -VIOLATION_TOL))
        res = CaseResult(status="ok", message="start design evaluated"
                         + ("" if feas else " (violates the safety constraints)"))
        _add_design(res, x0, e0)
        _trajectory_series(res, p, x0)
        return res
    res, x_opt, f_opt = _scalarized(p, e0, ctx)
    if p.mode == "scalarized":
        return res
    lb, ub = p.bounds()
    X, F, n_eval = pareto_front(m, x0, lb, ub, p.pop_size, p.n_gen, p.seed)
    if len(F) == 0:
        res.status, res.message = "infeasible", "NSGA-II found no feasible design"
        return res
    f0 = np.maximum(np.abs(e0.f), 1e-6)
    fo = f_opt / f0
    nd = non_dominated(F)
    dominated_by = int(np.sum(np.all(fo >= F, axis=1) & np.any(fo > F, axis=1)))
    span = np.maximum(F.max(axis=0) - F.min(axis=0), 1e-12)
    dist = float(np.min(np.linalg.norm((F - fo) / span, axis=1)))
    res.add("pareto_n", len(F), "1")
    res.add("pareto_nondominated", bool(np.all(nd)), "")
    res.add("pareto_evaluations", n_eval, "1")
    res.add("opt_dominated_by_front", dominated_by, "1")
    res.add("opt_distance_to_front", dist, "1")
    for i, name in enumerate(OBJ_NAMES):
        res.add(f"pareto_{name}_min", float(F[:, i].min()), "1")
    idx = np.arange(len(F), dtype=float)
    res.series["pareto/objectives"] = Series(x=idx, values=F, unit="1", axis="iteration",
                                             labels=OBJ_NAMES)
    res.series["pareto/lengths"] = Series(x=idx, values=X[:, :4], unit="m",
                                          axis="iteration", labels=("L1", "L2", "L3", "L4"))
    res.series["pareto/areas"] = Series(x=idx, values=X[:, 4:], unit="m^2",
                                        axis="iteration", labels=("A1", "A2", "A3", "A4"))
    cols = {name: F[:, i] for i, name in enumerate(OBJ_NAMES)}
    cols.update({f"L{i + 1}": X[:, i] for i in range(4)})
    cols.update({f"A{i + 1}": X[:, 4 + i] for i in range(4)})
    cols["nondominated"] = nd
    units = {**dict.fromkeys(OBJ_NAMES, "1"), **{f"L{i}": "m" for i in range(1, 5)},
             **{f"A{i}": "m^2" for i in range(1, 5)}, "nondominated": ""}
    res.tables["pareto"] = Table(cols, units)
    res.nfev = (res.nfev or 0) + n_eval
    res.message += f"; Pareto front of {len(F)} designs from {n_eval} evaluations"
    return res


TASK = TaskSpec(name="robot_design", version="2", params=RobotParams, run=run,
                doc="4R SIDEMAR service robot: multi-objective optimal design (eqs. 1-22)",
                outputs=ROBOT_DESIGN_OUTPUTS)
