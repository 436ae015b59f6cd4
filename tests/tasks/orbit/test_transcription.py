"""Multiple shooting: exact sensitivities, segment modes, quadrature, mass flow."""

from __future__ import annotations

import numpy as np
import pytest

from tasks.orbit.barrier import eq_jac_csr, ineq_jac_csr
from tasks.orbit.dynamics import G0, ReferenceOrbit, cw_bounded_centred_state
from tasks.orbit.transcription import ElementIntegrator, Grid, LinearModel, ShootingNLP
from tests.numerics import central_jacobian

CIRC = ReferenceOrbit(7378.0e3, 0.0)
ECC = ReferenceOrbit(26570.0e3, 0.7)


def _nlp(kind: str, mode: str = "vectorized", gradient: str = "exact", n_jobs: int = 1,
         p: int = 3, basis: str = "lagrange_gauss") -> ShootingNLP:
    ref = CIRC if kind == "cw" else ECC
    sf = ref.period if kind == "cw" else 2 * np.pi
    g = Grid(LinearModel(kind, ref), 0.0, sf, 3, 2, p, 3, 4000 * G0, basis=basis)
    vel = ref.n if kind == "cw" else 1.0
    xs = np.array([100, 100, 100, 100 * vel, 100 * vel, 100 * vel, 100.0])
    integ = ElementIntegrator(g, mode=mode, n_jobs=n_jobs, gradient=gradient,
                              fd_dX=1e-6 * xs, fd_dU=1e-9)
    x0 = np.r_[cw_bounded_centred_state(CIRC.n, 100.0, 0.0) / np.r_[1, 1, 1, [vel] * 3]
               * np.r_[1, 1, 1, [CIRC.n] * 3] if kind == "cw" else np.zeros(6), 100.0]
    return ShootingNLP(g, integ, x0, np.ones(6), 2e-3, xs, state_var_scale=10.0)


def _point(nlp: ShootingNLP, seed: int = 1) -> np.ndarray:
    rng = np.random.default_rng(seed)
    z = 0.01 * rng.standard_normal(nlp.n)
    z[nlp.nX:] = 0.2 * rng.standard_normal(nlp.nU)
    z[6:nlp.nX:7] = 1.0 / nlp.state_var_scale  # mass ~ 100 kg
    return z


@pytest.mark.parametrize("mode", ["vectorized", "rk4_matrices"])
@pytest.mark.parametrize("kind", ["cw", "ltv"])
def test_exact_jacobian_matches_central_differences(kind: str, mode: str) -> None:
    nlp = _nlp(kind, mode=mode)
    z = _point(nlp)
    Je = nlp.eq_jac(z)
    Jf = central_jacobian(nlp.eq, z)
    assert np.max(np.abs(Je - Jf)) < 1e-6 * np.max(np.abs(Je))


@pytest.mark.parametrize("kind", ["cw", "ltv"])
def test_fd_gradient_option_agrees_with_exact(kind: str) -> None:
    z = _point(_nlp(kind))
    Je = _nlp(kind).eq_jac(z)
    Jf = _nlp(kind, gradient="fd").eq_jac(z)
    assert np.max(np.abs(Je - Jf)) < 1e-5 * np.max(np.abs(Je))


@pytest.mark.parametrize("kind", ["cw", "ltv"])
@pytest.mark.parametrize("mode,n_jobs", [("sequential", 1), ("threads", 2), ("processes", 2),
                                         ("rk4_matrices", 1)])
