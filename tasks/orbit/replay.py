"""The high-accuracy replays of a transfer's control (DOP853, Hairer and Wanner's code as
``scipy.integrate.ode`` wraps it), with compiled right-hand sides (numba).

The replays check the transcription independently of it: a different integrator (adaptive
DOP853 instead of fixed RK4), in time, with the reference true anomaly carried as a state
(eq. 4 and its linearisation, :func:`replay_eq4`) or with both spacecraft in the inertial
frame (J2, :func:`replay_j2`). Their right-hand sides are the formulas of
``dynamics.nonlinear_rhs``, ``dynamics.linearised_rhs`` and ``dynamics.gravity_j2``,
written out once more as scalar code so that one call costs about a microsecond instead of
about a hundred (tests/tasks/orbit/test_replay.py compares them to those functions).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from scipy.integrate import ode, solve_ivp

# block kinds of the eq. 4 replay state (8 states each: r, v, theta, m)
NONLINEAR, LINEARISED = 0, 1


@njit(cache=True)
def _thrust(nodes: np.ndarray, Uk: np.ndarray, sg: float, u: np.ndarray) -> None:
    """u (3,) = the element's Lagrange polynomial through ``nodes`` (values Uk (p, 3), N)
    at the element coordinate sg in [-1, 1] (eq. 27)."""
    u[0] = u[1] = u[2] = 0.0
    p = nodes.shape[0]
    for j in range(p):
        L = 1.0
        for k in range(p):
            if k != j:
                L *= (sg - nodes[k]) / (nodes[j] - nodes[k])
        for c in range(3):
            u[c] += L * Uk[j, c]


@njit(cache=True)
def eq4_rhs(t: float, y: np.ndarray, kinds: np.ndarray, nodes: np.ndarray, Uk: np.ndarray,
            b0: float, hk: float, in_anomaly: bool, p: float, e: float, h: float, mu: float,
            isp_g0: float) -> np.ndarray:
    """d/dt of the eq. 4 replay state: one block of 8 ([r (m), v (m/s), theta (rad), m (kg)])
    per entry of ``kinds`` (NONLINEAR: eq. 4; LINEARISED: eq. 4 linearised at the
    reference), each flown with the element's thrust. The element spans [b0, b0 + hk] in the
    control's variable: time (s), or the block's own true anomaly with ``in_anomaly`` (LTV).
    Reference orbit: semi-latus rectum p (m), eccentricity e, angular momentum h (m^2/s)."""
    out = np.empty(y.shape[0])
    u = np.empty(3)
    for b in range(kinds.shape[0]):
        o = 8 * b
        x, yy, z = y[o], y[o + 1], y[o + 2]
        vx, vy, vz = y[o + 3], y[o + 4], y[o + 5]
        th, m = y[o + 6], y[o + 7]
        s = th if in_anomaly else t
        _thrust(nodes, Uk, 2.0 * (s - b0) / hk - 1.0, u)
        r0 = p / (1.0 + e * math.cos(th))
        thd = h / (r0 * r0)
        thdd = -2.0 * (mu / h * e * math.sin(th)) * thd / r0
        thd2 = thd * thd
        kg = -mu / (r0 * r0 * r0)
        if kinds[b] == NONLINEAR:  # differential gravity without the cancellation
            q = (2.0 * r0 * x + (x * x + yy * yy + z * z)) / (r0 * r0)
            sq = math.expm1(-1.5 * math.log1p(q))
            gx = kg * (x + sq * (r0 + x))
            gy = kg * (1.0 + sq) * yy
            gz = kg * (1.0 + sq) * z
        else:
            gx, gy, gz = -2.0 * kg * x, kg * yy, kg * z
        out[o], out[o + 1], out[o + 2] = vx, vy, vz
        out[o + 3] = 2.0 * thd * vy + thdd * yy + thd2 * x + gx + u[0] / m
        out[o + 4] = -2.0 * thd * vx - thdd * x + thd2 * yy + gy + u[1] / m
        out[o + 5] = gz + u[2] / m
        out[o + 6] = thd
        out[o + 7] = -math.sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]) / isp_g0
    return out


@njit(cache=True)
def _gravity_j2(mu: float, k: float, rx: float, ry: float, rz: float,
                g: np.ndarray) -> None:
    """g (3,) = point-mass + J2 gravity (m/s^2) at the ECI position r (m); k = mu J2 R_E^2
    (3/2), as dynamics.gravity_j2."""
    r2 = rx * rx + ry * ry + rz * rz
    rn = math.sqrt(r2)
    pm = -mu / (r2 * rn)
    z2 = rz * rz / r2
    f = -k / (r2 * r2 * rn)
    g[0] = pm * rx + f * (1.0 - 5.0 * z2) * rx
    g[1] = pm * ry + f * (1.0 - 5.0 * z2) * ry
    g[2] = pm * rz + f * (3.0 - 5.0 * z2) * rz


@njit(cache=True)
def j2_rhs(t: float, z: np.ndarray, nodes: np.ndarray, Uk: np.ndarray, b0: float,
           hk: float, mu: float, k: float, isp_g0: float, scale: np.ndarray) -> np.ndarray:
    """d/dt of z = y / scale, y = [reference r, v; chaser r, v; chaser m] (ECI, m, m/s, kg)
    under point-mass + J2 gravity, the chaser thrust given in the reference's LVLH frame
    (x along r, z along r x v) and rotated to ECI; the element spans [b0, b0 + hk] s.
    (``scale`` (13,): the units of z, so that one absolute tolerance on z is a tolerance
    per component on y; ones for y itself.)"""
    y = z * scale
    out = np.empty(13)
    u = np.empty(3)
    g = np.empty(3)
    _thrust(nodes, Uk, 2.0 * (t - b0) / hk - 1.0, u)
    rx, ry, rz, vx, vy, vz = y[0], y[1], y[2], y[3], y[4], y[5]
    rn = math.sqrt(rx * rx + ry * ry + rz * rz)
    ex0, ex1, ex2 = rx / rn, ry / rn, rz / rn
    h0, h1, h2 = ry * vz - rz * vy, rz * vx - rx * vz, rx * vy - ry * vx
    hn = math.sqrt(h0 * h0 + h1 * h1 + h2 * h2)
    ez0, ez1, ez2 = h0 / hn, h1 / hn, h2 / hn
    ey0, ey1, ey2 = ez1 * ex2 - ez2 * ex1, ez2 * ex0 - ez0 * ex2, ez0 * ex1 - ez1 * ex0
    mi = 1.0 / y[12]
    out[0], out[1], out[2] = vx, vy, vz
    _gravity_j2(mu, k, rx, ry, rz, g)
    out[3], out[4], out[5] = g[0], g[1], g[2]
    out[6], out[7], out[8] = y[9], y[10], y[11]
    _gravity_j2(mu, k, y[6], y[7], y[8], g)
    out[9] = g[0] + (u[0] * ex0 + u[1] * ey0 + u[2] * ez0) * mi
    out[10] = g[1] + (u[0] * ex1 + u[1] * ey1 + u[2] * ez1) * mi
    out[11] = g[2] + (u[0] * ex2 + u[1] * ey2 + u[2] * ez2) * mi
    out[12] = -math.sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]) / isp_g0
    return out / scale


MAX_STEPS = 1_000_000  # DOP853 steps per element before a replay counts as failed


_DOP853_CODES = {-1: "input is not consistent", -2: "more steps needed than MAX_STEPS",
                 -3: "step size became too small", -4: "problem is probably stiff"}


class ReplayError(RuntimeError):
    """A replay's integration did not reach the end of an element."""


