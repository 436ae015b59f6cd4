"""Kinematics and lumped stiffness of the 4R SIDEMAR arm (paper sec. 4, eqs. 18-21).

Chain (our reading of fig. 2): two 2R modules, four revolute joints whose consecutive axes
are orthogonal. Standard Denavit-Hartenberg parameters a_i = L_i, d_i = 0 and twists
alpha = (+pi/2, -pi/2, +pi/2, 0): joint 1 yaws about the vertical base axis z0, joint 2
pitches, joint 3 yaws (about the axis of module 2), joint 4 pitches; link i runs from
joint i to joint i+1 along the x axis of DH frame i. All lengths in m, angles in rad.

Everything is vectorised over a batch of joint configurations q of shape (N, 4).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

ALPHA = np.array([np.pi / 2, -np.pi / 2, np.pi / 2, 0.0])


@dataclass(frozen=True)
class Pose:
    """Geometry of N configurations: joint origins, joint axes and link directions.

    ``origins`` (N, 5, 3): o_0 (base) ... o_4 = H (end point), m.
    ``axes`` (N, 4, 3): unit axis of joint i (z_{i-1} in DH numbering).
    ``links`` (N, 4, 3): unit direction of link i (x_i in DH numbering).
    """

    origins: np.ndarray
    axes: np.ndarray
    links: np.ndarray

    @property
    def tip(self) -> np.ndarray:
        """End point H, (N, 3) in m."""
        return self.origins[:, -1, :]

    def jac_theta(self) -> np.ndarray:
        """dH/dtheta_i = z_i x (H - o_i), shape (N, 3, 4) in m/rad (columns of eq. 19)."""
        lever = self.tip[:, None, :] - self.origins[:, :4, :]
        return np.cross(self.axes, lever).transpose(0, 2, 1)

    def jac_length(self) -> np.ndarray:
        """dH/dL_i = unit direction of link i, shape (N, 3, 4) (columns of eq. 19)."""
        return self.links.transpose(0, 2, 1)


def forward(q: np.ndarray, L: np.ndarray) -> Pose:
    """Forward kinematics for joint angles q (N, 4) rad and link lengths L (4,) m."""
    q = np.atleast_2d(np.asarray(q, dtype=float))
    n = q.shape[0]
    R = np.broadcast_to(np.eye(3), (n, 3, 3)).copy()
    o = np.zeros((n, 3))
    origins = [o]
    axes, links = [], []
    for i in range(4):
        axes.append(R[:, :, 2].copy())
        c, s = np.cos(q[:, i]), np.sin(q[:, i])
        ca, sa = np.cos(ALPHA[i]), np.sin(ALPHA[i])
        # Rz(theta) Rx(alpha) of the standard DH convention
        T = np.empty((n, 3, 3))
        T[:, 0, 0], T[:, 0, 1], T[:, 0, 2] = c, -s * ca, s * sa
        T[:, 1, 0], T[:, 1, 1], T[:, 1, 2] = s, c * ca, -c * sa
        T[:, 2, 0], T[:, 2, 1], T[:, 2, 2] = 0.0, sa, ca
        R = R @ T
        x = R[:, :, 0].copy()
        links.append(x)
        o = o + L[i] * x
        origins.append(o)
    return Pose(np.stack(origins, 1), np.stack(axes, 1), np.stack(links, 1))


@dataclass(frozen=True)
class Springs:
    """Lumped springs of eq. 20: torsional k_T (N m/rad) and axial k (N/m) per link,
    with their derivatives with respect to L (m) and A (m^2), all shape (4,)."""

    inv_kT: np.ndarray
    inv_k: np.ndarray
    dinv_kT_dL: np.ndarray
    dinv_kT_dA: np.ndarray
    dinv_k_dL: np.ndarray
    dinv_k_dA: np.ndarray
    k_beam: np.ndarray


def second_moment(A: np.ndarray, wall: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """Second moment of area I (m^4) of round sections of area A (m^2) and dI/dA (m^2).

    wall = 0: solid rod, I = A^2 / (4 pi). wall > 0: round tube of that wall thickness (m),
    outer radius r_o = (A / (pi wall) + wall) / 2, r_i = r_o - wall,
    I = (A / 4) (r_o^2 + r_i^2); an area below pi wall^2 cannot be a tube and is a solid rod
    (both formulas agree at A = pi wall^2).
    """
    A = np.asarray(A, dtype=float)
    I_s, dI_s = A**2 / (4.0 * np.pi), A / (2.0 * np.pi)
    if wall <= 0.0:
        return I_s, dI_s
    ro = 0.5 * (A / (np.pi * wall) + wall)
    ri = ro - wall
    I_t = 0.25 * A * (ro**2 + ri**2)
    dI_t = 0.25 * (ro**2 + ri**2) + 0.25 * (ro + ri) ** 2
    tube = np.pi * wall**2 < A
    return np.where(tube, I_t, I_s), np.where(tube, dI_t, dI_s)


def springs(L: np.ndarray, A: np.ndarray, E: np.ndarray, k_motor: np.ndarray,
            wall: float = 0.0) -> Springs:
    """Lumped stiffnesses of eqs. 20-21 for round links (solid, or tubes of ``wall`` m).

    Axial k_i = E_i A_i / L_i. Bending about the joint axis: the rotational spring
    (N m/rad) that gives a cantilever's tip deflection F L^3 / (3 E I) under a tip force,
    k_beam = 3 E I / L, with I from :func:`second_moment` (default solid circular section,
    as the Table I areas are those of 80 mm and 40 mm rods). Eq. 21:
    1/k_T = 1/k_beam + 1/k_motor.
    """
    I, dI = second_moment(A, wall)
    inv_k = L / (E * A)
    inv_kb = L / (3.0 * E * I)
    return Springs(
        inv_kT=inv_kb + 1.0 / k_motor,
        inv_k=inv_k,
        dinv_kT_dL=inv_kb / L,
        dinv_kT_dA=-inv_kb * dI / I,
        dinv_k_dL=1.0 / (E * A),
        dinv_k_dA=-inv_k / A,
        k_beam=1.0 / inv_kb,
    )


def compliance(pose: Pose, sp: Springs) -> np.ndarray:
    """Cartesian compliance C = J_M K_theta^-1 J_M^T at H, shape (N, 3, 3) in m/N.

    This is the series combination of the eight lumped springs of fig. 3; the paper's
    stiffness matrix of eq. 18 is K = C^-1 and eq. 9 reads dS = C W.
    """
    Jt, Jl = pose.jac_theta(), pose.jac_length()
    return np.einsum("nik,k,njk->nij", Jt, sp.inv_kT, Jt) + np.einsum(
        "nik,k,njk->nij", Jl, sp.inv_k, Jl
    )


def compliance_grad(pose: Pose, sp: Springs) -> np.ndarray:
    """dC/dx for x = (L_1..L_4, A_1..A_4): shape (N, 8, 3, 3) in m/N per m or per m^2."""
    Jt, Jl = pose.jac_theta(), pose.jac_length()
    n = Jt.shape[0]
    out = np.zeros((n, 8, 3, 3))
    # geometric part: d(dH/dtheta_i)/dL_m = z_i x u_m for m >= i
    zxu = np.cross(pose.axes[:, :, None, :], pose.links[:, None, :, :])  # (N, i, m, 3)
    mask = np.triu(np.ones((4, 4)))  # mask[i, m] = 1 if m >= i
    G = np.einsum("nimj,im,i,nki->nmjk", zxu, mask, sp.inv_kT, Jt)
    out[:, :4] = G + G.transpose(0, 1, 3, 2)
    # spring part
    JtJt = np.einsum("nik,njk->nkij", Jt, Jt)
    JlJl = np.einsum("nik,njk->nkij", Jl, Jl)
    out[:, :4] += sp.dinv_kT_dL[None, :, None, None] * JtJt
    out[:, :4] += sp.dinv_k_dL[None, :, None, None] * JlJl
    out[:, 4:] = sp.dinv_kT_dA[None, :, None, None] * JtJt
    out[:, 4:] += sp.dinv_k_dA[None, :, None, None] * JlJl
    return out


def joint_grid(q_min: np.ndarray, q_max: np.ndarray, n: int) -> np.ndarray:
    """Full-factorial grid of n values per joint within [q_min, q_max], shape (n^4, 4) rad."""
    axes = [np.linspace(lo, hi, n) for lo, hi in zip(q_min, q_max, strict=True)]
    return np.stack(np.meshgrid(*axes, indexing="ij"), -1).reshape(-1, 4)
