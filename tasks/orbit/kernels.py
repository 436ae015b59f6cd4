"""Compiled RK4 of the nonlinear relative dynamics (eq. 4) with exact sensitivities (numba);
and, as separate functions (``*_j2``, :func:`rk4_j2_elements`), of the relative dynamics
with J2 in the LVLH frame of the J2-perturbed reference (option ``j2``).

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


_CQ = np.array([0.0, _C1, _C2, _C3])
_WQ = np.array([_W0, _W1, _W2, _W3])


@njit(nogil=True, cache=True)
def _accel(px: float, py: float, pz: float, vx: float, vy: float, mi: float, u0: float,
           u1: float, u2: float, r0: float, thd: float, thdd: float,
           mu: float) -> tuple[float, float, float]:
    """dv/dt of eq. 4 (m/s^2): rotating frame, differential gravity without the
    cancellation of its two ~7 m/s^2 terms (as dynamics.differential_gravity), thrust u/m
    (mi = 1/m)."""
    wg = (2.0 * r0 * px + (px * px + py * py + pz * pz)) / (r0 * r0)
    sg = math.expm1(-1.5 * math.log1p(wg))
    kg = -mu / (r0 * r0 * r0)
    thd2 = thd * thd
    return (2.0 * thd * vy + thdd * py + thd2 * px + kg * (px + sg * (r0 + px)) + u0 * mi,
            -2.0 * thd * vx - thdd * px + thd2 * py + kg * (1.0 + sg) * py + u1 * mi,
            kg * (1.0 + sg) * pz + u2 * mi)


@njit(nogil=True, cache=True)
def _gradient(px: float, py: float, pz: float, r0: float, thd: float, thdd: float,
              mu: float) -> tuple[float, float, float, float, float, float, float]:
    """d(dv/dt)/dr of eq. 4 (1/s^2): the gravity gradient -mu/rho^3 I + 3 mu/rho^5 R R^T
    (R = (r0 + x, y, z)) plus the frame terms; entries xx, xy, xz (= zx), yx, yy, yz
    (= zy), zz."""
    Rx = r0 + px
    rho2 = Rx * Rx + py * py + pz * pz
    i3 = mu / (rho2 * math.sqrt(rho2))
    f5 = 3.0 * i3 / rho2
    fx = f5 * Rx
    gxy = fx * py
    thd2 = thd * thd
    return (fx * Rx - i3 + thd2, gxy + thdd, fx * pz, gxy - thdd, f5 * py * py - i3 + thd2,
            f5 * py * pz, f5 * pz * pz - i3)


@njit(nogil=True, cache=True)
def _accel_lin(px: float, py: float, pz: float, vx: float, vy: float, mi: float, u0: float,
               u1: float, u2: float, r0: float, thd: float, thdd: float,
               mu: float) -> tuple[float, float, float]:
    """dv/dt of eq. 4 linearised at the reference (m/s^2): the gravity gradient at r0,
    kg (-2 x, y, z) with kg = -mu/r0^3, as the replay's LINEARISED block."""
    kg = -mu / (r0 * r0 * r0)
    thd2 = thd * thd
    return (2.0 * thd * vy + thdd * py + thd2 * px - 2.0 * kg * px + u0 * mi,
            -2.0 * thd * vx - thdd * px + thd2 * py + kg * py + u1 * mi,
            kg * pz + u2 * mi)


@njit(nogil=True, cache=True)
def _gradient_lin(r0: float, thd: float, thdd: float,
                  mu: float) -> tuple[float, float, float, float, float, float, float]:
    """d(dv/dt)/dr of :func:`_accel_lin` (1/s^2), entries as :func:`_gradient` (its value
    at r = 0)."""
    kg = -mu / (r0 * r0 * r0)
    thd2 = thd * thd
    return (thd2 - 2.0 * kg, thdd, 0.0, -thdd, kg + thd2, 0.0, kg)