def test_segment_modes_give_the_same_map(mode: str, n_jobs: int, kind: str) -> None:
    ref = _nlp(kind)
    z = _point(ref)
    other = _nlp(kind, mode=mode, n_jobs=n_jobs)
    if mode == "processes":
        other.integrator.prefer = "processes"
        other.integrator.__post_init__()
    np.testing.assert_allclose(other.eq(z), ref.eq(z), rtol=1e-13, atol=1e-13)
    np.testing.assert_allclose(other.eq_jac(z), ref.eq_jac(z), rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("kind", ["cw", "ltv"])
def test_sparse_jacobians_and_kkt_order(kind: str) -> None:
    nlp = _nlp(kind, mode="rk4_matrices")
    z = _point(nlp)
    np.testing.assert_array_equal(eq_jac_csr(nlp, z).toarray(), nlp.eq_jac(z))
    np.testing.assert_array_equal(ineq_jac_csr(nlp, z).toarray(), nlp.ineq_jac(z))
    w = np.linspace(-1.0, 2.0, nlp.n_ineq)
    np.testing.assert_array_equal(nlp.ineq_hess_diag(z, w), np.diag(nlp.ineq_hess(z, w)))
    order = nlp.kkt_order  # a permutation of [z; lam]
    np.testing.assert_array_equal(np.sort(order), np.arange(nlp.n + nlp.n_eq))


def test_gauss_quadrature_of_cost_is_exact_for_cw() -> None:
    """Eq. 21 on the p Gauss nodes integrates |u|^2 (degree 2p-2) exactly."""
    nlp = _nlp("cw", p=4)
    z = _point(nlp, seed=3)
    _, U = nlp.unpack(z)
    g = nlp.grid
    J_fine = 0.0
    xg, wg = np.polynomial.legendre.leggauss(20)
    from tasks.orbit.transcription import lagrange_basis
    Lb = lagrange_basis(g.sig, xg)
    for k in range(g.K):
        u = Lb @ U[k]
        J_fine += 0.5 * g.h_el[k] * np.sum(wg * np.sum(u * u, axis=1))
    assert nlp.J_of(z) == pytest.approx(J_fine, rel=1e-12)


@pytest.mark.parametrize("kind", ["cw", "ltv"])
def test_piecewise_linear_cost_is_the_integral_of_the_flown_control(kind: str) -> None:
    """Linear thrust between the element ends; J = int |u|^2 dt (exact on CW, 5-point
    Gauss in true anomaly on LTV) and the Hessian diag + blocks is F's Hessian."""
    from tasks.orbit.barrier import cost_hessian_sparse
    from tasks.orbit.transcription import lagrange_basis

    nlp = _nlp(kind, p=2, basis="piecewise_linear")
    z = _point(nlp, seed=4)
    _, U = nlp.unpack(z)
    g = nlp.grid
    xg, wg = np.polynomial.legendre.leggauss(40)
    Lb = lagrange_basis(g.sig, xg)
    np.testing.assert_allclose(Lb @ np.array([[1.0], [3.0]]), 2.0 + xg[:, None])  # linear
    J_fine = 0.0
    for k in range(g.K):
        u = Lb @ U[k]
        s_q = g.bounds[k] + 0.5 * (xg + 1.0) * g.h_el[k]
        J_fine += 0.5 * g.h_el[k] * np.sum(wg * g.model.dtds(s_q) * np.sum(u * u, axis=1))
    assert nlp.J_of(z) == pytest.approx(J_fine, rel=1e-12 if kind == "cw" else 1e-5)
    H = cost_hessian_sparse(nlp).toarray()
    F0, gr = nlp.cost(z)
    assert pytest.approx(0.5 * z @ H @ z, rel=1e-12) == F0
    np.testing.assert_allclose(gr, H @ z, rtol=1e-12, atol=1e-14)


def test_mass_flow_matches_thrust_integral() -> None:
    """m0 - m(tf) over one element equals int |u| dt / (Isp g0) (eq. 15)."""
    nlp = _nlp("cw", p=1)  # constant thrust per element
    z = _point(nlp, seed=5)
    X, U = nlp.unpack(z)
    Xe, _ = nlp.integrator(X, U, sens=False)
    dm = X[:, 6] - Xe[:, 6]
    expected = np.linalg.norm(U[:, 0], axis=1) * nlp.grid.h_el / (4000 * G0)
    np.testing.assert_allclose(dm, expected, rtol=1e-8)  # cancellation in 100 kg - m