def _fly(rhs: object, y0: np.ndarray, t_bounds: np.ndarray, bounds: np.ndarray,
         widths: np.ndarray, U: np.ndarray, head: tuple, tail: tuple, rtol: float,
         atol: float) -> np.ndarray:
    """DOP853 through the elements in turn (the control is only piecewise smooth): element k
    spans [t_bounds[k], t_bounds[k+1]] in time (s), starts at bounds[k] and is widths[k]
    long in the control's variable; ``rhs(t, y, *head, U[k], bounds[k], widths[k], *tail)``.
    Returns the final state; raises ReplayError if an element's integration fails.

    The integrator is Hairer and Wanner's DOP853 as scipy wraps it
    (``scipy.integrate.ode``): its step loop is compiled, where solve_ivp's DOP853 steps in
    Python, which made the replay of a 64-element transfer about 4x slower for the same
    method and tolerances (tests/benchmarks/bench_orbit.py, replay).
    """
    y = np.asarray(y0, dtype=float)
    r = ode(rhs).set_integrator("dop853", rtol=rtol, atol=atol, nsteps=MAX_STEPS)
    for k in range(len(bounds) - 1):
        args = (*head, np.ascontiguousarray(U[k]), float(bounds[k]), float(widths[k]), *tail)
        r.set_initial_value(y, float(t_bounds[k])).set_f_params(*args)
        y = r.integrate(float(t_bounds[k + 1]))
        if not r.successful():
            code = r.get_return_code()
            raise ReplayError(f"DOP853 replay stopped in element {k} of {len(bounds) - 1} "
                              f"at t = {r.t:.9g} s (return code {code}: "
                              f"{_DOP853_CODES.get(code, 'unknown')})")
    return y