@njit(nogil=True, cache=True)
def _state_pass(k: int, X0: np.ndarray, U: np.ndarray, ref: np.ndarray, cm: np.ndarray,
                h: float, L: np.ndarray, mu: float, sens: bool, x: np.ndarray,
                u: np.ndarray, co: np.ndarray, lin: bool) -> float:
    """RK4 of element k over its S steps: [r, v] into x (6,), the end mass returned (kg).
    Kept for the derivatives: the stage thrusts and norms u (S, 4, 4) (N) and, with
    ``sens``, per stage co (S, 4, 12): d(dv/dt)/dr (entries 0-6, see _gradient),
    2 theta_dot (7), u/m^2 (8-10), 1/m (11). The mass flow -cm |u| involves neither r, v
    nor m: the stage masses are its RK4 sums alone. ``lin``: eq. 4 linearised at the
    reference (:func:`_accel_lin`) instead of eq. 4."""
    for i in range(6):
        x[i] = X0[k, i]
    m = X0[k, 6]
    p = L.shape[2]
    for st in range(L.shape[0]):
        x0, x1, x2, x3, x4, x5 = x[0], x[1], x[2], x[3], x[4], x[5]
        b0 = b1 = b2 = b3 = b4 = b5 = bm = 0.0
        k0 = k1 = k2 = k3 = k4 = k5 = km = 0.0
        for q in range(4):
            a = _CQ[q] * h
            px, py, pz = x0 + a * k0, x1 + a * k1, x2 + a * k2
            vx, vy, vz = x3 + a * k3, x4 + a * k4, x5 + a * k5
            mi = 1.0 / (m + a * km)
            u0 = u1 = u2 = 0.0
            for j in range(p):
                lj = L[st, q, j]
                u0 += lj * U[k, j, 0]
                u1 += lj * U[k, j, 1]
                u2 += lj * U[k, j, 2]
            un = math.sqrt(u0 * u0 + u1 * u1 + u2 * u2)
            u[st, q, 0], u[st, q, 1], u[st, q, 2], u[st, q, 3] = u0, u1, u2, un
            r0, thd, thdd = ref[k, st, q, 0], ref[k, st, q, 1], ref[k, st, q, 2]
            k0, k1, k2 = vx, vy, vz
            if lin:
                k3, k4, k5 = _accel_lin(px, py, pz, vx, vy, mi, u0, u1, u2, r0, thd, thdd, mu)
            else:
                k3, k4, k5 = _accel(px, py, pz, vx, vy, mi, u0, u1, u2, r0, thd, thdd, mu)
            km = -cm[k, st, q] * un
            wh = _WQ[q] * h
            b0 += wh * k0
            b1 += wh * k1
            b2 += wh * k2
            b3 += wh * k3
            b4 += wh * k4
            b5 += wh * k5
            bm += wh * km
            if sens:
                (co[st, q, 0], co[st, q, 1], co[st, q, 2], co[st, q, 3], co[st, q, 4],
                 co[st, q, 5], co[st, q, 6]) = (_gradient_lin(r0, thd, thdd, mu) if lin else
                                                _gradient(px, py, pz, r0, thd, thdd, mu))
                co[st, q, 7] = 2.0 * thd
                co[st, q, 8], co[st, q, 9] = u0 * mi * mi, u1 * mi * mi
                co[st, q, 10], co[st, q, 11] = u2 * mi * mi, mi
        x[0], x[1], x[2], x[3], x[4], x[5] = x0 + b0, x1 + b1, x2 + b2, x3 + b3, x4 + b4, x5 + b5
        m += bm
    return m


@njit(nogil=True, cache=True, inline="always")
def _mass_terms(k: int, st: int, h: float, cm: np.ndarray, L: np.ndarray, u: np.ndarray,
                co: np.ndarray, dm: np.ndarray, dkm: np.ndarray, bq: np.ndarray) -> None:
    """The state-free part of step st's derivatives: per stage q, bq[q] (3, nc) = the
    velocity rows' mass coupling -(u/m^2) d m_q / d[X0, U] plus the thrust columns' L_j / m,
    and dkm[q] = d(dm/dt) / dU (-cm L_j u_c / |u|, 0 where |u| = 0 as in the numpy map);
    then dm (nc,), d m / d[X0, U], advanced over the step."""
    nc = dm.shape[0]
    for q in range(4):
        a = _CQ[q] * h
        cmq = cm[k, st, q]
        for c in range(nc):
            dmq = dm[c] if q == 0 else dm[c] + a * dkm[q - 1, c]
            for i in range(3):
                bq[q, i, c] = -co[st, q, 8 + i] * dmq
        unq = u[st, q, 3]
        for j in range(L.shape[2]):
            lj = L[st, q, j]
            lm = lj * co[st, q, 11]
            for i in range(3):
                c = 7 + 3 * j + i
                bq[q, i, c] += lm  # d a_i / d U_(j, i) = L_j / m
                dkm[q, c] = -cmq * lj * (u[st, q, i] / unq) if unq > 0.0 else 0.0
    for c in range(7, nc):
        dacc = 0.0
        for q in range(4):
            dacc += _WQ[q] * h * dkm[q, c]
        dm[c] += dacc


