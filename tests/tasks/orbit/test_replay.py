"""The compiled replay right-hand sides (tasks/orbit/replay.py) against the numpy formulas
of tasks/orbit/dynamics.py; the threaded RK4 matrix build; the dense trajectory's kernel."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from tasks.orbit.dynamics import (
    MU_EARTH,
    ReferenceOrbit,
    frame_from_states,
    gravity_j2,
    j2_factor,
    linearised_rhs,
    nonlinear_rhs,
)
from tasks.orbit.replay import LINEARISED, NONLINEAR, eq4_rhs, j2_rhs, replay_eq4
from tasks.orbit.task import OrbitParams, _coast, _dense, build_problem
from tasks.orbit.transcription import (
    RK4Matrices,
    _distinct_elements,
    lagrange_basis,
    lagrange_values,
)

CIRC = ReferenceOrbit(7378.0e3, 0.0)
ECC = ReferenceOrbit(26570.0e3, 0.7)
NODES = np.array([-0.7745966692414834, 0.0, 0.7745966692414834])  # 3 Gauss points


def _states(rng: np.random.Generator, n: int) -> np.ndarray:
    """n replay blocks [r (m), v (m/s), theta (rad), m (kg)] of a 100-m formation."""
    return np.c_[rng.uniform(-150, 150, (n, 3)), rng.uniform(-0.2, 0.2, (n, 3)),
                 rng.uniform(-4, 4, n), rng.uniform(90, 100, n)]


@pytest.mark.parametrize("ref", [CIRC, ECC], ids=["circular", "eccentric"])
@pytest.mark.parametrize("in_anomaly", [False, True], ids=["time", "anomaly"])
def test_eq4_rhs_is_the_numpy_eq4_and_its_linearisation(ref: ReferenceOrbit,
                                                        in_anomaly: bool) -> None:
    """Both block kinds, with the element's Lagrange thrust, equal dynamics.nonlinear_rhs /
    linearised_rhs (thrust u/m) and dm/dt = -|u| / (Isp g0) to round-off."""
    rng = np.random.default_rng(5)
    Uk = rng.uniform(-2e-3, 2e-3, (3, 3))
    b0, hk, isp_g0 = 0.3, 0.8, 4000 * 9.80665
    for y8 in _states(rng, 20):
        t = float(rng.uniform(b0, b0 + hk))
        s = y8[6] if in_anomaly else t
        u = lagrange_basis(NODES, 2.0 * (s - b0) / hk - 1.0) @ Uk
        y = np.r_[y8, y8]
        got = eq4_rhs(t, y, np.array([NONLINEAR, LINEARISED]), NODES, Uk, b0, hk, in_anomaly,
                      ref.p, ref.e, ref.h, ref.mu, isp_g0)
        for b, rhs in ((0, nonlinear_rhs), (1, linearised_rhs)):
            want = rhs(ref, y8[:7], u / y8[7])
            blk = got[8 * b:8 * b + 8]
            scale = np.r_[np.full(3, 0.2), np.full(3, 1e-3), 1e-3]
            assert np.all(np.abs(blk[:7] - want) <= 1e-13 * scale), (b, blk[:7] - want)
            assert blk[7] == pytest.approx(-math.sqrt(u @ u) / isp_g0, rel=1e-14)


def test_j2_rhs_is_point_mass_plus_j2_with_the_lvlh_thrust() -> None:
    """Inertial replay: both spacecraft under dynamics.gravity_j2, the chaser's thrust
    rotated from the reference's LVLH axes of frame_from_states (x radial, z normal)."""
    rng = np.random.default_rng(7)
    mu, k = MU_EARTH, j2_factor()
    Uk = rng.uniform(-2e-3, 2e-3, (2, 3))
    nodes = np.array([-1.0, 1.0])
    for _ in range(20):
        rr = rng.normal(size=3)
        rr *= rng.uniform(7.0e6, 4.0e7) / np.linalg.norm(rr)
        vr = np.cross([0.1, 0.2, 1.0], rr)
        vr *= math.sqrt(mu / np.linalg.norm(rr)) / np.linalg.norm(vr)
        y = np.r_[rr, vr, rr + rng.uniform(-100, 100, 3), vr + rng.uniform(-0.1, 0.1, 3), 97.0]
        t = float(rng.uniform(10.0, 70.0))
        got = j2_rhs(t, y, nodes, Uk, 10.0, 60.0, mu, k, 4000 * 9.80665, np.ones(13))
        # in scaled units (the replay's z = y / scale): the same rates, divided by scale
        sc = rng.uniform(0.5, 2e3, 13)
        zd = j2_rhs(t, y / sc, nodes, Uk, 10.0, 60.0, mu, k, 4000 * 9.80665, sc)
        np.testing.assert_allclose(zd * sc, got, rtol=1e-13, atol=0.0)
        u = lagrange_basis(nodes, 2.0 * (t - 10.0) / 60.0 - 1.0) @ Uk
        R = frame_from_states(mu, k, y[:6])[1:10].reshape(3, 3)
        assert np.allclose(R.T @ R, np.eye(3), atol=1e-14)
        np.testing.assert_array_equal(got[:3], vr)
        np.testing.assert_array_equal(got[6:9], y[9:12])
        g_ref, g_ch = gravity_j2(mu, k, y[:3]), gravity_j2(mu, k, y[6:9])
        assert np.all(np.abs(got[3:6] - g_ref) <= 1e-15 * np.linalg.norm(g_ref))
        want = g_ch + R @ u / y[12]
        assert np.all(np.abs(got[9:12] - want) <= 1e-15 * np.linalg.norm(g_ch))
        assert got[12] == pytest.approx(-np.linalg.norm(u) / (4000 * 9.80665), rel=1e-14)


