"""Kinematics and lumped stiffness of the 4R arm (eqs. 18-21)."""

import numpy as np
import pytest

from tasks.robot.kinematics import compliance, compliance_grad, forward, springs
from tasks.robot.params import RobotParams

L0 = np.array([0.221, 0.202, 0.221, 0.202])
A0 = np.array([50.27e-4, 12.57e-4, 50.27e-4, 12.57e-4])
RNG = np.random.default_rng(7)


def test_straight_pose_and_orthogonal_axes() -> None:
    pose = forward(np.zeros((1, 4)), L0)
    assert np.allclose(pose.tip[0], [L0.sum(), 0.0, 0.0])
    q = RNG.uniform(-np.pi, np.pi, (50, 4))
    pose = forward(q, L0)
    ax = pose.axes
    # consecutive joint axes orthogonal, links perpendicular to their joint axis
    assert np.allclose(np.einsum("nij,nij->ni", ax[:, :-1], ax[:, 1:]), 0.0, atol=1e-12)
    assert np.allclose(np.einsum("nij,nij->ni", ax, pose.links), 0.0, atol=1e-12)
    assert np.allclose(np.linalg.norm(pose.links, axis=2), 1.0)
    # link i joins o_i to o_{i+1}
    seg = np.diff(pose.origins, axis=1)
    assert np.allclose(seg, L0[None, :, None] * pose.links)


def test_jacobians_against_finite_differences() -> None:
    q = RNG.uniform(-2, 2, (5, 4))
    pose = forward(q, L0)
    h = 1e-6
    for i in range(4):
        dq = np.zeros(4)
        dq[i] = h
        fd = (forward(q + dq, L0).tip - forward(q - dq, L0).tip) / (2 * h)
        assert np.allclose(pose.jac_theta()[:, :, i], fd, atol=1e-8)
        dL = np.zeros(4)
        dL[i] = h
        fd = (forward(q, L0 + dL).tip - forward(q, L0 - dL).tip) / (2 * h)
        assert np.allclose(pose.jac_length()[:, :, i], fd, atol=1e-8)


def test_series_springs_closed_form() -> None:
    """Straight arm along x, force along y: only the yaw joints 1 and 3 (axes z) bend it,
    dy = F (R1^2 / k_T1 + R3^2 / k_T3), R_i the lever from joint i to H."""
    km = np.array([1.0e4, 2.0e4, 3.0e4, 4.0e4])
    sp = springs(L0, A0, np.full(4, 69e9), km)
    C = compliance(forward(np.zeros((1, 4)), L0), sp)[0]
    F = 10.0
    dS = C @ np.array([0.0, F, 0.0])
    r1, r3 = L0.sum(), L0[2] + L0[3]
    assert dS[1] == pytest.approx(F * (r1**2 * sp.inv_kT[0] + r3**2 * sp.inv_kT[2]), rel=1e-12)
    assert abs(dS[0]) < 1e-15 and abs(dS[2]) < 1e-15
    # force along x: only the four axial springs, in series
    dS = C @ np.array([F, 0.0, 0.0])
    assert dS[0] == pytest.approx(F * np.sum(L0 / (69e9 * A0)), rel=1e-12)


def test_beam_spring_is_cantilever() -> None:
    """k_beam = 3EI/L^2 reproduces the cantilever tip deflection F L^3 / (3 E I)."""
    E, L, d = 69e9, 0.3, 0.02
    A = np.pi * d**2 / 4
    sp = springs(np.full(4, L), np.full(4, A), np.full(4, E), np.full(4, 1e30))
    I = np.pi * d**4 / 64
    assert 10.0 * L**2 / sp.k_beam[0] == pytest.approx(10.0 * L**3 / (3 * E * I), rel=1e-12)


def test_compliance_spd_and_gradient() -> None:
    p = RobotParams()
    m = p.model()
    x = np.r_[L0, A0]
    q = RNG.uniform(-2, 2, (6, 4))
    sp = springs(L0, A0, m.E, m.k_motor)
    C = compliance(forward(q, L0), sp)
    assert np.allclose(C, C.transpose(0, 2, 1))
    assert np.all(np.linalg.eigvalsh(C) > 0)
    dC = compliance_grad(forward(q, L0), sp)
    for j in range(8):
        h = 1e-6 * x[j]
        xp, xm = x.copy(), x.copy()
        xp[j] += h
        xm[j] -= h
        Cp = compliance(forward(q, xp[:4]), springs(xp[:4], xp[4:], m.E, m.k_motor))
        Cm = compliance(forward(q, xm[:4]), springs(xm[:4], xm[4:], m.E, m.k_motor))
        fd = (Cp - Cm) / (2 * h)
        assert np.allclose(dC[:, j], fd, rtol=1e-5, atol=1e-7 * np.abs(fd).max())