@njit(nogil=True, cache=True)
def _derivative_pass(k: int, cm: np.ndarray, h: float, L: np.ndarray, u: np.ndarray,
                     co: np.ndarray, Y: np.ndarray, dm: np.ndarray, dkm: np.ndarray,
                     bq: np.ndarray) -> None:
    """d[r, v] / d[X0, U] (Y, 6 x nc) and d m / d[X0, U] (dm) of element k through its S
    RK4 steps, from the stage data of :func:`_state_pass`; each column of Y through the
    four stages of a step in registers. Position rows of a stage derivative are its
    input's velocity rows ([0 I 0]); velocity rows: the 3x3 gradient on the positions,
    2 theta_dot on the velocities, plus the state-free bq."""
    nc = Y.shape[1]
    Y[:] = 0.0
    dm[:] = 0.0
    dkm[:] = 0.0
    for i in range(6):
        Y[i, i] = 1.0
    dm[6] = 1.0
    for st in range(L.shape[0]):
        _mass_terms(k, st, h, cm, L, u, co, dm, dkm, bq)  # dm: now at the step's end
        for c in range(nc):
            y0, y1, y2, y3, y4, y5 = Y[0, c], Y[1, c], Y[2, c], Y[3, c], Y[4, c], Y[5, c]
            a0 = a1 = a2 = a3 = a4 = a5 = 0.0
            q0, q1, q2, q3, q4, q5 = y0, y1, y2, y3, y4, y5
            k3 = k4 = k5 = 0.0
            for q in range(4):
                if q > 0:
                    a = _CQ[q] * h
                    q0, q1, q2 = y0 + a * q3, y1 + a * q4, y2 + a * q5  # previous stage's
                    q3, q4, q5 = y3 + a * k3, y4 + a * k4, y5 + a * k5
                k3 = (co[st, q, 0] * q0 + co[st, q, 1] * q1 + co[st, q, 2] * q2
                      + co[st, q, 7] * q4 + bq[q, 0, c])
                k4 = (co[st, q, 3] * q0 + co[st, q, 4] * q1 + co[st, q, 5] * q2
                      - co[st, q, 7] * q3 + bq[q, 1, c])
                k5 = co[st, q, 2] * q0 + co[st, q, 5] * q1 + co[st, q, 6] * q2 + bq[q, 2, c]
                wh = _WQ[q] * h
                a0 += wh * q3
                a1 += wh * q4
                a2 += wh * q5
                a3 += wh * k3
                a4 += wh * k4
                a5 += wh * k5
            Y[0, c], Y[1, c], Y[2, c] = y0 + a0, y1 + a1, y2 + a2
            Y[3, c], Y[4, c], Y[5, c] = y3 + a3, y4 + a4, y5 + a5


@njit(nogil=True, cache=True)
def _rk4_nonlinear_kernel(idx: np.ndarray, X0: np.ndarray, U: np.ndarray, ref: np.ndarray,
                          cm: np.ndarray, hs: np.ndarray, L: np.ndarray, mu: float,
                          sens: bool, Xe: np.ndarray, Se: np.ndarray, lin: bool) -> None:
    """RK4 of eq. 4 (``lin``: linearised at the reference) for the elements ``idx``,
    writing X_end into Xe[k] and (``sens``) d X_end / d[X0, U] into Se[k] for every k in
    idx.

    X0 (K, 7) [m, m/s, kg]; U (K, p, 3) nodal thrusts (N); ref (K, S, 4, 3) = (r0,
    theta_dot, theta_ddot) at the stages (m, rad/s, rad/s^2); cm (K, S, 4) (kg/s per N);
    hs (K,) step (s); L (S, 4, p) Lagrange values at the stages; mu (m^3/s^2); Xe (K, 7),
    Se (K, 7, 7 + 3p) outputs (only the rows idx are written).
    """
    S = L.shape[0]
    nc = 7 + 3 * L.shape[2]
    # scratch, per call (not per element)
    x = np.empty(6)
    u = np.empty((S, 4, 4))  # stage thrusts (N) and their norms
    co = np.zeros((S, 4, 12))  # stage coefficients of the velocity rows' derivative
    Y = np.empty((6, nc))  # d [r, v] / d[X0, U]
    dm = np.empty(nc)  # d m / d[X0, U]
    dkm = np.empty((4, nc))  # d (dm/dt) / d[X0, U] at the stages of a step
    bq = np.empty((4, 3, nc))  # state-free terms of the velocity rows' derivative
    for ii in range(idx.shape[0]):
        k = idx[ii]
        h = hs[k]
        m = _state_pass(k, X0, U, ref, cm, h, L, mu, sens, x, u, co, lin)
        for i in range(6):
            Xe[k, i] = x[i]
        Xe[k, 6] = m
        if sens:
            _derivative_pass(k, cm, h, L, u, co, Y, dm, dkm, bq)
            for c in range(nc):
                for i in range(6):
                    Se[k, i, c] = Y[i, c]
                Se[k, 6, c] = dm[c]