def test_coast_matches_a_numpy_eq4_integration() -> None:
    """Zero thrust through replay_eq4 (DOP853, Hairer's code, rtol 1e-12) against solve_ivp
    of dynamics.nonlinear_rhs at its tightest rtol (2.2e-14), after 1.5 eccentric periods
    (25 km from the chief): within 1e-6 m and 1e-9 m/s, and no farther than solve_ivp's own
    DOP853 at rtol 1e-12 lands from it (both errors are about 1e-6 m here)."""
    x = np.array([80.0, -30.0, 40.0, 0.01, -0.02, 0.005])
    T = 1.5 * ECC.period
    ours = _coast(ECC, x, T)

    def numpy_dop853(rtol: float) -> np.ndarray:
        with warnings.catch_warnings():  # (solve_ivp raises rtol to 2.2e-14, and says so)
            warnings.simplefilter("ignore", UserWarning)
            sol = solve_ivp(lambda t, y: nonlinear_rhs(ECC, y, np.zeros(3)), (0.0, T),
                            np.r_[x, 0.0], method="DOP853", rtol=rtol, atol=rtol * 80.0)
        return sol.y[:6, -1]

    tight, same = numpy_dop853(1e-14), numpy_dop853(1e-12)
    err = np.linalg.norm(ours[:3] - tight[:3])
    assert err < 1e-6
    assert np.linalg.norm(ours[3:] - tight[3:]) < 1e-9
    assert err <= np.linalg.norm(same[:3] - tight[:3])
    # and a block's mass is constant without thrust
    y = replay_eq4(np.r_[x, 0.0, 50.0], (NONLINEAR,), np.array([0.0, T]), np.array([T]),
                   np.array([0.0, T]), np.zeros(1), np.zeros((1, 1, 3)), False, ECC, 1.0,
                   rtol=1e-12, atol=1e-9)
    assert y[7] == 50.0


FIELDS = ("Phi", "Gamma", "C", "wsum", "L", "g", "cm", "h")
GRIDS = {"nonlinear": dict(model="nonlinear", ref_e=0.1, n_phases=32, n_elements=2,
                           rk4_steps=16),
         "ltv": dict(model="ltv", ref_e=0.7, ref_a_m=26570e3, n_phases=32, rk4_steps=20)}
ALIKE = {"cw": dict(model="cw", n_phases=32, rk4_steps=20),
         "nonlinear_circular": dict(model="nonlinear", n_phases=32, n_elements=2,
                                    rk4_steps=16)}


@pytest.mark.parametrize("name", list(GRIDS))
def test_threaded_rk4_matrix_build_has_the_same_bits(name: str) -> None:
    """RK4Matrices.build split over 2 and 3 threads: every array bit for bit the one-thread
    build's (eccentric grids: every element distinct, >= 512 element steps, so the split
    does happen)."""
    g = build_problem(OrbitParams(**GRIDS[name])).grid
    assert g.K * g.steps >= 512
    assert len(_distinct_elements(g.A_stage, g.hs)[0]) == g.K
    args = (g.A_stage, g.g_stage, g.cm_stage, g.hs, g.L_stage)
    one = RK4Matrices.build(*args)
    for n in (2, 3):
        many = RK4Matrices.build(*args, n_threads=n)
        for f in FIELDS:
            np.testing.assert_array_equal(getattr(many, f), getattr(one, f), err_msg=f)


@pytest.mark.parametrize("name", list(ALIKE))
def test_alike_elements_are_built_once_with_the_same_bits(name: str) -> None:
    """On a circular reference most elements have bit-identical stage data (the rest differ
    by round-off of the element bounds): each group is built once and shared, and every
    array has the bits of building all elements one by one."""
    g = build_problem(OrbitParams(**ALIKE[name])).grid
    first, inv = _distinct_elements(g.A_stage, g.hs)
    assert len(first) < g.K // 4
    for k in range(g.K):  # each element's group holds its exact stage data
        j = first[inv[k]]
        assert np.array_equal(g.A_stage[k], g.A_stage[j]) and g.hs[k] == g.hs[j]
    args = (g.A_stage, g.g_stage, g.cm_stage, g.hs, g.L_stage)
    shared = RK4Matrices.build(*args, n_threads=2)
    every = RK4Matrices._build_split(*args, 1)
    for f in FIELDS:
        np.testing.assert_array_equal(getattr(shared, f), getattr(every, f), err_msg=f)


