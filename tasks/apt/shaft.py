"""Loads on the central (motor) shaft of the four-trolley APT facility (paper fig. 14).

What one trolley transmits to its arm, in this model: only the 8 bearing forces (horizontal,
x and y, at the bearings' fixed arm-side points ``r_b``). The rails carry no vertical force,
so the arm gets no vertical force and no weight from the trolley; the bearings are point
springs, so they pass no moments of their own (the trolley's roll and pitch moments reach
the arm as horizontal force couples between the low and high bearings). The tie-rod
actuator sits on the chassis (the model's steer angle is measured relative to the chassis),
so its reaction closes inside the trolley and does not load the arm. Arms and shaft are
rigid and massless and turn at exactly ``omega = v / R`` (ideal speed control), so the
motor torque is the sum of the arms' moments about the shaft axis, with no inertia term.

Frames. Arm frame (the trolley model's frame): x forward (tangential, direction of
motion), y towards the shaft, z up, origin at the trolley's static CG, so the shaft axis
is the vertical line x = 0, y = R. Moments are taken at the point P of that axis at height
``h_ref`` above the CG (default 0: the plane of the CG, between the low and high bearings);
a moment at another height follows from ``M' = M + (P - P') x F`` with the force reported
beside it. Ground frame: Z up along the shaft, X through arm 0 at the start of the
measuring window ``t0``; the facility turns anticlockwise seen from above, arm k at the
angle ``theta_k = omega (t - t0) + k pi / 2``.

Four-arm composition. Trolley k is a quarter circle ahead of trolley 0 along the track, so
on the same (ground-fixed) profile it sees now what trolley 0 sees a time
``Delta = (pi R / 2) / v`` later: ``loads_k(t) = loads_0(t + k Delta)``. This assumes four
identical trolleys on identical tracks and a steady periodic response of period
``T = wavelength / v``; the loads of trolley 0 are read from one steady period, at
``t0 + ((t - t0 + k Delta) mod T)``. A sine profile closes around the circle only if the
circumference holds a whole number N of wavelengths; otherwise there is a seam the
composition ignores (for 2.5 m on 20 m diameter, N = 25.13). With N whole, harmonic n of
the single-arm loads survives in the drive torque only if 4 | nN and in the bending only if
4 | (nN + 1) or 4 | (nN - 1) (see the README).
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from tasks.apt.trolley_model import N_DOF, PSI, TrolleyModel

N_ARMS = 4


def arm_loads(m: TrolleyModel, q: np.ndarray, qd: np.ndarray, h_ref: float = 0.0
              ) -> tuple[np.ndarray, np.ndarray]:
    """Force (N) and moment (N m) of the trolley on its arm, at the shaft point P.

    States q, qd of shape (n, 9); returns (n, 3) arrays in the arm frame. P = (0, R, h_ref)
    relative to the static CG. The loads are minus the bearing forces on the chassis,
    applied at the arm-side bearing points.
    """
    Fbx, Fby = m.bearing_forces(q, qd)
    f = np.stack([-Fbx, -Fby, np.zeros_like(Fbx)], axis=-1)          # (n, 8, 3)
    lever = m.r_b - np.array([0.0, m.p.R, h_ref])                     # (8, 3)
    F = f.sum(axis=1)
    M = np.cross(lever[None, :, :], f).sum(axis=1)
    return F, M


def arm_to_ground(a: np.ndarray, theta: np.ndarray) -> np.ndarray:
    """Vectors (..., 3) given in an arm frame at angle theta (rad) -> ground X, Y, Z.

    The arm's x (tangential) is (-sin, cos), its y (towards the shaft) is (-cos, -sin).
    """
    c, s = np.cos(theta), np.sin(theta)
    return np.stack([-a[..., 0] * s - a[..., 1] * c,
                     a[..., 0] * c - a[..., 1] * s,
                     a[..., 2]], axis=-1)


def ground_to_arm(a: np.ndarray, theta: np.ndarray) -> np.ndarray:
    """Inverse of :func:`arm_to_ground`: ground vectors (..., 3) -> frame of an arm at theta."""
    c, s = np.cos(theta), np.sin(theta)
    return np.stack([-a[..., 0] * s + a[..., 1] * c,
                     -a[..., 0] * c - a[..., 1] * s,
                     a[..., 2]], axis=-1)


def quarter_turn_time(p: object) -> float:
    """Time (s) the facility takes to turn 90 deg: (pi R / 2) / v."""
    return 0.5 * math.pi * p.R / p.v


def compose(loads: Callable[[int, np.ndarray], tuple[np.ndarray, np.ndarray]],
            t: np.ndarray, t0: float, omega: float) -> tuple[np.ndarray, np.ndarray]:
    """Resultant force and moment of all arms on the shaft, ground frame, (n, 3) each.

    ``loads(k, t)`` gives arm k's (F, M) in its own frame at times t; arm k is at the angle
    omega (t - t0) + k pi/2.
    """
    F = np.zeros((t.size, 3))
    M = np.zeros((t.size, 3))
    for k in range(N_ARMS):
        theta = omega * (t - t0) + 0.5 * math.pi * k
        Fk, Mk = loads(k, t)
        F += arm_to_ground(Fk, theta)
        M += arm_to_ground(Mk, theta)
    return F, M


def shifted_loads(m: TrolleyModel, state: Callable[[np.ndarray], np.ndarray], t0: float,
                  period: float, h_ref: float = 0.0
                  ) -> Callable[[int, np.ndarray], tuple[np.ndarray, np.ndarray]]:
    """Arm loads of trolley k from trolley 0's steady history: loads_0 at
    t0 + ((t - t0 + k Delta) mod period). ``state(t)`` returns states (19, n) (dense output).
    """
    delta = quarter_turn_time(m.p)

    def loads(k: int, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        tau = t0 + np.mod(t - t0 + k * delta, period)
        y = state(tau).T
        return arm_loads(m, y[:, :N_DOF], y[:, N_DOF:2 * N_DOF], h_ref)

    return loads


def resistance_power(m: TrolleyModel, t: np.ndarray, q: np.ndarray, qd: np.ndarray
                     ) -> np.ndarray:
    """Power (W) the road and the air take from one trolley whose contact points move with
    the arm frame, the road-slope force excepted (per trolley, (n,)).

    Rolling resistance, Fiala longitudinal and lateral forces and aligning moments at contact
    points moving at omega (R - y_w, x_a), drag at the CG moving at v. Plus the model's one
    non-radial load: the unsprung centrifugal forces act along -y at x = x_a (zero for
    x_a = 0). The drive pays this plus :func:`slope_power`: in a steady periodic state the
    mean of their sum equals the mean of omega times the arm's drive moment.
    """
    p = m.p
    omega = p.v / p.R
    ty = m.tyres(t, q, qd)
    Fx, Fy = ty["Fx"] - ty["Fx_slope"], ty["Fy"] - ty["Fy_slope"]
    drag = 0.5 * p.rho * p.S * p.C_x * p.v**2
    tyre = (Fx * (p.R - m.y_w) + Fy * p.x_a).sum(-1) + ty["Mz"].sum(-1)
    a_c = p.v**2 / p.R
    return drag * p.v - omega * tyre + omega * 2.0 * p.m_u * a_c * p.x_a


def slope_power(m: TrolleyModel, t: np.ndarray, q: np.ndarray, qd: np.ndarray
                ) -> np.ndarray:
    """Power (W) the drive spends against the road-slope forces of one trolley, (n,).

    The slope force -Fz dz_r/ds at a contact point moving at u_c = omega (R - y_w, x_a):
    -u_c . F_slope = Fz zrd, the power the profile feeds into the vertical motion (zero with
    ``profile_slope_force=False`` or on the flat road).
    """
    p = m.p
    omega = p.v / p.R
    ty = m.tyres(t, q, qd)
    return -omega * (ty["Fx_slope"] * (p.R - m.y_w) + ty["Fy_slope"] * p.x_a).sum(-1)


def damper_power(m: TrolleyModel, t: np.ndarray, q: np.ndarray, qd: np.ndarray
                 ) -> np.ndarray:
    """Power (W, >= 0) dissipated by all dampers of one trolley, (n,): the linear ones
    (suspension, bearings, tie rod with a resting actuator, kingpins: qd' C qd) and the
    tyre radial damping ((Fz - Fz_c) times the rate of penetration, lift-off included).
    """
    ty = m.tyres(t, q, qd)
    lin = np.einsum("...i,ij,...j->...", qd, m.C, qd)
    return lin + ((ty["Fz"] - ty["Fz_c"]) * ty["pend"]).sum(-1)


def drive_moment_identity(m: TrolleyModel, t: np.ndarray, q: np.ndarray, qd: np.ndarray,
                          u: np.ndarray, ud: np.ndarray) -> np.ndarray:
    """Instantaneous check (N m): arm drive moment - resistance_power / omega - inertia terms.

    From the chassis' x and yaw equations: R sum(Fbx) + M_b,z = (P_res + P_slope) / omega
    + R (m x'' - 2 m omega y') + I_zz psi''. Zero to round-off if the arm loads are right.
    """
    p = m.p
    omega = p.v / p.R
    _, M = arm_loads(m, q, qd)
    Q, _, _ = m.generalized_forces(t, q, qd, u, ud)
    acc = Q / m.mass
    inertia = p.R * (m.m_tot * acc[:, 0] - m.cor * qd[:, 1]) + m.mass[PSI] * acc[:, PSI]
    p_road = resistance_power(m, t, q, qd) + slope_power(m, t, q, qd)
    return -M[:, 2] - p_road / omega - inertia