def rk4_nonlinear_elements(idx: np.ndarray, X0: np.ndarray, U: np.ndarray, ref: np.ndarray,
                           cm: np.ndarray, hs: np.ndarray, L: np.ndarray, mu: float,
                           sens: bool, Xe: np.ndarray, Se: np.ndarray | None,
                           linearised: bool = False) -> None:
    """RK4 of eq. 4 with exact sensitivities for the elements ``idx`` (indices into the
    K elements), into the preallocated Xe (K, 7) and Se (K, 7, 7 + 3p) (float64,
    C-contiguous; Se unused unless ``sens``). Inputs as in :func:`_rk4_nonlinear_kernel`
    (made float64 / int64 C-contiguous: one compiled specialisation, no copy when they
    are already). Releases the GIL while it runs. ``linearised``: eq. 4 linearised at the
    reference (the nonlinear model's warm start; the same RK4 as the precomputed RK4
    matrices of the linear models, equal to them to round-off, tested).
    """
    c = np.ascontiguousarray
    _rk4_nonlinear_kernel(c(idx, dtype=np.int64), c(X0, dtype=float), c(U, dtype=float),
                          c(ref, dtype=float), c(cm, dtype=float), c(hs, dtype=float),
                          c(L, dtype=float), float(mu), bool(sens), Xe,
                          Se if Se is not None else _NO_SENS, bool(linearised))


_NO_SENS = np.zeros((1, 7, 1))


# ---- J2 (model: nonlinear, j2: true) --------------------------------------------------------
# A separate kernel (the functions above are untouched: j2 = false keeps its bits). The
# chaser's relative dynamics in the LVLH frame of the J2-perturbed reference (frame data per
# stage, tasks.orbit.dynamics.J2Reference.frame_data: |r|, R, r, a_J2(r), w, w_dot):
#   rho'' = R^T [g(r + R rho) - g(r)] - 2 w x rho' - w_dot x rho - w x (w x rho) + u/m,
# g = point mass + J2. The point-mass part of the difference is rotation invariant: it is
# eq. 4's differential gravity with r0 = |r| (no cancellation, as _accel); the J2 part
# (~1e-3 of it) is the plain difference R^T [a_J2(r + R rho) - a_J2(r)].


@njit(nogil=True, cache=True)
def _j2_accel(kj: float, x: float, y: float, z: float) -> tuple[float, float, float]:
    """J2 part of the gravity (m/s^2) at ECI (x, y, z) (m), kj = 3/2 mu J2 R_E^2."""
    r2 = x * x + y * y + z * z
    f = -kj / (r2 * r2 * math.sqrt(r2))
    z2 = 5.0 * z * z / r2
    return f * (1.0 - z2) * x, f * (1.0 - z2) * y, f * (3.0 - z2) * z


