"""The scalarised optimum (SLSQP), its KKT certificate, and the Pareto front (NSGA-II)."""

import numpy as np
import pytest

from tasks.registry import get
from tasks.robot.objectives import evaluate
from tasks.robot.optimize import ScalarProblem, kkt_residual, non_dominated, pareto_front
from tasks.robot.params import RobotParams

TASK = get("robot_design")


@pytest.fixture(scope="module")
def equal() -> object:
    return TASK.run(RobotParams())


def test_optimum_is_kkt_point_and_feasible(equal) -> None:  # noqa: ANN001
    s = equal.scalars
    assert equal.status == "ok", equal.message
    assert s["kkt_residual"] < 1e-3
    assert s["max_violation"] < 1e-6 and s["feasible"]
    assert s["hic"] <= 100.0 * (1 + 1e-6) and s["hic_active"]
    assert equal.iterations <= RobotParams().max_iter


def test_kkt_check_rejects_non_optimal_points() -> None:
    """The certificate can fail: at the start design the residual is O(1)."""
    p = RobotParams()
    m = p.model()
    x0 = p.x_init()
    f0 = evaluate(x0, m, grad=False).f
    lb, ub = p.bounds()
    prob = ScalarProblem(m, x0, f0, np.ones(7), "weighted_sum", lb, ub)
    res, _ = kkt_residual(prob, np.ones(8))
    assert res > 0.1


def test_optimum_is_a_local_minimum_along_feasible_directions(equal) -> None:  # noqa: ANN001
    """Second check independent of the multipliers: no feasible random step improves F."""
    p = RobotParams()
    m = p.model()
    x0 = p.x_init()
    f0 = evaluate(x0, m, grad=False).f
    x = np.array([equal.scalars[f"L{i}"] for i in range(1, 5)]
                 + [equal.scalars[f"A{i}"] for i in range(1, 5)])
    lb, ub = p.bounds()
    F = float(np.sum(evaluate(x, m, grad=False).f / f0))
    rng = np.random.default_rng(3)
    better = 0
    for _ in range(40):
        d = rng.normal(size=8) * x * 1e-3
        y = np.clip(x + d, lb, ub)
        e = evaluate(y, m, grad=False)
        if np.all(e.g >= 0) and np.sum(e.f / f0) < F - 1e-9 * F:
            better += 1
    assert better == 0


def test_history_series_figs_4_to_6(equal) -> None:  # noqa: ANN001
    ser = equal.series
    n = len(ser["objectives"].x)
    # start + one entry per SLSQP iteration (callback) + the returned point when the last
    # callback saw another iterate (solve_scalarized appends it)
    assert 2 <= n <= equal.iterations + 2
    for k in ("constraints", "design/lengths", "design/areas", "scalarised"):
        assert ser[k].axis == "iteration" and len(ser[k].x) == n
    F = ser["scalarised"].values
    assert F[0] == pytest.approx(7.0)  # sum of f_i/f_i(start) at the start
    # the start violates HIC <= 100 (7242), so the feasible optimum may score above it
    assert F[-1] == pytest.approx(equal.scalars["scalarised_opt"], rel=1e-12)
    g = ser["constraints"].values
    assert g[0, 0] < 0.0 and np.all(g[-1] >= -1e-6)
    assert np.allclose(ser["design/lengths"].values[0], RobotParams().L_init)
    assert ser["trajectory/H"].kind == "points3d"


def test_optimum_trades_reach_for_hic(equal) -> None:  # noqa: ANN001
    """Our equal-weight optimum (targets not from Table II): mass and HIC fall as in
    Table II, but the reach falls too: with v = omega_std R (sec. 3.5) every metre of reach
    raises the HIC, whose constraint is active with a positive multiplier, and f1 gains
    less from reach than the HIC constraint charges for it."""
    s = equal.scalars
    assert equal.status == "ok", equal.message
    assert s["mass_reduced"] and s["hic_reduced"] and s["t_path_reduced"]
    assert not s["reach_increased"] and s["reach_ratio"] < 1.0
    assert s["hic_active"]
    p = RobotParams()
    x = np.array([s[f"L{i}"] for i in range(1, 5)] + [s[f"A{i}"] for i in range(1, 5)])
    e = evaluate(x, p.model())
    # d HIC / d L1 > 0 (g_hic = 1 - HIC/100 falls): longer links cost HIC
    assert e.dg[0, 0] < 0.0
    assert e.info["hic"] == pytest.approx(p.HIC_max, rel=1e-6)