@pytest.mark.parametrize("j2", [False, True], ids=["eq4", "j2"])
def test_dense_trajectory_is_the_kernels_element_map(j2: bool) -> None:
    """The dense RK4 trajectory of the nonlinear model, stepped one RK4 step at a time,
    ends the last element on the bits of the NLP's element map from its node (the
    propellant and the recorded series are the NLP's own trajectory)."""
    B = build_problem(OrbitParams(model="nonlinear", j2=j2, n_phases=4, rk4_steps=8))
    X, U = B.nlp.unpack(B.z_blend)
    _, x = _dense(B.grid, X, U)
    Xe, _ = B.nlp.integrator(np.ascontiguousarray(X), np.ascontiguousarray(U), False)
    np.testing.assert_array_equal(x[-1], Xe[-1])


@pytest.mark.parametrize("p", [1, 2, 3, 4])
def test_lagrange_values_have_the_bits_of_the_einsum_they_replace(p: int) -> None:
    """transcription.lagrange_values: the element polynomials at the RK4 stages, bit for bit
    np.einsum("sj,kjc->ksc") (the RK4 matrices' and the dense peak's former formula)."""
    rng = np.random.default_rng(p)
    Lb = rng.standard_normal((160, p))
    U = rng.standard_normal((64, p, 3)) * 1e-3
    np.testing.assert_array_equal(lagrange_values(Lb, U), np.einsum("sj,kjc->ksc", Lb, U))


@pytest.mark.parametrize("j2", [False, True])
def test_replay_is_as_accurate_as_solve_ivps_dop853(j2: bool, monkeypatch) -> None:
    """The paper's 0 -> 30 deg optimum on eq. 4 (and on J2) flown by replay's DOP853
    (Hairer's code) and by solve_ivp's at the same tolerances, against solve_ivp at a
    thousandth of them: ours within 1e-7 m and no farther than solve_ivp's lands (plus
    3e-8 m, the reference's own round-off in the J2 replay's inertial coordinates), far
    below the 1 cm the replay checks. J2 flies scaled states with one absolute tolerance;
    solve_ivp takes the tolerance per component: the same error test."""
    from tasks.orbit import replay, task

    p = OrbitParams(model="nonlinear", j2=j2)
    B = task.build_problem(p)
    U = B.nlp.unpack(task._solve(p, B).br.z)[1]
    ours = task._flown(p, B.setup, B.grid, U)

    def by_solve_ivp(tighter: float) -> object:
        def fly(rhs, y0, tb, b, w, U, head, tail, rtol, atol):  # noqa: ANN001, ANN202
            if rhs is replay.j2_rhs:  # undo the scaling: solve_ivp takes atol per component
                scale = tail[-1]
                tail = (*tail[:-1], np.ones(13))
                return replay.fly_solve_ivp(rhs, y0 * scale, tb, b, w, U, head, tail,
                                            rtol * tighter, atol * scale * tighter) / scale
            return replay.fly_solve_ivp(rhs, y0, tb, b, w, U, head, tail, rtol * tighter,
                                        atol * tighter)
        return fly

    flown = {}
    for tighter in (1.0, 1e-3):
        monkeypatch.setattr(replay, "_fly", by_solve_ivp(tighter))
        with warnings.catch_warnings():  # (solve_ivp raises rtol to 2.2e-14, and says so)
            warnings.simplefilter("ignore", UserWarning)
            flown[tighter] = task._flown(p, B.setup, B.grid, U)
    for a, same, tight in zip(ours, flown[1.0], flown[1e-3], strict=True):
        err = np.max(np.abs(a[:3] - tight[:3]))
        assert err < 1e-7
        assert err <= np.max(np.abs(same[:3] - tight[:3])) + 3e-8
        assert abs(a[-1] - tight[-1]) < 1e-9  # mass (kg; its atol is 1e-10 kg)


def test_a_replay_that_cannot_finish_raises(monkeypatch) -> None:
    """An element the integrator cannot finish (here: a step budget of 3) ends the replay
    with ReplayError naming the element, where the former code took the last state it had
    as the final one."""
    from tasks.orbit import replay

    monkeypatch.setattr(replay, "MAX_STEPS", 3)
    x = np.array([80.0, -30.0, 40.0, 0.01, -0.02, 0.005])
    with pytest.warns(UserWarning), pytest.raises(replay.ReplayError,
                                                  match=r"element 0 of 1 .*MAX_STEPS"):
        _coast(ECC, x, ECC.period)