def fly_solve_ivp(rhs: object, y0: np.ndarray, t_bounds: np.ndarray, bounds: np.ndarray,
                  widths: np.ndarray, U: np.ndarray, head: tuple, tail: tuple, rtol: float,
                  atol: float | np.ndarray) -> np.ndarray:
    """:func:`_fly` with solve_ivp's DOP853 (its step loop in Python; ``atol`` may be per
    component), as the replays ran until 2026-12-15: the reference the compiled step loop
    is tested (tests/tasks/orbit/test_replay.py) and benchmarked (bench_orbit.py) against."""
    y = np.asarray(y0, dtype=float)
    for k in range(len(bounds) - 1):
        args = (*head, np.ascontiguousarray(U[k]), float(bounds[k]), float(widths[k]), *tail)
        y = solve_ivp(rhs, (t_bounds[k], t_bounds[k + 1]), y, method="DOP853", rtol=rtol,
                      atol=atol, args=args).y[:, -1]
    return y


def replay_eq4(y0: np.ndarray, kinds: tuple[int, ...], bounds: np.ndarray, widths: np.ndarray,
               t_bounds: np.ndarray, nodes: np.ndarray, U: np.ndarray, in_anomaly: bool,
               ref: object, isp_g0: float, rtol: float, atol: float) -> np.ndarray:
    """Fly the blocks of ``kinds`` (initial state y0, 8 per block, :func:`eq4_rhs`) through
    the elements (:func:`_fly`; ``bounds``, ``widths`` in the control's variable, time or
    true anomaly). ``ref`` is a dynamics.ReferenceOrbit. Returns the final state."""
    head = (np.asarray(kinds, dtype=np.int64), np.ascontiguousarray(nodes, dtype=float))
    tail = (in_anomaly, ref.p, ref.e, ref.h, ref.mu, isp_g0)  # type: ignore[attr-defined]
    return _fly(eq4_rhs, y0, t_bounds, bounds, widths, U, head, tail, rtol, atol)


def replay_j2(y0: np.ndarray, bounds: np.ndarray, widths: np.ndarray, nodes: np.ndarray,
              U: np.ndarray, mu: float, k: float, isp_g0: float, rtol: float,
              atol: np.ndarray) -> np.ndarray:
    """Fly the inertial J2 state (:func:`j2_rhs`) through the elements (:func:`_fly`; the
    element bounds are times, s) with the absolute tolerance ``atol`` (13,) per component;
    returns the final state.

    The integrator takes one absolute tolerance, so it flies z = y / (atol / min(atol))
    with atol min(atol): the same error test, component by component."""
    atol = np.asarray(atol, dtype=float)
    scale = atol / atol.min()
    z = _fly(j2_rhs, np.asarray(y0, dtype=float) / scale, bounds, bounds, widths, U,
             (np.ascontiguousarray(nodes, dtype=float),), (mu, k, isp_g0, scale), rtol,
             float(atol.min()))
    return z * scale
