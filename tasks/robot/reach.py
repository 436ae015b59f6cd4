"""Maximum reach of the arm within its joint limits (paper eqs. 1-2).

R_robot = |H(q*)| with q* = argmax |H(q)| over the joint box (eq. 1: the distance of the
maximum-reach point from the base). Joint 1 (base yaw) does not change |H|, so the search
is over joints 2-4: a coarse grid, then a bounded local refinement (scipy L-BFGS-B).
By the envelope theorem dR/dL_i = (H/|H|) . u_i(q*), u_i the unit direction of link i.
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import minimize

from tasks.robot.kinematics import forward


def max_reach(L: np.ndarray, q_min: np.ndarray, q_max: np.ndarray,
              n_grid: int = 9) -> tuple[float, np.ndarray, np.ndarray]:
    """Reach R (m), its gradient dR/dL (4,) and the maximising configuration q* (rad)."""
    lo, hi = q_min.copy(), q_max.copy()
    lo[0] = hi[0] = 0.5 * (q_min[0] + q_max[0])
    grid = [np.linspace(a, b, n_grid) for a, b in zip(lo[1:], hi[1:], strict=True)]
    Q = np.stack(np.meshgrid(*grid, indexing="ij"), -1).reshape(-1, 3)
    Q = np.c_[np.full(len(Q), lo[0]), Q]
    r2 = np.sum(forward(Q, L).tip ** 2, axis=1)
    q0 = Q[int(np.argmax(r2))]

    def neg_r2(qf: np.ndarray) -> tuple[float, np.ndarray]:
        q = np.r_[lo[0], qf][None, :]
        pose = forward(q, L)
        h = pose.tip[0]
        g = -2.0 * h @ pose.jac_theta()[0][:, 1:]
        return -float(h @ h), g

    sol = minimize(neg_r2, q0[1:], jac=True, method="L-BFGS-B",
                   bounds=list(zip(lo[1:], hi[1:], strict=True)),
                   options={"ftol": 1e-15, "gtol": 1e-12, "maxiter": 200})
    q_star = np.r_[lo[0], sol.x]
    pose = forward(q_star[None, :], L)
    h = pose.tip[0]
    R = float(np.linalg.norm(h))
    dR = (h / R) @ pose.jac_length()[0]
    return R, dR, q_star
