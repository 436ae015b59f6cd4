"""The general solvers: explicit pseudo-dynamic (paper sec. 3) and SER pseudo-transient."""

from __future__ import annotations

import numpy as np
import pytest

from tasks.hydraulics.batch import StationaryProblem, record_mask
from tasks.hydraulics.pseudo_dynamic import solve_pseudo_dynamic
from tasks.hydraulics.pseudo_transient import solve_pseudo_transient
from tasks.hydraulics.stationary import SOLVERS, solve

A = np.array([[3.0, -1.0, 0.0], [-1.0, 2.0, -0.5], [0.0, -0.5, 1.0]])  # SPD
B = np.array([1.0, 2.0, -1.0])


def linear(x: np.ndarray, idx: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """f(x) = b - A x (eq. 1), with the explicit variable y = sum(x) (eq. 1bis)."""
    return B[None, :] - x @ A.T, x.sum(axis=1, keepdims=True)


def test_linear_system_solution_and_rate() -> None:
    c, dt = 1.0, 0.2
    r = solve_pseudo_dynamic(StationaryProblem(linear, np.zeros((1, 3)), c, 1e-12, 10_000, dt))
    x_star = np.linalg.solve(A, B)
    assert r.status[0] == "converged"
    np.testing.assert_allclose(r.x[0], x_star, atol=1e-11)
    assert r.y[0, 0] == pytest.approx(x_star.sum(), abs=1e-11)  # explicit variable
    assert r.nfev[0] == r.steps[0] + 1
    # asymptotic contraction per step = max |1 - dt lambda / c| (Euler on a linear system)
    _, xh, _ = r.history.split(1)[0]
    err = np.linalg.norm(xh - x_star, axis=1)
    rate_obs = err[60] / err[59]
    rate_th = np.max(np.abs(1 - dt * np.linalg.eigvalsh(A) / c))
    assert rate_obs == pytest.approx(rate_th, rel=1e-3)


@pytest.mark.parametrize(("ratio", "expect"), [(0.9, "monotone"), (1.9, "oscillating"),
                                                (2.1, "unstable")])
def test_scalar_stability_limit(ratio: float, expect: str) -> None:
    k, c = 2.0, 1.0
    dt = ratio * c / k   # dt k / c = ratio

    def f(x, idx):
        return -k * (x - 1.0), np.zeros((x.shape[0], 0))

    r = solve_pseudo_dynamic(StationaryProblem(f, np.zeros((1, 1)), c, 1e-10, 2000, dt,
                                               x_limit=1e6))
    _, xh, _ = r.history.split(1)[0]
    d = np.diff(xh[:, 0])
    if expect == "unstable":
        assert r.status[0] in ("max_steps", "diverged")
    else:
        assert r.status[0] == "converged" and r.x[0, 0] == pytest.approx(1.0, abs=1e-9)
        assert np.all(d > 0) if expect == "monotone" else np.any(d < 0)


def test_bound_holds_and_counts_as_balanced() -> None:
    def f(x, idx):
        return -np.ones_like(x), np.zeros((x.shape[0], 0))  # pushes down forever

    r = solve_pseudo_dynamic(StationaryProblem(f, np.full((1, 1), 5.0), 1.0, 1e-9, 100, 1.0,
                                               lower=2.0))
    assert r.status[0] == "converged" and r.x[0, 0] == 2.0


def test_batch_masks_equal_solo_runs() -> None:
    rhs = np.array([[1.0], [5.0], [-3.0], [0.5]])
    dts = np.array([0.1, 0.3, 0.45, 0.05])

    def f(x, idx):
        return rhs[idx] - 2.0 * x, x * 2

    rb = solve_pseudo_dynamic(StationaryProblem(f, np.zeros((4, 1)), 1.0, 1e-12, 5000, dts))
    for j in range(4):
        def fj(x, idx, j=j):
            return f(x, np.full(idx.shape, j))
        rs = solve_pseudo_dynamic(StationaryProblem(fj, np.zeros((1, 1)), 1.0, 1e-12, 5000,
                                                   dts[j]))
        assert rs.steps[0] == rb.steps[j] and rs.nfev[0] == rb.nfev[j]
        assert rs.x[0, 0] == rb.x[j, 0]
    assert len(set(rb.steps)) == 4  # they really stopped at different steps


def cubic(x: np.ndarray, idx: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    return 10.0 - x**3 - x, np.zeros((x.shape[0], 0))


def cubic_jac(x: np.ndarray, idx: np.ndarray) -> np.ndarray:
    return (-3 * x**2 - 1)[:, :, None]


def test_pseudo_transient_converges_fast_and_quadratically() -> None:
    x_star = 2.0  # 8 + 2 = 10
    r = solve_pseudo_transient(StationaryProblem(cubic, np.zeros((1, 1)), 1.0, 1e-13, 200, 0.1,
                                                jacobian=cubic_jac, dt_max=1e12))
    assert r.status[0] == "converged" and r.x[0, 0] == pytest.approx(x_star, abs=1e-13)
    _, xh, _ = r.history.split(1)[0]
    e = np.abs(xh[:, 0] - x_star)
    e = e[e > 1e-12]
    assert e[-1] / e[-2] ** 2 < 10.0  # Newton-like final steps (quadratic)
    pd = solve_pseudo_dynamic(StationaryProblem(cubic, np.zeros((1, 1)), 1.0, 1e-13, 100_000,
                                                0.05))
    assert pd.status[0] == "converged" and r.nfev[0] < pd.nfev[0]


def test_history_decimation() -> None:
    s = np.arange(400_001)
    m = record_mask(s, 64)
    assert m[:128].all() and m.sum() < 1000


# ----------------------------------------------------------------------------- the driver
def _linear_problem(lower: float = -np.inf) -> StationaryProblem:
    """Two nodes, f = b - A x (A symmetric positive definite): root x* = A^-1 b."""
    A = np.array([[3.0, -1.0], [-1.0, 2.0]])
    b = np.array([[1.0, 4.0], [-2.0, 1.0]])  # two cases

    def model(x: np.ndarray, idx: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return b[idx] - x @ A.T, np.zeros((x.shape[0], 0))

    def jac(x: np.ndarray, idx: np.ndarray) -> np.ndarray:
        return np.broadcast_to(-A, (x.shape[0], 2, 2)).copy()

    return StationaryProblem(model, np.zeros((2, 2)), 1.0, 1e-12, 10_000, 0.2, jacobian=jac,
                             dt_max=1e6, lower=lower, bound_name="x_min")


@pytest.mark.parametrize("solver", SOLVERS)
def test_every_solver_of_the_driver_finds_the_same_root(solver: str) -> None:
    sol = solve(_linear_problem(), solver)
    x_star = np.linalg.solve(np.array([[3.0, -1.0], [-1.0, 2.0]]),
                             np.array([[1.0, 4.0], [-2.0, 1.0]]).T).T
    assert np.allclose(sol.x, x_star, atol=1e-11)
    for j in range(2):
        status, msg = sol.outcome(j)
        assert status == "ok" and msg.startswith(f"{solver}: converged in ")
        assert sol.history[j][1].shape[1] == 2


@pytest.mark.parametrize("solver", SOLVERS)
def test_a_root_beyond_the_bound_rests_on_it(solver: str) -> None:
    # case 1's root has x_0 = -0.6 < 0: with lower = 0 node 0 rests on the bound, its flow
    # pushing outwards, and node 1 balances with it: x = (0, 0.5). The pseudo-time methods
    # find that state; scipy's root is unconstrained, so the driver clamps its root to the
    # bound and the same flow-balance test rejects it (node 1 no longer balances) rather
    # than reporting a wrong state as converged.
    sol = solve(_linear_problem(lower=0.0), solver)
    assert sol.converged(0)
    if solver.startswith("newton"):
        assert sol.status[1] == "failed_root" and "root -0.6 Pa < x_min, clamped" in sol.notes[1]
        assert sol.outcome(1)[0] == "not_converged"
    else:
        assert sol.converged(1) and sol.x[1, 0] == 0.0
        assert sol.x[1, 1] == pytest.approx(0.5, abs=1e-11)
        status, msg = sol.outcome(1, "task note")
        assert status == "ok" and msg.endswith("evaluations; task note")


def test_the_driver_names_its_solvers() -> None:
    with pytest.raises(ValueError, match="pseudo_dynamic"):
        solve(_linear_problem(), "euler")


def test_not_converged_is_reported_with_the_budget() -> None:
    p = _linear_problem()
    sol = solve(StationaryProblem(p.model, p.x0, 1.0, 1e-12, 3, 0.2), "pseudo_dynamic")
    status, msg = sol.outcome(0)
    assert status == "not_converged" and msg == "pseudo_dynamic: max_steps after 3 steps, 4 " \
        "evaluations"
