"""The adaptive barrier weights (Mehrotra predictor-corrector, barrier_update: adaptive):
same optimum as the monotone rules, a KKT point of the last barrier subproblem, the same
outcome on an impossible request, and the pieces it is built from (banded KKT solve,
fraction-to-boundary step from the quadratic constraint model)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from tasks.orbit.barrier import (
    BarrierOptions,
    _assembler,
    _boundary_step,
    _newton_system,
    _phi_fn,
    barrier_solve,
)
from tasks.orbit.task import OrbitParams, build_problem
from tests.tasks.orbit.test_barrier import WaterFilling

W = np.arange(1.0, 7.0)
MU_FINAL = 1e-8


def _opts(update: str) -> BarrierOptions:
    return BarrierOptions(engine="newton", primal_dual=True, mu_update=update, mu0=1e-1,
                          mu_final=MU_FINAL, sub_tol=1e-12, sub_tol_mu=0.25)


def test_adaptive_weights_reach_the_water_filling_optimum() -> None:
    prob = WaterFilling(W, np.array([3.0, 0.0, 0.0]))
    z_star, J_star = prob.optimum()
    z0 = np.tile([0.5, 0.2, -0.1], prob.m)  # inside |v| < 1, equalities violated
    ada = barrier_solve(prob, z0, _opts("adaptive"))
    sup = barrier_solve(prob, z0, _opts("superlinear"))
    assert ada.status == sup.status == "ok", ada.message
    # one outer row for the adaptive phase (it reached mu_final), one for the last subproblem
    assert [h["mu"] for h in ada.history] == [MU_FINAL, MU_FINAL]
    assert ada.history[0]["sub_success"] == 1.0 and ada.history[0]["log_barrier"] == 1.0
    J = prob.cost(ada.z)[0]
    assert J_star <= J <= J_star + prob.m * MU_FINAL * (1 + 1e-6)  # log-barrier duality gap
    np.testing.assert_allclose(ada.z, z_star, atol=1e-5)
    # the same barrier minimiser as the monotone rule, in fewer Newton steps
    np.testing.assert_allclose(ada.z, sup.z, atol=1e-9)
    assert ada.n_inner < sup.n_inner


def _barrier_stationarity(nlp, z: np.ndarray, mu: float) -> float:  # noqa: ANN001
    """max |grad (F + mu sum -ln c) + A' y| with least-squares y, over max |grad F|."""
    _, g = nlp.cost(z)
    c = nlp.ineq(z)
    gb = g - mu * (nlp.ineq_jac(z).T @ (1.0 / c))
    A = nlp.eq_jac(z)
    y, *_ = np.linalg.lstsq(A.T, -gb, rcond=None)
    return float(np.max(np.abs(gb + A.T @ y)) / np.max(np.abs(g)))


@pytest.mark.parametrize("incl", [30.0, 38.0])
def test_adaptive_result_is_a_kkt_point_of_the_last_subproblem(incl: float) -> None:
    """At the returned point: h = 0, c > 0 and the gradient of cost + mu_final barrier lies
    in the row space of dh/dz (stationarity), the same point as the superlinear rule."""
    B = build_problem(OrbitParams(incl1_deg=incl, n_phases=4, nonlinear_check=False))
    ada = barrier_solve(B.nlp, B.z_blend, B.opt)
    assert B.opt.mu_update == "adaptive"  # the task's default
    sup = barrier_solve(B.nlp, B.z_blend, dataclasses.replace(B.opt, mu_update="superlinear"))
    assert ada.status == sup.status == "ok", ada.message
    assert np.max(np.abs(B.nlp.eq(ada.z))) <= 1e-9 and np.all(B.nlp.ineq(ada.z) > 0.0)
    # 1.04 at the blend start; the stopping rule (Newton decrement dz'H dz <= 1e-12 with
    # the curvature lam / c ~ mu / c^2 ~ 1e2 at the active nodes) allows ~1e-5
    assert _barrier_stationarity(B.nlp, ada.z, B.opt.mu_final) <= 1e-6
    assert B.nlp.J_of(ada.z) == pytest.approx(B.nlp.J_of(sup.z), rel=1e-10)
    assert ada.n_inner < sup.n_inner
    if incl == 38.0:  # the limit binds: some node within 1e-3 of it (c = 10 (1 - |u|^2))
        assert np.min(B.nlp.ineq(ada.z)) < 1e-3


def test_impossible_request_falls_back_to_the_monotone_rule() -> None:
    """No interior optimum: the adaptive phase gives up (its row says so) and the
    superlinear rule runs from the same start, to the same infeasible verdict and point."""
    prob = WaterFilling(W, np.array([7.0, 0.0, 0.0]))
    ada = barrier_solve(prob, np.zeros(prob.n), _opts("adaptive"))
    sup = barrier_solve(prob, np.zeros(prob.n), _opts("superlinear"))
    assert ada.status == sup.status == "infeasible", ada.message
    assert ada.history[0]["sub_success"] == 0.0
    assert ada.history[1:] == sup.history
    assert ada.best_violation == sup.best_violation
    np.testing.assert_array_equal(ada.z, sup.z)


def test_banded_kkt_solve_matches_superlu() -> None:
    B = build_problem(OrbitParams(incl1_deg=38.0, n_phases=4, nonlinear_check=False))
    nlp = B.nlp
    z = B.z_blend + 0.01
    c = nlp.ineq(z)
    kkt = _assembler(nlp)
    s = _newton_system(nlp, z, c, 1e-3, _phi_fn("log", 1e-3), 1e-3 / c)
    jv = nlp.eq_jac_values(z)
    rhs = -np.concatenate([s.g, nlp.eq(z)])
    x_band = kkt.factor(s.hd, s.hb, jv)(rhs)
    M = kkt.matrix(s.hd, s.hb, jv)
    x_lu = kkt.solve(M, rhs)
    assert kkt.order is not None and max(kkt.band) < 30  # the element order keeps it banded
    np.testing.assert_allclose(x_band, x_lu, rtol=1e-9, atol=1e-12 * np.max(np.abs(x_lu)))
    o = kkt.order  # M is in the band order
    np.testing.assert_allclose(M @ x_band[o], rhs[o], atol=1e-9 * np.max(np.abs(rhs)))


def test_boundary_step_lands_on_the_fraction_to_the_boundary() -> None:
    """c is quadratic in the thrust: the step from its quadratic model meets
    c(z + alpha dz) = (1 - tau) c(z) exactly at the limiting node."""
    B = build_problem(OrbitParams(n_phases=4, nonlinear_check=False))
    nlp = B.nlp
    rng = np.random.default_rng(3)
    z = B.z_blend.copy()
    dz = np.zeros(nlp.n)
    dz[nlp.nX:] = rng.normal(size=nlp.nU)  # a thrust step far past the limit
    c, tau = nlp.ineq(z), 0.995
    alpha = _boundary_step(nlp, z, dz, c, tau)
    assert 0.0 < alpha < 1.0
    ratio = nlp.ineq(z + alpha * dz) / c
    assert np.min(ratio) == pytest.approx(1.0 - tau, abs=1e-10)
    assert np.all(ratio >= (1.0 - tau) * (1 - 1e-9))
