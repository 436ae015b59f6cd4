"""Relative dynamics: closed form, RK4 order, bounded orbits, LTV periodicity, eq. 4."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.linalg import expm

from tasks.orbit.dynamics import (
    G0,
    LTVTransitions,
    ReferenceOrbit,
    cw_bounded_centred_state,
    cw_closed_form,
    cw_drift_rate,
    cw_matrix,
    linearised_rhs,
    ltv_matrix,
    ltv_periodic_state,
    ltv_stm,
    ltv_stm_at,
    nonlinear_rhs,
)
from tasks.orbit.transcription import Grid, LinearModel, rk4_elements

CIRC = ReferenceOrbit(7378.0e3, 0.0)
ECC = ReferenceOrbit(26570.0e3, 0.7)
X0 = np.array([30.0, -20.0, 15.0, 0.01, -0.05, 0.02])


def _rk4_coast(x0: np.ndarray, T: float, steps: int) -> np.ndarray:
    """Free CW motion by the transcription's RK4 (one element, zero thrust)."""
    g = Grid(LinearModel("cw", CIRC), 0.0, T, 1, 1, 1, steps, 4000 * G0)
    X, _ = rk4_elements(np.r_[x0, 100.0][None], np.zeros((1, 1, 3)), g.A_stage, g.g_stage,
                        g.cm_stage, g.hs, g.L_stage, sens=False)
    return X[0, :6]


def test_closed_form_is_the_matrix_exponential() -> None:
    n = CIRC.n
    t = np.array([0.0, 100.0, 1234.5, CIRC.period, 3.3 * CIRC.period])
    ref = np.stack([expm(cw_matrix(n) * ti) @ X0 for ti in t])
    np.testing.assert_allclose(cw_closed_form(X0, n, t), ref, rtol=1e-9, atol=1e-9)


def test_rk4_matches_closed_form_with_fourth_order() -> None:
    T = CIRC.period
    exact = cw_closed_form(X0, CIRC.n, T)[0]
    errs = [np.max(np.abs(_rk4_coast(X0, T, s) - exact)) for s in (16, 32, 64, 128)]
    orders = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    assert errs[-1] < 1e-5 * np.max(np.abs(X0[:3]))
    assert np.all(np.abs(orders - 4.0) < 0.15), orders


def test_bounded_centred_orbit_stays_bounded_10_periods() -> None:
    n, rho = CIRC.n, 100.0
    x0 = cw_bounded_centred_state(n, rho, np.radians(30.0))
    assert cw_drift_rate(x0, n) == pytest.approx(0.0, abs=1e-15)  # eq. 7
    assert 2 * x0[3] - n * x0[1] == pytest.approx(0.0, abs=1e-15)  # eq. 8
    t = np.linspace(0.0, 10 * CIRC.period, 20001)
    X = cw_closed_form(x0, n, t)
    assert np.max(np.abs(X[:, 0])) == pytest.approx(rho, rel=1e-9)
    assert np.max(np.abs(X[:, 1])) == pytest.approx(2 * rho, rel=1e-6)
    assert np.abs(X[:, 1].mean()) < 1e-6 * rho  # centred (eq. 8)
    # the transcription's RK4 agrees and does not drift over 10 periods either
    Xr = _rk4_coast(x0, 10 * CIRC.period, 4000)
    np.testing.assert_allclose(Xr, X[-1], atol=1e-6 * rho)
    # control experiment: breaking eq. 7 by 1 mm/s drifts by ~ 3 * 1e-3 * 10 T
    x_bad = x0 + np.array([0, 0, 0, 0, 1e-3, 0])
    yb = cw_closed_form(x_bad, n, 10 * CIRC.period)[0, 1]
    assert abs(yb) > 100.0


def test_ltv_with_zero_eccentricity_is_cw_in_theta() -> None:
    n = CIRC.n
    A = ltv_matrix(0.0, 0.7)
    # X_theta = D X_t, D = diag(1, 1/n) (eq. 9 with theta = n t): A_theta = D A_t D^-1 / n
    D = np.diag([1, 1, 1, 1 / n, 1 / n, 1 / n])
    np.testing.assert_allclose(A, D @ cw_matrix(n) @ np.linalg.inv(D) / n, atol=1e-12)


def test_ltv_periodic_orbit_eq13_is_periodic_and_bounded() -> None:
    e = ECC.e
    x0 = ltv_periodic_state(e, 100.0, np.radians(30.0))
    M = ltv_stm(e, 0.0, 2 * np.pi)
    np.testing.assert_allclose(M @ x0, x0, atol=1e-8 * 100)  # eq. 13 (and z periodic)
    X = x0.copy()
    for _ in range(10):
        X = M @ X
    np.testing.assert_allclose(X, x0, atol=1e-7 * 100)
    # symmetric (x'(0) = 0) and bounded: y' at pericentre follows from x(0)
    assert x0[3] == 0.0
    assert x0[4] == pytest.approx(-(2 + e) / (1 + e) * 100.0, rel=1e-8)


