"""Point-to-point joint trajectory and its minimum time (paper eqs. 11-14).

Each joint follows a rest-to-rest polynomial in normalised time s = t/T (eq. 12): cubic
(position and velocity conditions), quintic (+ acceleration) or septic (+ jerk). For a
joint travel dq the peaks are c_v |dq|/T, c_a |dq|/T^2 and c_j |dq|/T^3, so the shortest
duration that respects eq. 14 is the largest of c_v|dq|/w, sqrt(c_a|dq|/a) and
cbrt(c_j|dq|/g); all joints share one T (coordinated motion), t_path = max_i T_i.
The polynomial is monotone in s, so joint limits (eq. 13) hold along the path when they
hold at its ends.

Joint travels: the task is a Cartesian move dx (m) of the end point H about a reference
posture q_ref. The arm is redundant (4 joints, 3 coordinates); we resolve it with the
minimum-norm solution of the linearised kinematics, dq = J^T (J J^T)^-1 dx, J = dH/dtheta
at q_ref. This keeps f6 smooth and defined for every design in the bounds (an exact
inverse kinematics of fixed far-apart points fails for many link proportions).
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from tasks.robot.kinematics import Pose


@lru_cache(maxsize=8)
def _rest_to_rest(degree: int) -> np.polynomial.Polynomial:
    """Polynomial s -> q(s) on [0, 1], from 0 to 1 with zero end derivatives (odd degree)."""
    m = (degree + 1) // 2  # conditions at each end: q, q', q'', q''' (as many as needed)
    rows, rhs = [], []
    for s_end, val in ((0.0, 0.0), (1.0, 1.0)):
        for d in range(m):
            row = np.zeros(degree + 1)
            for k in range(d, degree + 1):
                row[k] = np.prod(np.arange(k - d + 1, k + 1)) * s_end ** (k - d)
            rows.append(row)
            rhs.append(val if d == 0 else 0.0)
    return np.polynomial.Polynomial(np.linalg.solve(np.array(rows), np.array(rhs)))


@lru_cache(maxsize=8)
def peak_factors(degree: int) -> tuple[float, float, float]:
    """(c_v, c_a, c_j) of the rest-to-rest polynomial of odd ``degree`` in {3, 5, 7}."""
    poly = _rest_to_rest(degree)
    s = np.linspace(0.0, 1.0, 20001)
    return tuple(float(np.max(np.abs(poly.deriv(k)(s)))) for k in (1, 2, 3))


def profile(dq: np.ndarray, T: float, degree: int, n: int = 101
            ) -> tuple[np.ndarray, np.ndarray]:
    """Time samples (s) and joint offsets (n, 4) rad of the rest-to-rest motion."""
    s = np.linspace(0.0, 1.0, n)
    return s * T, _rest_to_rest(degree)(s)[:, None] * dq[None, :]


def min_time(dq: np.ndarray, w_max: np.ndarray, a_max: np.ndarray, j_max: np.ndarray,
             degree: int = 5) -> tuple[float, np.ndarray, int, str]:
    """Shortest common duration T (s) for joint travels dq (rad) under eq. 14.

    Returns T, dT/d(dq) (4,) in s/rad, the limiting joint and the limiting quantity.
    """
    cv, ca, cj = peak_factors(degree)
    d = np.abs(dq)
    T = np.stack([cv * d / w_max, np.sqrt(ca * d / a_max), np.cbrt(cj * d / j_max)])
    k, i = np.unravel_index(int(np.argmax(T)), T.shape)
    grad = np.zeros(4)
    t = float(T[k, i])
    if t > 0.0:
        grad[i] = (cv / w_max[i], 0.5 * t / d[i], t / (3.0 * d[i]))[k] * np.sign(dq[i])
    return t, grad, int(i), ("velocity", "acceleration", "jerk")[k]


def joint_travel(pose: Pose, dx: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Minimum-norm joint travel dq (4,) rad for the Cartesian move dx (m) and d(dq)/dL (4, 4).

    ``pose`` is a single configuration (batch of one).
    """
    J = pose.jac_theta()[0]
    G = J @ J.T
    y = np.linalg.solve(G, dx)
    dq = J.T @ y
    zxu = np.cross(pose.axes[0][:, None, :], pose.links[0][None, :, :])  # (i, m, 3)
    ddq = np.zeros((4, 4))
    for m in range(4):
        dJ = np.zeros((3, 4))
        dJ[:, : m + 1] = zxu[: m + 1, m, :].T
        dy = -np.linalg.solve(G, (dJ @ J.T + J @ dJ.T) @ y)
        ddq[:, m] = dJ.T @ y + J.T @ dy
    return dq, ddq
