"""model: nonlinear with j2 (issue 15 item 1, optional part): J2 gravity, the J2 reference
orbit in the inertial frame, the compiled J2 kernel in its LVLH frame, and the whole solve
checked by an inertial replay of both spacecraft."""

from __future__ import annotations

import math

import numpy as np
import pytest

from tasks.orbit.dynamics import (
    G0,
    J2_EARTH,
    MU_EARTH,
    R_EARTH,
    J2Reference,
    ReferenceOrbit,
    cw_relative_orbit_state,
    gravity_j2,
    gravity_j2_gradient,
    j2_accel,
    j2_factor,
    j2_gradient,
)
from tasks.orbit.kernels import rk4_j2_elements, rk4_nonlinear_elements
from tasks.orbit.task import OrbitParams, _replay_j2, _solve, build_problem, run
from tasks.orbit.transcription import ElementIntegrator, Grid, LinearModel, ShootingNLP
from tasks.params import ParamError
from tests.tasks.orbit.kernel_fd import assert_sensitivities_match_central_differences

K_J2 = j2_factor()


def _potential_j2(r: np.ndarray) -> float:
    """J2 part of the gravity potential (m^2/s^2): -mu J2 R_E^2 (3 z^2/r^2 - 1) / (2 r^3)."""
    rn = float(np.linalg.norm(r))
    return -MU_EARTH * J2_EARTH * R_EARTH**2 * (3.0 * r[2] ** 2 / rn**2 - 1.0) / (2 * rn**3)


POINTS = [np.array([7.0e6, 1.0e6, 2.5e6]), np.array([-3.0e6, 5.5e6, -4.0e6]),
          np.array([1.0e6, -2.0e6, 2.6e7])]


@pytest.mark.parametrize("r", POINTS)
def test_j2_acceleration_is_the_gradient_of_its_potential(r: np.ndarray) -> None:
    h = 1.0  # m: truncation ~ h^2 / r^2 ~ 1e-14 relative
    fd = np.array([(_potential_j2(r + h * e) - _potential_j2(r - h * e)) / (2 * h)
                   for e in np.eye(3)])
    a = j2_accel(K_J2, r)
    assert np.allclose(a, fd, rtol=1e-7, atol=1e-9 * np.max(np.abs(a)))
    # and the point-mass part of gravity_j2 is -mu r / |r|^3
    pm = gravity_j2(MU_EARTH, K_J2, r) - a
    np.testing.assert_allclose(pm, -MU_EARTH * r / np.linalg.norm(r) ** 3, rtol=1e-14)


@pytest.mark.parametrize("r", POINTS)
def test_j2_gradients_match_finite_differences(r: np.ndarray) -> None:
    h = 10.0  # m
    cases = ((j2_gradient(K_J2, r), lambda x: j2_accel(K_J2, x)),
             (gravity_j2_gradient(MU_EARTH, K_J2, r), lambda x: gravity_j2(MU_EARTH, K_J2, x)))
    for G, f in cases:
        fd = np.stack([(f(r + h * e) - f(r - h * e)) / (2 * h) for e in np.eye(3)], axis=1)
        assert np.max(np.abs(G - fd)) < 1e-7 * np.max(np.abs(G))
        np.testing.assert_allclose(G, G.T, rtol=0, atol=1e-15 * np.max(np.abs(G)))


def _raan(Y: np.ndarray) -> np.ndarray:
    h = np.cross(Y[..., :3], Y[..., 3:])
    return np.unwrap(np.arctan2(h[..., 0], -h[..., 1]))


@pytest.mark.parametrize("a,e,incl", [(7378e3, 0.0, 51.6), (7378e3, 0.01, 98.0),
                                      (26570e3, 0.7, 30.0)])
def test_reference_nodes_regress_at_the_j2_rate(a: float, e: float, incl: float) -> None:
    """Over five periods the node moves at dOmega/dt = -3/2 n J2 (R_E/p)^2 cos i (secular
    rate; osculating initial elements: agreement to O(J2) ~ 0.1 %, asked 1 %). Measured
    apocentre to apocentre, five periods apart (the short-period terms, strongest near
    pericentre, cancel between the two)."""
    ref = ReferenceOrbit(a, e)
    jr = J2Reference(ref, math.radians(incl))
    t = np.linspace(0.5 * ref.period, 5.5 * ref.period, 501)
    om = _raan(jr.states(t))
    slope = (om[-1] - om[0]) / (t[-1] - t[0])
    rate = -1.5 * ref.n * J2_EARTH * (R_EARTH / ref.p) ** 2 * math.cos(math.radians(incl))
    assert slope == pytest.approx(rate, rel=0.01)
    # without J2 the orbit stays Keplerian: a fixed node and the Kepler radius
    kep = J2Reference(ref, math.radians(incl), j2=0.0)
    Y = kep.states(t)
    assert np.max(np.abs(_raan(Y))) < 1e-12
    r = np.linalg.norm(Y[:, :3], axis=1)
    np.testing.assert_allclose(r, ref.radius(ref.theta_of(t)), rtol=1e-11)