@njit(nogil=True, cache=True)
def _accel_j2(px: float, py: float, pz: float, vx: float, vy: float, vz: float, mi: float,
              u0: float, u1: float, u2: float, f: np.ndarray, mu: float,
              kj: float) -> tuple[float, float, float]:
    """d rho'/dt (m/s^2) in the LVLH frame of the J2 reference (f: one stage's frame data)."""
    r0 = f[0]
    wg = (2.0 * r0 * px + (px * px + py * py + pz * pz)) / (r0 * r0)
    sg = math.expm1(-1.5 * math.log1p(wg))
    kg = -mu / (r0 * r0 * r0)
    gx = kg * (px + sg * (r0 + px))
    gy = kg * (1.0 + sg) * py
    gz = kg * (1.0 + sg) * pz
    if kj != 0.0:
        rx = f[10] + f[1] * px + f[2] * py + f[3] * pz
        ry = f[11] + f[4] * px + f[5] * py + f[6] * pz
        rz = f[12] + f[7] * px + f[8] * py + f[9] * pz
        jx, jy, jz = _j2_accel(kj, rx, ry, rz)
        jx -= f[13]
        jy -= f[14]
        jz -= f[15]
        gx += f[1] * jx + f[4] * jy + f[7] * jz
        gy += f[2] * jx + f[5] * jy + f[8] * jz
        gz += f[3] * jx + f[6] * jy + f[9] * jz
    wx, wy, wz = f[16], f[17], f[18]
    dx, dy, dz = f[19], f[20], f[21]
    wr = wx * px + wy * py + wz * pz
    w2 = wx * wx + wy * wy + wz * wz
    return (gx - 2.0 * (wy * vz - wz * vy) - (dy * pz - dz * py) - wx * wr + w2 * px + u0 * mi,
            gy - 2.0 * (wz * vx - wx * vz) - (dz * px - dx * pz) - wy * wr + w2 * py + u1 * mi,
            gz - 2.0 * (wx * vy - wy * vx) - (dx * py - dy * px) - wz * wr + w2 * pz + u2 * mi)


@njit(nogil=True, cache=True)
def _gradient_j2(px: float, py: float, pz: float, f: np.ndarray, mu: float, kj: float,
                 out: np.ndarray, T: np.ndarray) -> None:
    """d(d rho'/dt)/d rho (1/s^2) into out (3, 3): the point-mass gradient in LVLH, the J2
    gradient R^T G_J2 R (T: 3x3 scratch) and the frame terms -[w_dot]x - w w^T + |w|^2 I."""
    r0 = f[0]
    Rx = r0 + px
    rho2 = Rx * Rx + py * py + pz * pz
    i3 = mu / (rho2 * math.sqrt(rho2))
    f5 = 3.0 * i3 / rho2
    out[0, 0] = f5 * Rx * Rx - i3
    out[0, 1] = out[1, 0] = f5 * Rx * py
    out[0, 2] = out[2, 0] = f5 * Rx * pz
    out[1, 1] = f5 * py * py - i3
    out[1, 2] = out[2, 1] = f5 * py * pz
    out[2, 2] = f5 * pz * pz - i3
    if kj != 0.0:
        x = f[10] + f[1] * px + f[2] * py + f[3] * pz
        y = f[11] + f[4] * px + f[5] * py + f[6] * pz
        z = f[12] + f[7] * px + f[8] * py + f[9] * pz
        r2 = x * x + y * y + z * z
        i5 = 1.0 / (r2 * r2 * math.sqrt(r2))
        i7 = i5 / r2
        F = i5 - 5.0 * z * z * i7
        c1 = 35.0 * z * z * i7 / r2 - 5.0 * i7
        d0, d1, d2 = c1 * x, c1 * y, c1 * z - 10.0 * z * i7
        # G (symmetric) times R, G_ij = -kj (F d_ij + x_i dF_j + 2 d_iz (d_jz i5 - 5 z i7 x_j))
        g00 = -kj * (F + x * d0)
        g01 = -kj * (x * d1)
        g02 = -kj * (x * d2)
        g11 = -kj * (F + y * d1)
        g12 = -kj * (y * d2)
        g22 = -kj * (F + z * d2 + 2.0 * (i5 - 5.0 * z * z * i7))
        for b in range(3):
            R0, R1, R2 = f[1 + b], f[4 + b], f[7 + b]
            T[0, b] = g00 * R0 + g01 * R1 + g02 * R2
            T[1, b] = g01 * R0 + g11 * R1 + g12 * R2
            T[2, b] = g02 * R0 + g12 * R1 + g22 * R2
        for a in range(3):
            for b in range(3):
                out[a, b] += f[1 + a] * T[0, b] + f[4 + a] * T[1, b] + f[7 + a] * T[2, b]
    wx, wy, wz = f[16], f[17], f[18]
    dx, dy, dz = f[19], f[20], f[21]
    w2 = wx * wx + wy * wy + wz * wz
    out[0, 0] += w2 - wx * wx
    out[0, 1] += dz - wx * wy
    out[0, 2] += -dy - wx * wz
    out[1, 0] += -dz - wy * wx
    out[1, 1] += w2 - wy * wy
    out[1, 2] += dx - wy * wz
    out[2, 0] += dy - wz * wx
    out[2, 1] += -dx - wz * wy
    out[2, 2] += w2 - wz * wz


