"""Compiled RK4 of the nonlinear relative dynamics (eq. 4) with exact sensitivities (numba).

One element at a time, GIL-free (``nogil``), so a thread pool can share the elements of a
grid. Every element is computed by the same arithmetic whatever other elements are in the
same call (no reductions across elements, no fastmath), so any split of the elements over
threads or processes gives the same bits.

Structure used (per element, state X = [r, v, m], sensitivity Y = d X / d[X0, U]):

* the mass equation dm/dt = -cm |u| involves neither r, v nor m: the RK4 stage masses and
  their derivatives (non-zero in the m0 column and the thrust columns only) follow from m0
  and U alone;
* the position rows of the right-hand side's Jacobian are [0 I 0]: the position rows of a
  stage's derivative are the velocity rows of its input;
* only the 3x3 gravity gradient depends on the state; the rotating-frame terms depend on
  the reference only, the thrust columns on the mass only.

The stage coefficients of an RK4 step are formed once per step from the state; then every
column of Y goes through the four stages in registers.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

# classical RK4: stage offsets and weights
_C1, _C2, _C3 = 0.5, 0.5, 1.0
_W0, _W1, _W2, _W3 = 1.0 / 6.0, 1.0 / 3.0, 1.0 / 3.0, 1.0 / 6.0


@njit(nogil=True, cache=True)
def _rk4_nonlinear_kernel(idx: np.ndarray, X0: np.ndarray, U: np.ndarray, ref: np.ndarray,
                          cm: np.ndarray, hs: np.ndarray, L: np.ndarray, mu: float,
                          sens: bool, Xe: np.ndarray, Se: np.ndarray) -> None:
    """RK4 of eq. 4 for the elements ``idx``, writing X_end into Xe[k] and (``sens``)
    d X_end / d[X0, U] into Se[k] for every k in idx.

    X0 (K, 7) [m, m/s, kg]; U (K, p, 3) nodal thrusts (N); ref (K, S, 4, 3) = (r0,
    theta_dot, theta_ddot) at the stages (m, rad/s, rad/s^2); cm (K, S, 4) (kg/s per N);
    hs (K,) step (s); L (S, 4, p) Lagrange values at the stages; mu (m^3/s^2); Xe (K, 7),
    Se (K, 7, 7 + 3p) outputs (only the rows idx are written).
    """
    S = L.shape[0]
    p = L.shape[2]
    nc = 7 + 3 * p
    cq = np.array([0.0, _C1, _C2, _C3])
    wq = np.array([_W0, _W1, _W2, _W3])
    # scratch, per call (not per element)
    x = np.empty(6)
    xq = np.empty(6)
    kx = np.empty(6)
    ax = np.empty(6)
    u = np.empty((4, 3))
    un = np.empty(4)
    mq = np.empty(4)
    co = np.empty((4, 12))  # per stage: the velocity rows' coefficients (see below)
    Y = np.empty((6, nc))  # d [r, v] / d[X0, U]
    dm = np.empty(nc)  # d m / d[X0, U] at the step's start
    dkm = np.empty((4, nc))  # d (dm/dt) / d[X0, U] at each stage
    dmq = np.empty((4, nc))  # d m / d[X0, U] at each stage
    bq = np.empty((4, 3, nc))  # state-free terms of the velocity rows' derivative
    for ii in range(idx.shape[0]):
        k = idx[ii]
        h = hs[k]
        for i in range(6):
            x[i] = X0[k, i]
        m = X0[k, 6]
        if sens:
            for i in range(6):
                for c in range(nc):
                    Y[i, c] = 0.0
                Y[i, i] = 1.0
            for c in range(nc):
                dm[c] = 0.0
                for q in range(4):
                    dkm[q, c] = 0.0
            dm[6] = 1.0
        for st in range(S):
            # ---- state pass of the step, storing what the derivatives need ----
            km_prev = 0.0
            macc = 0.0
            for i in range(6):
                ax[i] = 0.0
            for q in range(4):
                a = cq[q] * h
                if q == 0:
                    for i in range(6):
                        xq[i] = x[i]
                    mq[q] = m
                else:
                    for i in range(6):
                        xq[i] = x[i] + a * kx[i]
                    mq[q] = m + a * km_prev
                u0 = 0.0
                u1 = 0.0
                u2 = 0.0
                for j in range(p):
                    lj = L[st, q, j]
                    u0 += lj * U[k, j, 0]
                    u1 += lj * U[k, j, 1]
                    u2 += lj * U[k, j, 2]
                u[q, 0] = u0
                u[q, 1] = u1
                u[q, 2] = u2
                unq = math.sqrt(u0 * u0 + u1 * u1 + u2 * u2)
                un[q] = unq
                r0 = ref[k, st, q, 0]
                thd = ref[k, st, q, 1]
                thdd = ref[k, st, q, 2]
                px = xq[0]
                py = xq[1]
                pz = xq[2]
                # differential gravity without cancellation (dynamics.differential_gravity)
                rel2 = px * px + py * py + pz * pz
                wg = (2.0 * r0 * px + rel2) / (r0 * r0)
                sg = math.expm1(-1.5 * math.log1p(wg))
                kg = -mu / (r0 * r0 * r0)
                thd2 = thd * thd
                mi = 1.0 / mq[q]
                kx[0] = xq[3]
                kx[1] = xq[4]
                kx[2] = xq[5]
                kx[3] = (2.0 * thd * xq[4] + thdd * py + thd2 * px + kg * (px + sg * (r0 + px))
                         + u0 * mi)
                kx[4] = (-2.0 * thd * xq[3] - thdd * px + thd2 * py + kg * (1.0 + sg) * py
                         + u1 * mi)
                kx[5] = kg * (1.0 + sg) * pz + u2 * mi
                km = -cm[k, st, q] * unq
                wh = wq[q] * h
                for i in range(6):
                    ax[i] += wh * kx[i]
                macc += wh * km
                km_prev = km
                if sens:
                    # gravity gradient -mu/rho^3 I + 3 mu/rho^5 R R^T plus the frame terms
                    Rx = r0 + px
                    rho2 = Rx * Rx + py * py + pz * pz
                    i3 = mu / (rho2 * math.sqrt(rho2))
                    f5 = 3.0 * i3 / rho2
                    fx = f5 * Rx
                    gxy = fx * py
                    co[q, 0] = fx * Rx - i3 + thd2  # d ax / dx
                    co[q, 1] = gxy + thdd  # d ax / dy
                    co[q, 2] = fx * pz  # d ax / dz = d az / dx
                    co[q, 3] = gxy - thdd  # d ay / dx
                    co[q, 4] = f5 * py * py - i3 + thd2  # d ay / dy
                    co[q, 5] = f5 * py * pz  # d ay / dz = d az / dy
                    co[q, 6] = f5 * pz * pz - i3  # d az / dz
                    co[q, 7] = 2.0 * thd  # d ax / dvy = -d ay / dvx
                    mi2 = mi * mi
                    co[q, 8] = u0 * mi2  # -d a / dm
                    co[q, 9] = u1 * mi2
                    co[q, 10] = u2 * mi2
                    co[q, 11] = mi  # d a_c / d u_c
            # ---- sensitivities of the step: per stage the state-free part of the velocity
            # rows' derivative (mass column coupling and thrust columns), then the columns
            if sens:
                for q in range(4):
                    a = cq[q] * h
                    cmq = cm[k, st, q]
                    for c in range(nc):
                        dmq[q, c] = dm[c] if q == 0 else dm[c] + a * dkm[q - 1, c]
                        for i in range(3):
                            bq[q, i, c] = -co[q, 8 + i] * dmq[q, c]
                    unq = un[q]
                    for j in range(p):
                        lj = L[st, q, j]
                        lm = lj * co[q, 11]
                        for i in range(3):
                            c = 7 + 3 * j + i
                            bq[q, i, c] += lm  # d a_i / d U_(j, i) = L_j / m
                            dkm[q, c] = -cmq * lj * (u[q, i] / unq) if unq > 0.0 else 0.0
                for c in range(nc):  # each column through the four stages in registers
                    y0 = Y[0, c]
                    y1 = Y[1, c]
                    y2 = Y[2, c]
                    y3 = Y[3, c]
                    y4 = Y[4, c]
                    y5 = Y[5, c]
                    a0 = 0.0
                    a1 = 0.0
                    a2 = 0.0
                    a3 = 0.0
                    a4 = 0.0
                    a5 = 0.0
                    k0 = 0.0
                    k1 = 0.0
                    k2 = 0.0
                    k3 = 0.0
                    k4 = 0.0
                    k5 = 0.0
                    for q in range(4):
                        if q == 0:
                            q0 = y0
                            q1 = y1
                            q2 = y2
                            q3 = y3
                            q4 = y4
                            q5 = y5
                        else:
                            a = cq[q] * h
                            q0 = y0 + a * k0
                            q1 = y1 + a * k1
                            q2 = y2 + a * k2
                            q3 = y3 + a * k3
                            q4 = y4 + a * k4
                            q5 = y5 + a * k5
                        k0 = q3
                        k1 = q4
                        k2 = q5
                        k3 = (co[q, 0] * q0 + co[q, 1] * q1 + co[q, 2] * q2 + co[q, 7] * q4
                              + bq[q, 0, c])
                        k4 = (co[q, 3] * q0 + co[q, 4] * q1 + co[q, 5] * q2 - co[q, 7] * q3
                              + bq[q, 1, c])
                        k5 = co[q, 2] * q0 + co[q, 5] * q1 + co[q, 6] * q2 + bq[q, 2, c]
                        wh = wq[q] * h
                        a0 += wh * k0
                        a1 += wh * k1
                        a2 += wh * k2
                        a3 += wh * k3
                        a4 += wh * k4
                        a5 += wh * k5
                    Y[0, c] = y0 + a0
                    Y[1, c] = y1 + a1
                    Y[2, c] = y2 + a2
                    Y[3, c] = y3 + a3
                    Y[4, c] = y4 + a4
                    Y[5, c] = y5 + a5
                for c in range(7, nc):
                    dacc = 0.0
                    for q in range(4):
                        dacc += wq[q] * h * dkm[q, c]
                    dm[c] += dacc
            for i in range(6):
                x[i] += ax[i]
            m += macc
        for i in range(6):
            Xe[k, i] = x[i]
        Xe[k, 6] = m
        if sens:
            for i in range(6):
                for c in range(nc):
                    Se[k, i, c] = Y[i, c]
            for c in range(nc):
                Se[k, 6, c] = dm[c]


def rk4_nonlinear_elements(idx: np.ndarray, X0: np.ndarray, U: np.ndarray, ref: np.ndarray,
                           cm: np.ndarray, hs: np.ndarray, L: np.ndarray, mu: float,
                           sens: bool, Xe: np.ndarray, Se: np.ndarray | None) -> None:
    """RK4 of eq. 4 with exact sensitivities for the elements ``idx`` (int64 indices), into
    the preallocated Xe (K, 7) and Se (K, 7, 7 + 3p) (Se unused unless ``sens``).

    Arrays as in :func:`_rk4_nonlinear_kernel`; all float64 and C-contiguous (one compiled
    specialisation). Releases the GIL while it runs.
    """
    _rk4_nonlinear_kernel(idx, X0, U, ref, cm, hs, L, float(mu), bool(sens), Xe,
                          Se if Se is not None else _NO_SENS)


_NO_SENS = np.zeros((1, 7, 1))