@pytest.mark.parametrize("e", [0.0, 0.7])
def test_frame_rates_are_the_derivatives_of_the_frame(e: float) -> None:
    """The LVLH frame's w and w_dot (closed forms from r, v, a_J2 and its rate) against
    central differences in time of the integrated frame: dR/dt = R [w]x (LVLH components)
    and dw/dt = w_dot; w_x (J2's normal acceleration) is resolved, not only w_z."""
    ref = ReferenceOrbit(7378e3 if e == 0.0 else 26570e3, e)
    jr = J2Reference(ref, math.radians(63.4), math.radians(20.0))
    t = np.linspace(0.05, 0.95, 7) * ref.period
    dt = 1e-3 * ref.period / (2 * np.pi)  # 1e-3 rad of mean anomaly
    fm, f0, fp = (jr.frame_data(t + s * dt) for s in (-1.0, 0.0, 1.0))
    R = f0[:, 1:10].reshape(-1, 3, 3)
    dR = (fp[:, 1:10] - fm[:, 1:10]).reshape(-1, 3, 3) / (2 * dt)
    wx, wy, wz = f0[:, 16], f0[:, 17], f0[:, 18]
    Om = np.zeros((len(t), 3, 3))
    Om[:, 0, 1], Om[:, 0, 2], Om[:, 1, 2] = -wz, wy, -wx
    Om[:, 1, 0], Om[:, 2, 0], Om[:, 2, 1] = wz, -wy, wx
    Om_fd = np.einsum("kji,kjl->kil", R, dR)  # R^T dR/dt
    assert np.max(np.abs(Om_fd - Om)) < 1e-5 * np.max(np.abs(wz))
    assert np.max(np.abs(Om_fd[:, 2, 1] - wx)) < 1e-3 * np.max(np.abs(wx))
    dw = (fp[:, 16:19] - fm[:, 16:19]) / (2 * dt)
    assert np.max(np.abs(dw[:, 0] - f0[:, 19])) < 1e-4 * np.max(np.abs(f0[:, 19]))
    assert np.max(np.abs(dw[:, 2] - f0[:, 21])) < 1e-5 * np.max(np.abs(f0[:, 21]))


def _grid(e: float, j2: float = J2_EARTH, steps: int = 7, n_phases: int = 3) -> Grid:
    ref = ReferenceOrbit(7378e3 if e == 0.0 else 26570e3, e)
    jr = J2Reference(ref, math.radians(63.4), math.radians(20.0), j2=j2)
    return Grid(LinearModel("nonlinear", ref, jr), 0.0, 0.8 * ref.period, n_phases, 2, 2,
                steps, 3000 * G0, basis="piecewise_linear")