def test_min_max_scalarisation() -> None:
    r = TASK.run(RobotParams(scalarization="min_max"))
    assert r.status == "ok", r.message
    f = r.series["objectives"].values
    f0 = f[0]
    worst = np.max(f[-1] / f0)
    assert worst == pytest.approx(r.scalars["scalarised_opt"], rel=1e-6)
    # a min-max optimum balances several objectives at the common worst level
    assert np.sum(f[-1] / f0 >= worst * (1 - 1e-4)) >= 2
    assert r.scalars["kkt_residual"] < 1e-3


def test_non_dominated_filter() -> None:
    F = np.array([[1, 2], [2, 1], [2, 2], [0.5, 3], [1, 2]])
    assert non_dominated(F).tolist() == [True, True, False, True, True]


def test_pareto_front_small_and_deterministic() -> None:
    # a short scalar solve (max_iter 40) keeps this fast; the front does not depend on it
    p = RobotParams(mode="pareto", pop_size=12, n_gen=3, seed=5, max_iter=40)
    r1 = TASK.run(p)
    assert r1.status in ("ok", "not_converged"), r1.message
    F = r1.series["pareto/objectives"].values
    assert non_dominated(F).all() and r1.scalars["pareto_nondominated"]
    lb, ub = p.bounds()
    X2, F2, n2 = pareto_front(p.model(), p.x_init(), lb, ub, p.pop_size, p.n_gen, p.seed)
    assert np.array_equal(F, F2) and n2 == r1.scalars["pareto_evaluations"]
    assert np.array_equal(r1.series["pareto/lengths"].values, X2[:, :4])
    assert r1.scalars["opt_distance_to_front"] >= 0.0
    table = r1.tables["pareto"]  # one Parquet row per front member
    assert len(table) == len(F) and table.columns["nondominated"].all()
    np.testing.assert_array_equal(table.columns["f7_hic"], F[:, 6])


def test_expected_failures_are_results() -> None:
    # an unattainable HIC limit: SLSQP cannot reach feasibility
    r = TASK.run(RobotParams(HIC_max=1e-3, max_iter=40))
    assert r.status in ("infeasible", "not_converged")
    assert r.message


def test_run_is_deterministic() -> None:
    p = RobotParams(mode="scalarized", scalarization="min_max", max_iter=40)
    a, b = TASK.run(p), TASK.run(p)
    assert a.scalars == b.scalars


@pytest.mark.slow
def test_pareto_default_budget_locates_the_optimum() -> None:
    """Nightly: the default NSGA-II budget; the scalarised optimum is not dominated."""
    r = TASK.run(RobotParams(mode="pareto"))
    assert r.status == "ok", r.message
    assert r.scalars["pareto_nondominated"]
    assert r.scalars["opt_dominated_by_front"] == 0


@pytest.mark.slow
@pytest.mark.xfail(strict=True, reason="known limitation, measured 2026-12-14/15: trust-constr "
                   "stalls on the max-of-pieces objectives (workspace maxima, slowest joint): "
                   "600 iterations, KKT residual 0.057 to 1, reported as not_converged; SLSQP "
                   "with warm restarts (the default) reaches 1.4e-6. Strict: if trust-constr "
                   "gets there, this fails until the mark is removed")
def test_trust_constr_reaches_a_kkt_point() -> None:
    r = TASK.run(RobotParams(solver="trust-constr"))
    assert r.status == "ok", r.message
    assert r.scalars["kkt_residual"] < 1e-3 and r.scalars["feasible"]


@pytest.mark.slow
def test_extra_starts_never_worse_than_the_paper_start(equal) -> None:  # noqa: ANN001
    r = TASK.run(RobotParams(n_starts=4))
    assert r.status == "ok", r.message
    assert r.scalars["scalarised_opt"] <= equal.scalars["scalarised_opt"] + 1e-12
