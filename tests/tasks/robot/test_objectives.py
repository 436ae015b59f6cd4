"""Objectives, constraints, reach, trajectory and HIC of the 4R design problem."""

import numpy as np
import pytest

from tasks.robot import hic as hicm
from tasks.robot.kinematics import forward
from tasks.robot.objectives import evaluate
from tasks.robot.params import RobotParams
from tasks.robot.reach import max_reach
from tasks.robot.trajectory import joint_travel, min_time, peak_factors, profile

P0 = RobotParams()
M0 = P0.model()
X0 = P0.x_init()
X_PAPER = np.r_[0.500, 0.100, 0.220, 0.227, 0.71e-4, 0.24e-4, 0.14e-4, 8.42e-4]


def _fd(x: np.ndarray, m, h_rel: float = 1e-6) -> tuple[np.ndarray, np.ndarray]:
    df, dg = np.zeros((7, 8)), np.zeros((4, 8))
    for j in range(8):
        h = h_rel * x[j]
        xp, xm = x.copy(), x.copy()
        xp[j] += h
        xm[j] -= h
        ep, em = evaluate(xp, m, grad=False), evaluate(xm, m, grad=False)
        df[:, j] = (ep.f - em.f) / (2 * h)
        dg[:, j] = (ep.g - em.g) / (2 * h)
    return df, dg


@pytest.mark.parametrize("x", [X0, X_PAPER,
                               np.r_[0.3, 0.25, 0.15, 0.18, 8e-4, 3e-4, 2e-4, 1e-4]])
def test_gradients_match_finite_differences(x: np.ndarray) -> None:
    e = evaluate(x, M0)
    df, dg = _fd(x, M0)
    for i in range(7):
        scale = np.abs(df[i]).max()
        assert np.allclose(e.df[i], df[i], rtol=1e-5, atol=1e-6 * scale), f"f{i + 1}"
    for i in range(4):
        scale = np.abs(dg[i]).max()
        assert np.allclose(e.dg[i], dg[i], rtol=1e-5, atol=1e-6 * scale), f"g{i}"


def test_mass_closed_form() -> None:
    e = evaluate(X0, M0, grad=False)
    links = 2700.0 * np.sum(X0[:4] * X0[4:])
    assert e.info["mass_links"] == pytest.approx(links, rel=1e-14)
    assert e.info["mass"] == pytest.approx(links + 4.2 + 0.4, rel=1e-14)


def test_reach_straight_and_envelope_gradient() -> None:
    L = X0[:4]
    free = np.radians([-90, -150, -150, -150.0]), np.radians([90, 150, 150, 150.0])
    r, dR, _ = max_reach(L, *free)
    assert r == pytest.approx(L.sum(), rel=1e-10)
    assert np.allclose(dR, 1.0, atol=1e-8)  # stretched arm: every link adds its length
    r, dR, _ = max_reach(L, M0.q_min, M0.q_max)
    assert r < L.sum()
    h = 1e-6
    fd = [(max_reach(L + h * np.eye(4)[i], M0.q_min, M0.q_max)[0]
           - max_reach(L - h * np.eye(4)[i], M0.q_min, M0.q_max)[0]) / (2 * h)
          for i in range(4)]
    assert np.allclose(dR, fd, rtol=1e-6)
    # no posture in a fine grid of the joint box reaches further
    g = [np.linspace(a, b, 15) for a, b in zip(M0.q_min[1:], M0.q_max[1:], strict=True)]
    Q = np.stack(np.meshgrid(*g, indexing="ij"), -1).reshape(-1, 3)
    Q = np.c_[np.zeros(len(Q)), Q]
    assert np.linalg.norm(forward(Q, L).tip, axis=1).max() <= r * (1 + 1e-12)


def test_polynomial_peaks_and_min_time() -> None:
    cv, ca, cj = peak_factors(5)
    assert (cv, ca, cj) == pytest.approx((1.875, 10 / np.sqrt(3), 60.0), rel=1e-6)
    assert peak_factors(3)[:2] == pytest.approx((1.5, 6.0), rel=1e-6)
    dq = np.array([0.8, -1.3, 0.2, 0.5])
    w, a, j = np.full(4, 2.0), np.full(4, 4.0), np.full(4, 40.0)
    T, _, i, what = min_time(dq, w, a, j)
    t, q = profile(dq, T, 5, n=20001)
    dt = t[1] - t[0]
    v = np.gradient(q, dt, axis=0)
    acc = np.gradient(v, dt, axis=0)
    assert np.all(np.abs(v).max(axis=0) <= w * (1 + 1e-4))
    assert np.all(np.abs(acc).max(axis=0) <= a * (1 + 1e-3))
    limit = {"velocity": np.abs(v).max(axis=0)[i] / w[i],
             "acceleration": np.abs(acc).max(axis=0)[i] / a[i]}.get(what)
    if limit is not None:
        assert limit == pytest.approx(1.0, rel=1e-3)  # the limiting quantity is saturated
    assert np.allclose(q[-1], dq)


def test_joint_travel_is_minimum_norm_solution() -> None:
    pose = forward(M0.q_ref[None, :], X0[:4])
    dq, ddq = joint_travel(pose, M0.dx_task)
    J = pose.jac_theta()[0]
    assert np.allclose(J @ dq, M0.dx_task, atol=1e-14)
    null = np.linalg.svd(J)[2][-1]
    assert abs(null @ dq) < 1e-12
    h = 1e-7
    for m in range(4):
        L = X0[:4].copy()
        L[m] += h
        dp, _ = joint_travel(forward(M0.q_ref[None, :], L), M0.dx_task)
        L[m] -= 2 * h
        dm, _ = joint_travel(forward(M0.q_ref[None, :], L), M0.dx_task)
        assert np.allclose(ddq[:, m], (dp - dm) / (2 * h), rtol=1e-6, atol=1e-8)


def test_hic_scaling_laws() -> None:
    base = hicm.hic(1e5, 10.0, 4.4, 1.0)
    assert base == pytest.approx(2 * (2 / np.pi) ** 1.5 * (1e5 / 4.4) ** 0.75
                                 * (10 / 14.4) ** 1.75, rel=1e-14)
    assert hicm.hic(1e5, 10.0, 4.4, 2.0) / base == pytest.approx(2**2.5, rel=1e-14)
    assert hicm.hic(16e5, 10.0, 4.4, 1.0) / base == pytest.approx(8.0, rel=1e-14)
    # a robot much heavier than the head: the mass factor tends to 1
    assert hicm.hic(1e5, 1e9, 4.4, 1.0) > base
    kb, _, _ = hicm.k_cover(0.2, 1e-3, 69e9, "bending")
    ka, _, _ = hicm.k_cover(0.2, 1e-3, 69e9, "axial")
    assert kb == pytest.approx(3 * 69e9 * (1e-3**2 / (4 * np.pi)) / 0.2**3)
    assert ka == pytest.approx(69e9 * 1e-3 / 0.2) and ka > kb


def test_objective_signs_follow_the_design() -> None:
    """Lighter last link: lower HIC; thinner links: more compliant; ratios positive."""
    e0 = evaluate(X0, M0, grad=False)
    x = X0.copy()
    x[7] *= 0.5
    e1 = evaluate(x, M0, grad=False)
    assert e1.info["hic"] < e0.info["hic"]
    assert e1.info["dS_z"] > e0.info["dS_z"] or e1.info["dS_y"] > e0.info["dS_y"]
    assert np.all(e0.f >= 0)
    assert e0.g[0] < 0  # the start design violates HIC <= 100 (paper: 7246)