@njit(nogil=True, cache=True)
def _state_pass_j2(k: int, X0: np.ndarray, U: np.ndarray, fr: np.ndarray, cm: np.ndarray,
                   h: float, L: np.ndarray, mu: float, kj: float, sens: bool, x: np.ndarray,
                   u: np.ndarray, co: np.ndarray, G: np.ndarray, T: np.ndarray) -> float:
    """As :func:`_state_pass` for the J2 dynamics; co (S, 4, 16): d(d rho'/dt)/d rho
    row-major entries 0-7 and 12 (entry 8), u/m^2 (8-10), 1/m (11) (the layout
    :func:`_mass_terms` reads), w (13-15)."""
    for i in range(6):
        x[i] = X0[k, i]
    m = X0[k, 6]
    p = L.shape[2]
    for st in range(L.shape[0]):
        x0, x1, x2, x3, x4, x5 = x[0], x[1], x[2], x[3], x[4], x[5]
        b0 = b1 = b2 = b3 = b4 = b5 = bm = 0.0
        k0 = k1 = k2 = k3 = k4 = k5 = km = 0.0
        for q in range(4):
            a = _CQ[q] * h
            px, py, pz = x0 + a * k0, x1 + a * k1, x2 + a * k2
            vx, vy, vz = x3 + a * k3, x4 + a * k4, x5 + a * k5
            mi = 1.0 / (m + a * km)
            u0 = u1 = u2 = 0.0
            for j in range(p):
                lj = L[st, q, j]
                u0 += lj * U[k, j, 0]
                u1 += lj * U[k, j, 1]
                u2 += lj * U[k, j, 2]
            un = math.sqrt(u0 * u0 + u1 * u1 + u2 * u2)
            u[st, q, 0], u[st, q, 1], u[st, q, 2], u[st, q, 3] = u0, u1, u2, un
            f = fr[k, st, q]
            k0, k1, k2 = vx, vy, vz
            k3, k4, k5 = _accel_j2(px, py, pz, vx, vy, vz, mi, u0, u1, u2, f, mu, kj)
            km = -cm[k, st, q] * un
            wh = _WQ[q] * h
            b0 += wh * k0
            b1 += wh * k1
            b2 += wh * k2
            b3 += wh * k3
            b4 += wh * k4
            b5 += wh * k5
            bm += wh * km
            if sens:
                _gradient_j2(px, py, pz, f, mu, kj, G, T)
                c = co[st, q]
                c[0], c[1], c[2], c[3] = G[0, 0], G[0, 1], G[0, 2], G[1, 0]
                c[4], c[5], c[6], c[7], c[12] = G[1, 1], G[1, 2], G[2, 0], G[2, 1], G[2, 2]
                c[8], c[9], c[10], c[11] = u0 * mi * mi, u1 * mi * mi, u2 * mi * mi, mi
                c[13], c[14], c[15] = f[16], f[17], f[18]
        x[0], x[1], x[2], x[3], x[4], x[5] = x0 + b0, x1 + b1, x2 + b2, x3 + b3, x4 + b4, x5 + b5
        m += bm
    return m


