"""The barrier method on a problem with a closed-form optimum (water filling).

min sum_i w_i |v_i|^2  s.t.  sum_i v_i = b (3 equalities),  |v_i| <= 1 (one per node).

KKT: v_i = t_i b/|b| with t_i = min(1, lam / w_i) and sum_i t_i = |b|; a scalar root gives
lam. With b = (3, 0, 0) and w = 1..6 the node of weight 1 sits on its limit.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import brentq

from tasks.orbit.barrier import BarrierOptions, barrier_solve


class WaterFilling:
    """The problem above in the SparseBarrierProblem layout (z = [v_1, ..., v_m])."""

    def __init__(self, w: np.ndarray, b: np.ndarray) -> None:
        self.w, self.b = np.asarray(w, float), np.asarray(b, float)
        self.m = len(self.w)
        self.n = 3 * self.m
        self.n_eq = 3
        self.n_ineq = self.m
        self.eq_jac_pattern = (np.tile(np.arange(3), self.m), np.arange(self.n))
        self.ineq_cols = np.arange(self.n).reshape(self.m, 3)

    def cost(self, z: np.ndarray) -> tuple[float, np.ndarray]:
        v = z.reshape(-1, 3)
        return float(np.sum(self.w * np.sum(v * v, axis=1))), (2 * self.w[:, None] * v).ravel()

    def cost_hess_diag(self) -> np.ndarray:
        return np.repeat(2 * self.w, 3)

    def eq(self, z: np.ndarray) -> np.ndarray:
        return z.reshape(-1, 3).sum(axis=0) - self.b

    def eq_jac(self, z: np.ndarray) -> np.ndarray:
        return np.tile(np.eye(3), self.m)

    def eq_jac_values(self, z: np.ndarray) -> np.ndarray:
        return np.ones(self.n)

    def ineq(self, z: np.ndarray) -> np.ndarray:
        v = z.reshape(-1, 3)
        return 1.0 - np.sum(v * v, axis=1)

    def ineq_grad_blocks(self, z: np.ndarray) -> np.ndarray:
        return -2.0 * z.reshape(-1, 3)

    def ineq_jac(self, z: np.ndarray) -> np.ndarray:
        J = np.zeros((self.m, self.n))
        J[np.arange(self.m)[:, None], self.ineq_cols] = self.ineq_grad_blocks(z)
        return J

    def ineq_hess_diag(self, z: np.ndarray, wt: np.ndarray) -> np.ndarray:
        return np.repeat(-2.0 * np.asarray(wt), 3)

    def ineq_hess(self, z: np.ndarray, wt: np.ndarray) -> np.ndarray:
        return np.diag(self.ineq_hess_diag(z, wt))

    def optimum(self) -> tuple[np.ndarray, float]:
        nb = float(np.linalg.norm(self.b))
        lam = brentq(lambda L: np.sum(np.minimum(1.0, L / self.w)) - nb, 1e-12, 1e6)
        t = np.minimum(1.0, lam / self.w)
        v = t[:, None] * (self.b / nb)[None, :]
        return v.ravel(), float(np.sum(self.w * t * t))


W = np.arange(1.0, 7.0)


@pytest.mark.parametrize("engine", ["newton", "slsqp", "trust-constr"])
def test_barrier_reaches_the_water_filling_optimum(engine: str) -> None:
    prob = WaterFilling(W, np.array([3.0, 0.0, 0.0]))
    z_star, J_star = prob.optimum()
    assert np.isclose(np.linalg.norm(z_star[:3]), 1.0)  # the limit is active at node 1
    z0 = np.tile([0.5, 0.2, -0.1], prob.m)  # inside |v| < 1, equalities violated
    mu_final = 1e-8
    opt = BarrierOptions(engine=engine, mu0=1e-1, mu_final=mu_final, sub_tol=1e-12,
                         sub_tol_mu=0.25)
    res = barrier_solve(prob, z0, opt)
    assert res.status == "ok", res.message
    J = prob.cost(res.z)[0]
    # a log-barrier minimiser is feasible and above the optimum by at most m * mu
    assert np.all(prob.ineq(res.z) > 0.0)
    assert J_star <= J <= J_star + prob.m * mu_final * (1 + 1e-6)
    np.testing.assert_allclose(res.z, z_star, atol=1e-5)
    np.testing.assert_allclose(prob.eq(res.z), 0.0, atol=1e-10)
    # eq. 33 once inside (mu falls by b, the last step clamps at mu_final); before that,
    # while the modified barrier leaves a violation, mu rises by 1/b
    h = res.history
    for a, b in zip(h[:-1], h[1:], strict=True):
        if a["max_violation"] > 0.0:
            assert b["mu"] == pytest.approx(a["mu"] / opt.b) and a["log_barrier"] == 0.0
        else:
            assert b["mu"] == pytest.approx(max(a["mu"] * opt.b, mu_final))
    assert h[-1]["mu"] == mu_final and h[-1]["log_barrier"] == 1.0


def test_infeasible_start_goes_through_the_modified_barrier() -> None:
    prob = WaterFilling(W, np.array([3.0, 0.0, 0.0]))
    _, J_star = prob.optimum()
    z0 = np.tile([2.0, 0.0, 0.0], prob.m)  # every |v_i| = 2 > 1: all inequalities violated
    res = barrier_solve(prob, z0, BarrierOptions(engine="newton", mu_final=1e-8))
    assert res.status == "ok", res.message
    assert res.history[0]["log_barrier"] == 0.0 and res.history[-1]["log_barrier"] == 1.0
    assert prob.cost(res.z)[0] == pytest.approx(J_star, abs=prob.m * 1e-8 * 1.01)


def test_impossible_request_is_infeasible_with_the_best_violation() -> None:
    # sum of six unit vectors cannot reach |b| = 7: best max violation is 1 - (7/6)^2 < 0
    prob = WaterFilling(W, np.array([7.0, 0.0, 0.0]))
    res = barrier_solve(prob, np.zeros(prob.n), BarrierOptions(engine="newton", mu_max=1e3))
    assert res.status == "infeasible", res.message
    bound = (7.0 / 6.0) ** 2 - 1.0  # equal vectors 7/6: no point violates less
    assert bound <= res.best_violation <= 1.03 * bound  # the cost still tilts it, by ~w/mu
    np.testing.assert_allclose(prob.eq(res.z), 0.0, atol=1e-8)


def test_barrier_weight_updates() -> None:
    """Eq. 33 divides mu by 1/b; the superlinear rule takes min(b mu, mu^1.5)."""
    from tasks.orbit.barrier import next_mu

    lin = BarrierOptions(b=0.3)
    sup = BarrierOptions(b=0.3, mu_update="superlinear")
    assert next_mu(1e-2, lin) == pytest.approx(3e-3)
    assert next_mu(1e-2, sup) == pytest.approx(1e-3)
    assert next_mu(0.5, sup) == pytest.approx(0.15)  # b mu is the smaller while mu > b^2


@pytest.mark.parametrize("incl", [30.0, 38.0])
def test_primal_dual_and_superlinear_reach_the_paper_barrier_optimum(incl: float) -> None:
    """The barrier of eq. 31-33 as printed (primal curvature, mu b) and ours (primal-dual
    curvature, superlinear mu) land on the same optimum; ours in fewer Newton steps when
    the limit is active (0 -> 38 deg)."""
    from tasks.orbit.task import OrbitParams, run

    kw = dict(incl1_deg=incl, n_phases=4, nonlinear_check=False)
    paper = run(OrbitParams(**kw, barrier_update="linear", barrier_primal_dual=False))
    ours = run(OrbitParams(**kw))
    assert paper.status == ours.status == "ok"
    assert ours.scalars["J_N2s"] == pytest.approx(paper.scalars["J_N2s"], rel=1e-8)
    assert ours.scalars["thrust_peak_N"] == pytest.approx(paper.scalars["thrust_peak_N"],
                                                          rel=1e-6)
    assert ours.scalars["outer_iterations"] < paper.scalars["outer_iterations"]
    if incl == 38.0:
        assert ours.scalars["sqp_iterations"] < paper.scalars["sqp_iterations"]