@pytest.mark.parametrize("e,revs", [(0.1, 1.0), (0.7, 1.0), (0.7, 2.0), (0.9, 0.5)])
def test_kept_ltv_transitions_have_the_bits_of_one_run_per_request(e: float,
                                                                  revs: float) -> None:
    """A case asks for the transition matrices on its grid and on U*'s quadrature points
    over the same interval: one kept DOP853 run answers both with ltv_stm_at's bits."""
    end = 2.0 * np.pi * revs
    grid, quad = np.linspace(0.0, end, 17), np.linspace(0.0, end, int(2000 * revs) + 1)
    T = LTVTransitions(e)
    for th in (grid, quad, grid):
        a, b = T(th), ltv_stm_at(e, th)
        np.testing.assert_array_equal(a, b)
        assert a.strides == b.strides  # laid out alike: later products round alike
    assert len(T._runs) == 1
    np.testing.assert_array_equal(T(grid[:9]), ltv_stm_at(e, grid[:9]))  # another interval
    assert len(T._runs) == 2
    np.testing.assert_allclose(T(grid)[-1], ltv_stm(e, 0.0, end), rtol=0, atol=1e-9)


def test_kepler_time_true_anomaly_round_trip() -> None:
    th = np.linspace(-3.0, 15.0, 37)
    np.testing.assert_allclose(ECC.theta_of(ECC.time_of(th)), th, atol=1e-12)
    assert ECC.time_of(2 * np.pi) == pytest.approx(ECC.period, rel=1e-14)


@pytest.mark.parametrize("ref", [CIRC, ECC], ids=["circular", "eccentric"])
def test_nonlinear_error_is_second_order_in_size(ref: ReferenceOrbit) -> None:
    """Eq. 4 vs its linearisation: the one-period gap scales with the square of the size."""
    gaps = []
    for rho in (100.0, 200.0):
        x0 = cw_bounded_centred_state(ref.n, rho, 0.4)
        if ref.e > 0:
            xe = ltv_periodic_state(ref.e, rho, 0.4)
            x0 = np.r_[xe[:3], xe[3:] * ref.theta_dot(0.0)]
        y0 = np.r_[x0, 0.0]
        out = []
        for rhs in (nonlinear_rhs, linearised_rhs):
            sol = solve_ivp(lambda t, y, rhs=rhs: rhs(ref, y, np.zeros(3)), (0, ref.period),
                            y0, method="DOP853", rtol=1e-12, atol=1e-10)
            out.append(sol.y[:3, -1])
        gaps.append(np.linalg.norm(out[0] - out[1]))
    assert 3.6 < gaps[1] / gaps[0] < 4.4
    assert gaps[0] < 1e-2 * 100.0


def test_batched_nonlinear_rhs_and_its_jacobians() -> None:
    """Eq. 4 batched: same as nonlinear_rhs (constant mass), Jacobians by central differences."""
    from tasks.orbit.dynamics import (
        G0,
        nonlinear_rhs,
        nonlinear_rhs_batch,
        reference_at,
    )

    ref = ReferenceOrbit(26570.0e3, 0.7)
    rng = np.random.default_rng(7)
    k = 5
    t = rng.uniform(0.0, ref.period, k)
    X = np.c_[100 * rng.standard_normal((k, 3)), 0.1 * rng.standard_normal((k, 3)),
              rng.uniform(90, 100, k)]
    u = 2e-3 * rng.standard_normal((k, 3))
    r0, thd, thdd = reference_at(ref, t)
    cm = 1.0 / (4000 * G0)
    f, Jx, Ju = nonlinear_rhs_batch(ref.mu, X, u, r0, thd, thdd, cm, jac=True)
    th = ref.theta_of(t)
    for i in range(k):
        g = nonlinear_rhs(ref, np.r_[X[i, :6], th[i]], u[i] / X[i, 6])
        np.testing.assert_allclose(f[i, :6], g[:6], rtol=1e-12, atol=1e-15)
    assert np.allclose(f[:, 6], -cm * np.linalg.norm(u, axis=1))
    for j in range(7):
        d = np.zeros(7)
        d[j] = 1e-3 * (1.0 if j != 6 else 10.0)
        fp = nonlinear_rhs_batch(ref.mu, X + d, u, r0, thd, thdd, cm)[0]
        fm = nonlinear_rhs_batch(ref.mu, X - d, u, r0, thd, thdd, cm)[0]
        np.testing.assert_allclose(Jx[:, :, j], (fp - fm) / (2 * d[j]), rtol=1e-6,
                                   atol=1e-12)
    for j in range(3):
        d = np.zeros(3)
        d[j] = 1e-7
        fp = nonlinear_rhs_batch(ref.mu, X, u + d, r0, thd, thdd, cm)[0]
        fm = nonlinear_rhs_batch(ref.mu, X, u - d, r0, thd, thdd, cm)[0]
        np.testing.assert_allclose(Ju[:, :, j], (fp - fm) / 2e-7, rtol=1e-6, atol=1e-12)