@njit(nogil=True, cache=True)
def _derivative_pass_j2(k: int, cm: np.ndarray, h: float, L: np.ndarray, u: np.ndarray,
                        co: np.ndarray, Y: np.ndarray, dm: np.ndarray, dkm: np.ndarray,
                        bq: np.ndarray) -> None:
    """As :func:`_derivative_pass` for the J2 dynamics: velocity rows of a stage
    derivative are the full 3x3 gradient on the positions and -2 [w]x on the velocities."""
    nc = Y.shape[1]
    Y[:] = 0.0
    dm[:] = 0.0
    dkm[:] = 0.0
    for i in range(6):
        Y[i, i] = 1.0
    dm[6] = 1.0
    for st in range(L.shape[0]):
        _mass_terms(k, st, h, cm, L, u, co, dm, dkm, bq)
        for c in range(nc):
            y0, y1, y2, y3, y4, y5 = Y[0, c], Y[1, c], Y[2, c], Y[3, c], Y[4, c], Y[5, c]
            a0 = a1 = a2 = a3 = a4 = a5 = 0.0
            q0, q1, q2, q3, q4, q5 = y0, y1, y2, y3, y4, y5
            k3 = k4 = k5 = 0.0
            for q in range(4):
                if q > 0:
                    a = _CQ[q] * h
                    q0, q1, q2 = y0 + a * q3, y1 + a * q4, y2 + a * q5
                    q3, q4, q5 = y3 + a * k3, y4 + a * k4, y5 + a * k5
                g = co[st, q]
                w0, w1, w2 = 2.0 * g[13], 2.0 * g[14], 2.0 * g[15]
                k3 = (g[0] * q0 + g[1] * q1 + g[2] * q2 + w2 * q4 - w1 * q5 + bq[q, 0, c])
                k4 = (g[3] * q0 + g[4] * q1 + g[5] * q2 - w2 * q3 + w0 * q5 + bq[q, 1, c])
                k5 = (g[6] * q0 + g[7] * q1 + g[12] * q2 + w1 * q3 - w0 * q4 + bq[q, 2, c])
                wh = _WQ[q] * h
                a0 += wh * q3
                a1 += wh * q4
                a2 += wh * q5
                a3 += wh * k3
                a4 += wh * k4
                a5 += wh * k5
            Y[0, c], Y[1, c], Y[2, c] = y0 + a0, y1 + a1, y2 + a2
            Y[3, c], Y[4, c], Y[5, c] = y3 + a3, y4 + a4, y5 + a5


@njit(nogil=True, cache=True)
def _rk4_j2_kernel(idx: np.ndarray, X0: np.ndarray, U: np.ndarray, fr: np.ndarray,
                   cm: np.ndarray, hs: np.ndarray, L: np.ndarray, mu: float, kj: float,
                   sens: bool, Xe: np.ndarray, Se: np.ndarray) -> None:
    """As :func:`_rk4_nonlinear_kernel` for the J2 dynamics: fr (K, S, 4, 22) the frame
    data at the stages (J2Reference.frame_data), kj = 3/2 mu J2 R_E^2 (m^5/s^2)."""
    S = L.shape[0]
    nc = 7 + 3 * L.shape[2]
    x = np.empty(6)
    u = np.empty((S, 4, 4))
    co = np.zeros((S, 4, 16))
    G = np.empty((3, 3))
    T = np.empty((3, 3))
    Y = np.empty((6, nc))
    dm = np.empty(nc)
    dkm = np.empty((4, nc))
    bq = np.empty((4, 3, nc))
    for ii in range(idx.shape[0]):
        k = idx[ii]
        h = hs[k]
        m = _state_pass_j2(k, X0, U, fr, cm, h, L, mu, kj, sens, x, u, co, G, T)
        for i in range(6):
            Xe[k, i] = x[i]
        Xe[k, 6] = m
        if sens:
            _derivative_pass_j2(k, cm, h, L, u, co, Y, dm, dkm, bq)
            for c in range(nc):
                for i in range(6):
                    Se[k, i, c] = Y[i, c]
                Se[k, 6, c] = dm[c]


def rk4_j2_elements(idx: np.ndarray, X0: np.ndarray, U: np.ndarray, fr: np.ndarray,
                    cm: np.ndarray, hs: np.ndarray, L: np.ndarray, mu: float, kj: float,
                    sens: bool, Xe: np.ndarray, Se: np.ndarray | None) -> None:
    """RK4 of the J2 relative dynamics with exact sensitivities for the elements ``idx``
    (as :func:`rk4_nonlinear_elements`, with the frame data fr (K, S, 4, 22) instead of
    ref and the J2 factor kj = 3/2 mu J2 R_E^2 in m^5/s^2). Releases the GIL."""
    c = np.ascontiguousarray
    _rk4_j2_kernel(c(idx, dtype=np.int64), c(X0, dtype=float), c(U, dtype=float),
                   c(fr, dtype=float), c(cm, dtype=float), c(hs, dtype=float),
                   c(L, dtype=float), float(mu), float(kj), bool(sens), Xe,
                   Se if Se is not None else _NO_SENS)
