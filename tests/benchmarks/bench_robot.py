"""4R design benchmarks (issue 7). Run: python tests/benchmarks/bench_robot.py

Prints `name: value` lines, ratios against a baseline run in this process:
(a) one evaluation with analytic gradients vs forward finite differences (9 evaluations);
(b) SLSQP with the analytic gradients vs SLSQP with scipy's finite-difference gradients
    (wall time, and the scalarised optimum reached);
(c) SLSQP vs scipy trust-constr on the same weighted-sum problem.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np
from scipy.optimize import NonlinearConstraint, minimize

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))

from tasks.robot.objectives import evaluate  # noqa: E402
from tasks.robot.optimize import ScalarProblem  # noqa: E402
from tasks.robot.params import RobotParams  # noqa: E402


def _timed(f, repeat: int = 1) -> tuple[float, object]:
    t0 = time.perf_counter()
    out = None
    for _ in range(repeat):
        out = f()
    return (time.perf_counter() - t0) / repeat, out


def _fd_grad(x: np.ndarray, m) -> np.ndarray:  # noqa: ANN001
    e0 = evaluate(x, m, grad=False)
    J = np.zeros((7, 8))
    for j in range(8):
        xp = x.copy()
        xp[j] += 1e-7 * x[j]
        J[:, j] = (evaluate(xp, m, grad=False).f - e0.f) / (1e-7 * x[j])
    return J


def main() -> None:
    p = RobotParams()
    m = p.model()
    x0 = p.x_init()
    lb, ub = p.bounds()
    t_an, _ = _timed(lambda: evaluate(x0, m), 20)
    t_fd, _ = _timed(lambda: _fd_grad(x0, m), 5)
    print(f"eval_analytic_grad_s: {t_an:.4f}")
    print(f"fd_over_analytic_grad_ratio: {t_fd / t_an:.2f}")

    f0 = evaluate(x0, m, grad=False).f

    def problem() -> ScalarProblem:
        return ScalarProblem(m, x0.copy(), f0, np.ones(7), "weighted_sum", lb, ub)

    def slsqp(analytic: bool):  # noqa: ANN202
        pr = problem()
        cons = {"type": "ineq", "fun": pr.cons}
        if analytic:
            cons["jac"] = pr.cons_jac
            fun, jac = pr.objective, True
        else:
            fun, jac = (lambda z: pr.objective(z)[0]), None
        return minimize(fun, np.ones(8), jac=jac, method="SLSQP", bounds=pr.bounds(),
                        constraints=[cons], options={"maxiter": 300, "ftol": 1e-14})

    t_a, ra = _timed(lambda: slsqp(True))
    t_n, rn = _timed(lambda: slsqp(False))
    print(f"slsqp_analytic_s: {t_a:.2f}")
    print(f"slsqp_fd_over_analytic_time_ratio: {t_n / t_a:.2f}")
    print(f"slsqp_fd_minus_analytic_objective: {rn.fun - ra.fun:.3e}")

    def tc():  # noqa: ANN202
        pr = problem()
        nl = NonlinearConstraint(pr.cons, 0.0, np.inf, jac=pr.cons_jac)
        return minimize(pr.objective, np.ones(8), jac=True, method="trust-constr",
                        bounds=pr.bounds(), constraints=[nl],
                        options={"maxiter": 1000, "gtol": 1e-8, "xtol": 1e-10})

    t_t, rt = _timed(tc)
    print(f"trust_constr_over_slsqp_time_ratio: {t_t / t_a:.2f}")
    print(f"trust_constr_minus_slsqp_objective: {rt.fun - ra.fun:.3e}")


if __name__ == "__main__":
    main()