def _states(g: Grid, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """Random 100 m states, 80-120 kg, ~2 mN thrusts; element 1 coasts."""
    rng = np.random.default_rng(seed)
    n = g.model.ref.n
    X = np.empty((g.K, 7))
    for k in range(g.K):
        X[k, :6] = cw_relative_orbit_state(n, 100.0, rng.uniform(0, 2 * np.pi))
        X[k, :6] += 10.0 * rng.standard_normal(6) * np.r_[1, 1, 1, n, n, n]
    X[:, 6] = rng.uniform(80.0, 120.0, g.K)
    U = 2e-3 * rng.standard_normal((g.K, g.p, 3))
    U[1] = 0.0
    return X, U


def _j2(g: Grid, X: np.ndarray, U: np.ndarray, sens: bool = True,
        idx: np.ndarray | None = None, k: float | None = None) -> tuple[np.ndarray, np.ndarray]:
    Xe = np.full((g.K, 7), np.nan)
    Se = np.full((g.K, 7, 7 + 3 * g.p), np.nan)
    idx = np.arange(g.K) if idx is None else idx
    rk4_j2_elements(np.ascontiguousarray(idx, dtype=np.int64), X, U, g.frame_stage,
                    g.cm_stage, g.hs, g.L_stage, g.model.ref.mu,
                    g.model.j2ref.k if k is None else k, sens, Xe, Se)
    return Xe, Se


@pytest.mark.parametrize("e", [0.0, 0.7])
def test_j2_kernel_jacobian_matches_central_differences(e: float) -> None:
    """d X_end / d[X0, U] of the J2 kernel is the derivative of its own end state (the J2
    gravity gradient and the frame's out-of-plane rotation included)."""
    g = _grid(e)
    assert np.max(np.abs(g.frame_stage[..., 16])) > 1e-8  # w_x != 0: J2 tilts the frame
    X, U = _states(g, 7)
    assert_sensitivities_match_central_differences(
        lambda X, U, sens: _j2(g, X, U, sens), X, U, g.model.ref.n, [0, 2, 4])


@pytest.mark.parametrize("e", [0.0, 0.7])
def test_j2_kernel_without_j2_is_the_eq4_kernel(e: float) -> None:
    """J2 = 0: the frame built from the integrated Keplerian reference and the J2 kernel
    give the eq. 4 kernel's map (closed-form reference) to ~1e-12 (measured 1e-13 / 4e-13)."""
    g = _grid(e, j2=0.0)
    assert np.all(g.frame_stage[..., [16, 17, 19, 20]] == 0.0)
    X, U = _states(g, 5)
    Xj, Sj = _j2(g, X, U)
    Xe = np.empty_like(Xj)
    Se = np.empty_like(Sj)
    rk4_nonlinear_elements(np.arange(g.K), X, U, g.ref_stage, g.cm_stage, g.hs, g.L_stage,
                           g.model.ref.mu, True, Xe, Se)
    assert np.max(np.abs(Xj - Xe) / np.max(np.abs(Xe), axis=0)) < 2e-12
    assert np.max(np.abs(Sj - Se)) < 2e-12 * np.max(np.abs(Se))
    # with J2 the map differs (J2 ~1e-3 of the differential gravity)
    gj = _grid(e)
    assert np.max(np.abs(_j2(gj, X, U)[0][:, :3] - Xe[:, :3])) > 1e-4


def test_j2_kernel_bits_do_not_depend_on_the_chunk() -> None:
    g = _grid(0.7)
    X, U = _states(g, 11)
    Xa, Sa = _j2(g, X, U)
    Xb, Sb = np.full_like(Xa, np.nan), np.full_like(Sa, np.nan)
    for idx in ([4, 0], [5], [2, 3, 1]):
        Xc, Sc = _j2(g, X, U, idx=np.array(idx))
        Xb[idx], Sb[idx] = Xc[idx], Sc[idx]
    assert np.array_equal(Xa, Xb) and np.array_equal(Sa, Sb)


@pytest.mark.parametrize("mode,n_jobs", [("sequential", 1), ("threads", 2), ("processes", 2),
                                         ("auto", 2)])
def test_j2_segment_modes_are_bit_identical(mode: str, n_jobs: int) -> None:
    g = _grid(0.0, steps=10)
    ref = g.model.ref
    xs = np.array([100, 100, 100, 100 * ref.n, 100 * ref.n, 100 * ref.n, 100.0])
    x0 = np.r_[cw_relative_orbit_state(ref.n, 100.0, 0.3), 100.0]
    nlps = []
    for m, nj in (("vectorized", 1), (mode, n_jobs)):
        integ = ElementIntegrator(g, mode=m, n_jobs=nj, prefer="processes")
        if integ._procs is not None:
            integ._procs.wait_started(60.0)
        nlps.append(ShootingNLP(g, integ, x0, np.ones(6), 2e-3, xs, state_var_scale=10.0))
    base, other = nlps
    rng = np.random.default_rng(3)
    for _ in range(2):
        z = 0.01 * rng.standard_normal(base.n)
        z[base.nX:] = 0.3 * rng.standard_normal(base.nU)
        z[6:base.nX:7] = 1.0 / base.state_var_scale
        assert np.array_equal(other.eq(z), base.eq(z))
        assert np.array_equal(other.eq_jac_values(z), base.eq_jac_values(z))
    if mode == "processes":
        assert other.integrator.mode_used == "processes" and other.integrator._procs.sent >= 2


def test_j2_transfer_hits_the_target_on_the_inertial_replay() -> None:
    """100 m orbit, 0 -> 30 deg, j2: the optimum flown with both spacecraft integrated in
    the inertial frame (independent of the kernel's rotating-frame algebra) misses the
    target by <= 1 cm; the j2 = false optimum flown there misses by metres; J changes
    (prediction: by ~1e-4 to 1e-3 of J, J2's share of the differential gravity)."""
    p0, p1 = OrbitParams(model="nonlinear"), OrbitParams(model="nonlinear", j2=True)
    r1 = run(p1)
    assert r1.status == "ok", r1.message
    assert r1.scalars["nonlinear_miss_m"] <= 0.01
    B0 = build_problem(p0)
    U0 = B0.nlp.unpack(_solve(p0, B0).br.z)[1]
    B1 = build_problem(p1)
    flown = _replay_j2(p1, B1.setup, B1.grid, U0)
    assert np.linalg.norm(flown[:3] - B1.x_final[:3]) > 1.0  # J2 matters at 1 cm
    J0 = B0.nlp.J_of(_solve(p0, B0).br.z)
    rel = r1.scalars["J_N2s"] / J0 - 1.0
    assert 1e-5 < abs(rel) < 1e-2


def test_j2_needs_the_nonlinear_model() -> None:
    with pytest.raises(ParamError, match="j2"):
        OrbitParams.from_mapping({"model": "cw", "j2": True})
    with pytest.raises(ParamError, match="ref_incl_deg"):
        OrbitParams.from_mapping({"model": "nonlinear", "ref_incl_deg": 98.0})
    OrbitParams.from_mapping({"model": "nonlinear", "j2": True, "ref_incl_deg": 98.0})
