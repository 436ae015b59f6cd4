"""Relative orbital dynamics of the seed paper (section 2).

State convention: ``[x, y, z, vx, vy, vz]`` in the rotating local frame of fig. 1
(x radial, y along-track, z orbit normal). For the Clohessy-Wiltshire (CW) model the
independent variable is time t (s) and velocities are in m/s. For the eccentric-reference
linear time-varying (LTV) model of eq. 10 the independent variable is the true anomaly
theta (rad) and "velocities" are derivatives with respect to theta (m/rad).

All functions take and return SI units (m, s, rad, kg, N).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from scipy.integrate import solve_ivp
from scipy.linalg import expm
from scipy.optimize import minimize, newton

MU_EARTH = 3.986004418e14  # m^3/s^2, Earth gravitational parameter (EGM96/WGS84 value)
G0 = 9.80665  # m/s^2, standard gravity used in the rocket equation (eq. 14-15)


# --------------------------------------------------------------------------------------
# reference orbit (Table I)
# --------------------------------------------------------------------------------------
@dataclass(frozen=True)
class ReferenceOrbit:
    """Keplerian reference orbit of the frame origin: semi-major axis a (m), eccentricity e."""

    a: float
    e: float
    mu: float = MU_EARTH

    @property
    def p(self) -> float:
        """Semi-latus rectum (m)."""
        return self.a * (1.0 - self.e**2)

    @property
    def h(self) -> float:
        """Specific angular momentum (m^2/s)."""
        return float(np.sqrt(self.mu * self.p))

    @property
    def n(self) -> float:
        """Mean motion (rad/s)."""
        return float(np.sqrt(self.mu / self.a**3))

    @property
    def period(self) -> float:
        """Orbital period (s)."""
        return 2.0 * np.pi / self.n

    def radius(self, theta: np.ndarray | float) -> np.ndarray:
        """Orbit radius r0 (m) at true anomaly theta (rad)."""
        return self.p / (1.0 + self.e * np.cos(theta))

    def theta_dot(self, theta: np.ndarray | float) -> np.ndarray:
        """d theta / dt (rad/s) at true anomaly theta."""
        return self.h / self.radius(theta) ** 2

    def r_dot(self, theta: np.ndarray | float) -> np.ndarray:
        """d r0 / dt (m/s) at true anomaly theta."""
        return self.mu / self.h * self.e * np.sin(theta)

    def time_of(self, theta: np.ndarray | float) -> np.ndarray:
        """Time since pericentre (s) at true anomaly theta (rad), continuous over revolutions."""
        th = np.asarray(theta, dtype=float)
        revs = np.floor((th + np.pi) / (2.0 * np.pi))
        thw = th - 2.0 * np.pi * revs  # in [-pi, pi)
        E = 2.0 * np.arctan(np.sqrt((1.0 - self.e) / (1.0 + self.e)) * np.tan(thw / 2.0))
        M = E - self.e * np.sin(E)
        return (M + 2.0 * np.pi * revs) / self.n

    def theta_of(self, t: np.ndarray | float) -> np.ndarray:
        """True anomaly (rad, continuous) at time t (s) since pericentre (Kepler's equation)."""
        M = self.n * np.asarray(t, dtype=float)
        revs = np.floor((M + np.pi) / (2.0 * np.pi))
        Mw = M - 2.0 * np.pi * revs
        E = newton(lambda E: E - self.e * np.sin(E) - Mw, Mw,
                   fprime=lambda E: 1.0 - self.e * np.cos(E), tol=1e-14, maxiter=100)
        th = 2.0 * np.arctan(np.sqrt((1.0 + self.e) / (1.0 - self.e)) * np.tan(E / 2.0))
        return th + 2.0 * np.pi * revs


# --------------------------------------------------------------------------------------
# Clohessy-Wiltshire (eq. 5-8)
# --------------------------------------------------------------------------------------
def cw_matrix(n: float) -> np.ndarray:
    """State matrix A (6x6, 1/s) of the CW equations (eq. 5), dX/dt = A X + [0; a]."""
    A = np.zeros((6, 6))
    A[:3, 3:] = np.eye(3)
    A[3, 0] = 3.0 * n * n
    A[3, 4] = 2.0 * n
    A[4, 3] = -2.0 * n
    A[5, 2] = -n * n
    return A


def cw_closed_form(x0: np.ndarray, n: float, t: np.ndarray | float) -> np.ndarray:
    """Free CW motion (eq. 6 and its time derivative) from state x0 at t=0; (len(t), 6)."""
    t = np.atleast_1d(np.asarray(t, dtype=float))
    X, Y, Z, XD, YD, ZD = np.asarray(x0, dtype=float)
    s, c = np.sin(n * t), np.cos(n * t)
    x = XD / n * s - (2 * YD / n + 3 * X) * c + (2 * YD / n + 4 * X)
    y = (2 * XD / n * c + (4 * YD / n + 6 * X) * s + (Y - 2 * XD / n)
         - (3 * YD + 6 * n * X) * t)
    z = Z * c + ZD / n * s
    vx = XD * c + (2 * YD + 3 * n * X) * s
    vy = -2 * XD * s + (4 * YD + 6 * n * X) * c - (3 * YD + 6 * n * X)
    vz = -Z * n * s + ZD * c
    return np.stack([x, y, z, vx, vy, vz], axis=-1)


def cw_bounded_centred_state(n: float, rho: float, incl: float) -> np.ndarray:
    """CW state (m, m/s) at phase 0 of the centred bounded relative orbit.

    The orbit has radial amplitude ``rho`` (m), along-track amplitude 2 rho, and its plane
    contains the along-track axis, tilted by ``incl`` (rad) from the orbital plane:
    z(t) = tan(incl) x(t). At phase 0: x = rho, vx = 0, y = 0, z = rho tan(incl), vz = 0;
    vy = -2 n x (eq. 7, no secular drift) and 2 vx - n y = 0 (eq. 8, centred).
    """
    x, vx, z = rho, 0.0, rho * np.tan(incl)
    vy = -2.0 * n * x  # eq. 7
    y = 2.0 * vx / n  # eq. 8
    return np.array([x, y, z, vx, vy, 0.0])


SIZE_MEASURES = ("radial_amplitude", "along_track_amplitude", "ground_projection_radius")


def cw_amplitudes(rho: float, incl: float, measure: str) -> tuple[float, float]:
    """Radial and cross-track amplitudes (a_x, a_z) in m of a centred CW relative orbit.

    ``measure`` says what the size ``rho`` (m) is: ``radial_amplitude`` (a_x = rho),
    ``along_track_amplitude`` (the along-track semi-axis 2 a_x = rho), both with the plane
    tilted by ``incl`` (rad) about the along-track axis (a_z = a_x tan(incl)), or
    ``ground_projection_radius`` (the projection on the local horizontal y-z plane, fig. 2,
    is a circle of radius rho: along-track 2 a_x = rho and cross-track a_z = rho; ``incl``
    does not apply).
    """
    if measure == "radial_amplitude":
        return rho, rho * np.tan(incl)
    if measure == "along_track_amplitude":
        return 0.5 * rho, 0.5 * rho * np.tan(incl)
    if measure == "ground_projection_radius":
        return 0.5 * rho, rho
    raise ValueError(f"size_measure={measure!r}: allowed {SIZE_MEASURES}")


def cw_relative_orbit_state(n: float, rho: float, incl: float,
                            measure: str = "radial_amplitude",
                            phase: float = 0.0) -> np.ndarray:
    """CW state (m, m/s) at phase ``phase`` (rad) of a centred bounded relative orbit.

    x = a_x cos(a), y = -2 a_x sin(a), z = a_z cos(a) with a = phase + n t and the
    amplitudes of :func:`cw_amplitudes`: eq. 7 (no drift) and eq. 8 (centred) hold at
    every phase. Phase 0 is the radial maximum (x = a_x, y = 0).
    """
    ax, az = cw_amplitudes(rho, incl, measure)
    c, s = np.cos(phase), np.sin(phase)
    return np.array([ax * c, -2.0 * ax * s, az * c, -ax * n * s, -2.0 * ax * n * c,
                     -az * n * s])


def cw_drift_rate(x0: np.ndarray, n: float) -> float:
    """Along-track secular drift (m/s) of eq. 6: -(3 vy0 + 6 n x0); zero iff eq. 7 holds."""
    return float(-(3.0 * x0[4] + 6.0 * n * x0[0]))


# --------------------------------------------------------------------------------------
# eccentric reference, true anomaly as independent variable (eq. 9-13)
# --------------------------------------------------------------------------------------
def ltv_matrix(e: float, theta: np.ndarray | float) -> np.ndarray:
    """State matrix A(theta) (..., 6, 6) of eq. 10: dX/dtheta = A X, X = [r, r']."""
    th = np.asarray(theta, dtype=float)
    k = 1.0 + e * np.cos(th)
    s = 2.0 * e * np.sin(th) / k
    A = np.zeros(th.shape + (6, 6))
    A[..., 0, 3] = A[..., 1, 4] = A[..., 2, 5] = 1.0
    # velocity block (first matrix of eq. 10)
    A[..., 3, 3] = s
    A[..., 3, 4] = 2.0
    A[..., 4, 3] = -2.0
    A[..., 4, 4] = s
    A[..., 5, 5] = s
    # position block (second matrix of eq. 10)
    A[..., 3, 0] = (3.0 + e * np.cos(th)) / k
    A[..., 3, 1] = -s
    A[..., 4, 0] = s
    A[..., 4, 1] = e * np.cos(th) / k
    A[..., 5, 2] = -1.0 / k
    return A


def ltv_stm(e: float, theta0: float, theta1: float, rtol: float = 1e-12) -> np.ndarray:
    """Transition matrix (6x6) of eq. 10 from theta0 to theta1 (scipy DOP853)."""
    def rhs(th: float, y: np.ndarray) -> np.ndarray:
        return (ltv_matrix(e, th) @ y.reshape(6, 6)).ravel()

    sol = solve_ivp(rhs, (theta0, theta1), np.eye(6).ravel(), method="DOP853",
                    rtol=rtol, atol=1e-14)
    return sol.y[:, -1].reshape(6, 6)


def ltv_stm_at(e: float, thetas: np.ndarray, rtol: float = 1e-12) -> np.ndarray:
    """Transition matrices (len(thetas), 6, 6) of eq. 10 from thetas[0] to each theta.

    One DOP853 run through all the (increasing) thetas instead of one run per interval.
    """
    thetas = np.asarray(thetas, dtype=float)

    def rhs(th: float, y: np.ndarray) -> np.ndarray:
        return (ltv_matrix(e, th) @ y.reshape(6, 6)).ravel()

    if len(thetas) == 1:
        return np.eye(6)[None]
    sol = solve_ivp(rhs, (thetas[0], thetas[-1]), np.eye(6).ravel(), method="DOP853",
                    t_eval=thetas, rtol=rtol, atol=1e-14)
    return sol.y.T.reshape(len(thetas), 6, 6)


class LTVTransitions:
    """:func:`ltv_stm_at` that keeps its DOP853 runs: a run from thetas[0] to thetas[-1]
    is made once, with its dense output, and later requests over the same interval cost an
    interpolation (a case asks for the same interval on its grid and on the 2000 points
    per period of the U* quadrature). The same bits as ltv_stm_at, laid out the same in
    memory: the same steps, the same interpolants at the same points (tested)."""

    def __init__(self, e: float, rtol: float = 1e-12) -> None:
        self.e, self.rtol = float(e), rtol
        self._runs: dict[tuple[float, float], object] = {}

    def __call__(self, thetas: np.ndarray) -> np.ndarray:
        """Transition matrices (len(thetas), 6, 6) from thetas[0] to each theta."""
        thetas = np.asarray(thetas, dtype=float)
        if len(thetas) == 1:
            return np.eye(6)[None]
        key = (float(thetas[0]), float(thetas[-1]))
        sol = self._runs.get(key)
        if sol is None:
            e = self.e

            def rhs(th: float, y: np.ndarray) -> np.ndarray:
                return (ltv_matrix(e, th) @ y.reshape(6, 6)).ravel()

            sol = self._runs[key] = solve_ivp(rhs, key, np.eye(6).ravel(), method="DOP853",
                                              rtol=self.rtol, atol=1e-14,
                                              dense_output=True).sol
        # each step's interpolant on its points, stacked as solve_ivp stacks them for
        # t_eval: the same values and the same memory layout as ltv_stm_at's (the layout
        # decides how BLAS rounds the products made of them later)
        ts = sol.ts
        seg = np.clip(np.searchsorted(ts, thetas, side="left") - 1, 0, len(ts) - 2)
        cuts = np.flatnonzero(np.diff(seg)) + 1
        y = np.hstack([sol.interpolants[seg[a]](thetas[a:b])
                       for a, b in zip(np.r_[0, cuts], np.r_[cuts, len(thetas)], strict=True)])
        return y.T.reshape(len(thetas), 6, 6)


@lru_cache(maxsize=64)
def _monodromy(e: float) -> np.ndarray:
    """Transition matrix of eq. 10 over one period from pericentre (cached, read-only)."""
    M = ltv_stm(e, 0.0, 2.0 * np.pi)
    M.setflags(write=False)
    return M


def ltv_periodic_state(e: float, rho: float, incl: float) -> np.ndarray:
    """State at pericentre (theta = 0) of a periodic, symmetric relative orbit of eq. 10.

    x(0) = rho, x'(0) = 0 (symmetry), z(0) = rho tan(incl), z'(0) = 0 (as in fig. 3);
    y(0) and y'(0) follow from the periodicity conditions of eq. 13 (in-plane part of the
    monodromy matrix M: (M - I) X(0) = 0), solved in the least-squares sense (the system
    is consistent; its residual is checked in the tests).
    """
    M = _monodromy(float(e))
    idx = [0, 1, 3, 4]  # x, y, x', y'
    Mi = M[np.ix_(idx, idx)] - np.eye(4)
    # unknowns y(0), y'(0); knowns x(0)=rho, x'(0)=0
    rhs = -Mi[:, 0] * rho
    sol, *_ = np.linalg.lstsq(Mi[:, [1, 3]], rhs, rcond=None)
    return np.array([rho, sol[0], rho * np.tan(incl), 0.0, sol[1], 0.0])


@lru_cache(maxsize=64)
def ltv_along_track_halfwidth(e: float) -> float:
    """Half the along-track extent, (max y - min y) / 2, of the periodic orbit of
    :func:`ltv_periodic_state` per metre of x(0) (2 on a circular reference)."""
    th = np.linspace(0.0, 2.0 * np.pi, 2001)
    y = ltv_stm_at(float(e), th)[:, 1, :] @ ltv_periodic_state(float(e), 1.0, 0.0)
    return float(0.5 * (np.max(y) - np.min(y)))


def ltv_relative_orbit_state(e: float, rho: float, incl: float,
                             measure: str = "radial_amplitude") -> np.ndarray:
    """Pericentre state of the periodic relative orbit of size ``rho`` (m) in ``measure``.

    ``radial_amplitude``: x(0) = rho (:func:`ltv_periodic_state`); ``along_track_amplitude``:
    half the along-track extent is rho (the paper's eccentric fig. 9 measure). The ground
    projection radius is not defined on an eccentric reference (paper sec. 4).
    """
    if measure == "radial_amplitude":
        return ltv_periodic_state(e, rho, incl)
    if measure == "along_track_amplitude":
        return ltv_periodic_state(e, rho / ltv_along_track_halfwidth(float(e)), incl)
    raise ValueError(f"size_measure={measure!r} is not defined on the eccentric model "
                     "(allowed: radial_amplitude, along_track_amplitude)")


def ltv_to_time_velocity(ref: ReferenceOrbit, theta: np.ndarray | float,
                         X: np.ndarray) -> np.ndarray:
    """Convert [r, dr/dtheta] (m, m/rad) to [r, dr/dt] (m, m/s) using eq. 9."""
    X = np.array(X, dtype=float)
    X[..., 3:6] = X[..., 3:6] * np.asarray(ref.theta_dot(theta))[..., None]
    return X


def time_to_ltv_velocity(ref: ReferenceOrbit, theta: np.ndarray | float,
                         X: np.ndarray) -> np.ndarray:
    """Convert [r, dr/dt] (m, m/s) to [r, dr/dtheta] (m, m/rad) using eq. 9."""
    X = np.array(X, dtype=float)
    X[..., 3:6] = X[..., 3:6] / np.asarray(ref.theta_dot(theta))[..., None]
    return X


# --------------------------------------------------------------------------------------
# full nonlinear relative two-body motion (eq. 4)
# --------------------------------------------------------------------------------------
def nonlinear_rhs(ref: ReferenceOrbit, Xt: np.ndarray, accel: np.ndarray) -> np.ndarray:
    """Right-hand side of eq. 4 in time, with the reference true anomaly as 7th state.

    ``Xt = [x, y, z, vx, vy, vz, theta]`` (m, m/s, rad); ``accel`` (m/s^2) the thrust
    acceleration in the rotating frame. Returns d/dt of Xt.
    """
    x, y, z, vx, vy, vz, th = Xt
    r0 = ref.radius(th)
    thd = ref.theta_dot(th)
    r0d = ref.r_dot(th)
    thdd = -2.0 * r0d * thd / r0
    dg = differential_gravity(ref.mu, r0, np.array([x, y, z]))
    ax = 2 * thd * vy + thdd * y + thd**2 * x + dg[0]
    ay = -2 * thd * vx - thdd * x + thd**2 * y + dg[1]
    az = dg[2]
    return np.array([vx, vy, vz, ax + accel[0], ay + accel[1], az + accel[2], thd])


def reference_at(ref: ReferenceOrbit, t: np.ndarray) -> tuple[np.ndarray, np.ndarray,
                                                                np.ndarray]:
    """Reference radius r0 (m), theta_dot (rad/s) and theta_ddot (rad/s^2) at times t (s)
    since pericentre (Kepler's equation)."""
    th = np.asarray(ref.theta_of(np.asarray(t, dtype=float)), dtype=float)
    r0 = np.asarray(ref.radius(th), dtype=float)
    thd = np.asarray(ref.theta_dot(th), dtype=float)
    thdd = -2.0 * np.asarray(ref.r_dot(th)) * thd / r0
    return r0, thd, thdd


def differential_gravity(mu: float, r0: np.ndarray, rel: np.ndarray) -> np.ndarray:
    """mu / r0^2 e_x - mu R / |R|^3 with R = r0 e_x + rel (m/s^2), rel (..., 3) in m.

    The relative gravity of eq. 4 without the cancellation of the two ~7 m/s^2 terms:
    with q = (2 r0 x + |rel|^2) / r0^2 and s = (1 + q)^(-3/2) - 1 (expm1/log1p), it is
    -mu / r0^3 [x + s (r0 + x), (1 + s) y, (1 + s) z], accurate to round-off relative to
    itself (~1e-4 m/s^2 at 100 m) instead of to the full gravity.
    """
    r0 = np.asarray(r0, dtype=float)
    x = rel[..., 0]
    q = (2.0 * r0 * x + np.einsum("...i,...i->...", rel, rel)) / r0**2
    sq = np.expm1(-1.5 * np.log1p(q))
    k = -mu / r0**3
    out = (k * (1.0 + sq))[..., None] * rel
    out[..., 0] = k * (x + sq * (r0 + x))
    return out


def nonlinear_rhs_batch(mu: float, X: np.ndarray, u: np.ndarray, r0: np.ndarray,
                        thd: np.ndarray, thdd: np.ndarray, cm: float | np.ndarray,
                        jac: bool = False) -> tuple[np.ndarray, np.ndarray | None,
                                                    np.ndarray | None]:
    """Eq. 4 with thrust and mass flow for k states at once, in time.

    X (k, 7) = [x, y, z, vx, vy, vz, m] (m, m/s, kg); u (k, 3) thrust (N) in the rotating
    frame; r0, thd, thdd (k,) the reference radius, anomaly rate and its derivative; cm
    (kg/s per N) = 1/(Isp g0). Returns dX/dt (k, 7) and, if ``jac``, d f/d X (k, 7, 7) and
    d f/d u (k, 7, 3).
    """
    x, y, z = X[:, 0], X[:, 1], X[:, 2]
    vx, vy = X[:, 3], X[:, 4]
    m = X[:, 6]
    Rx = r0 + x
    rs2 = Rx * Rx + y * y + z * z
    rs3 = rs2 * np.sqrt(rs2)
    f = np.empty_like(X)
    f[:, :3] = X[:, 3:6]
    dg = differential_gravity(mu, r0, X[:, :3])
    f[:, 3] = 2 * thd * vy + thdd * y + thd**2 * x + dg[:, 0] + u[:, 0] / m
    f[:, 4] = -2 * thd * vx - thdd * x + thd**2 * y + dg[:, 1] + u[:, 1] / m
    f[:, 5] = dg[:, 2] + u[:, 2] / m
    un = np.sqrt(np.einsum("ki,ki->k", u, u))
    f[:, 6] = -cm * un
    if not jac:
        return f, None, None
    k = X.shape[0]
    Jx = np.zeros((k, 7, 7))
    Jx[:, 0, 3] = Jx[:, 1, 4] = Jx[:, 2, 5] = 1.0
    R = np.stack([Rx, y, z], axis=1)
    rs5 = rs3 * rs2
    G = (-mu / rs3)[:, None, None] * np.eye(3) + (3 * mu / rs5)[:, None, None] * (
        R[:, :, None] * R[:, None, :])
    Jx[:, 3:6, 0:3] = G
    Jx[:, 3, 0] += thd**2
    Jx[:, 3, 1] += thdd
    Jx[:, 3, 4] = 2 * thd
    Jx[:, 4, 0] += -thdd
    Jx[:, 4, 1] += thd**2
    Jx[:, 4, 3] = -2 * thd
    Jx[:, 3:6, 6] = -u / (m * m)[:, None]
    Ju = np.zeros((k, 7, 3))
    Ju[:, 3:6] = np.eye(3)[None] / m[:, None, None]
    safe = np.where(un > 0.0, un, 1.0)
    Ju[:, 6] = np.where(un[:, None] > 0.0, -np.asarray(cm)[..., None] * u / safe[:, None], 0.0)
    return f, Jx, Ju


def linearised_rhs(ref: ReferenceOrbit, Xt: np.ndarray, accel: np.ndarray) -> np.ndarray:
    """Eq. 4 linearised about the origin (small x, y, z), time domain; same layout."""
    x, y, z, vx, vy, vz, th = Xt
    r0 = ref.radius(th)
    thd = ref.theta_dot(th)
    thdd = -2.0 * ref.r_dot(th) * thd / r0
    k = ref.mu / r0**3
    ax = 2 * thd * vy + thdd * y + thd**2 * x + 2 * k * x
    ay = -2 * thd * vx - thdd * x + thd**2 * y - k * y
    az = -k * z
    return np.array([vx, vy, vz, ax + accel[0], ay + accel[1], az + accel[2], thd])


# --------------------------------------------------------------------------------------
# analytic minimum-energy optimum of a linear time-invariant system (CW)
# --------------------------------------------------------------------------------------
def cw_min_energy(n: float, x0: np.ndarray, xf: np.ndarray, T: float,
                  mass: float) -> tuple[float, np.ndarray, np.ndarray]:
    """Minimum of J = int |u|^2 dt (N^2 s) for CW with constant mass from x0 to xf in T (s).

    Uses the controllability Gramian W = int_0^T e^{As} B B^T e^{A^T s} ds (Van Loan's block
    exponential). Returns (J*, lam, A) where the optimal thrust is
    u*(t) = mass B^T e^{A^T (T-t)} lam (N), lam = W^{-1} (xf - e^{AT} x0).
    """
    A = cw_matrix(n)
    B = np.zeros((6, 3))
    B[3:] = np.eye(3)
    Z = np.zeros((12, 12))
    Z[:6, :6] = -A
    Z[:6, 6:] = B @ B.T
    Z[6:, 6:] = A.T
    E = expm(Z * T)
    Phi = E[6:, 6:].T
    W = Phi @ E[:6, 6:]
    lam = np.linalg.solve(W, xf - Phi @ x0)
    J = mass**2 * float((xf - Phi @ x0) @ lam)
    return J, lam, A


def cw_min_energy_thrust(n: float, lam: np.ndarray, T: float, mass: float,
                         t: np.ndarray) -> np.ndarray:
    """Optimal thrust history (len(t), 3) in N of :func:`cw_min_energy`."""
    A = cw_matrix(n)
    out = np.empty((len(t), 3))
    for i, ti in enumerate(t):
        out[i] = mass * (expm(A.T * (T - ti)) @ lam)[3:]
    return out


def min_peak_thrust(lam_map: np.ndarray, weights: np.ndarray, d: np.ndarray,
                    mass: float) -> tuple[float, np.ndarray]:
    """Smallest peak thrust (N) of any control doing the linear transfer, by duality.

    For x(T) = Phi(T,0) x0 + int Phi(T,s) B g(s) u(s)/m ds, with d = x(T) - Phi(T,0) x0 the
    change the control must make, every direction l gives l.d <= (U/m) int g |B^T Phi^T l| ds,
    and the minimum-norm duality (L-infinity thrust, L1 dual) makes the best such bound
    exact: U* = m / min { int g |B^T Phi(T,s)^T l| ds : l.d = 1 } (a convex problem).

    lam_map (n_s, 3, 6): B^T Phi(T, s_i)^T at quadrature nodes s_i; weights (n_s,): the
    quadrature weights times g(s_i) (in s per unit acceleration); d (6,); mass (kg,
    constant: the propellant a 100 kg craft burns here is ~1e-6 of its mass).
    Returns (U*, l) with l.d = 1.
    """
    d = np.asarray(d, dtype=float)
    dn = float(d @ d)
    if dn == 0.0:
        return 0.0, np.zeros(6)
    l0 = d / dn
    # null space of d^T: l = l0 + Nw keeps l.d = 1
    _, _, Vt = np.linalg.svd(d[None, :])
    Nsp = Vt[1:].T  # (6, 5)

    M = np.ascontiguousarray(lam_map, dtype=float).reshape(-1, 6)  # (3 n_s, 6): BLAS gemv

    def obj(w: np.ndarray) -> tuple[float, np.ndarray]:
        lv = (M @ (l0 + Nsp @ w)).reshape(-1, 3)  # (n_s, 3)
        nrm = np.sqrt(np.einsum("si,si->s", lv, lv))
        safe = np.where(nrm > 0.0, nrm, 1.0)
        gl = ((weights / safe)[:, None] * lv).reshape(-1) @ M
        return float(weights @ nrm), Nsp.T @ gl

    res = minimize(obj, np.zeros(5), jac=True, method="BFGS",
                   options={"gtol": 1e-12, "maxiter": 2000})  # convex: one start suffices
    return mass / float(res.fun), l0 + Nsp @ res.x


# --------------------------------------------------------------------------------------
# J2 zonal perturbation (model: nonlinear with j2): Earth-centred inertial frame (ECI,
# z along the Earth's rotation axis), the reference integrated with point-mass + J2 gravity
# --------------------------------------------------------------------------------------
# J2 = 1.08262668e-3 (EGM96, the un-normalised C20 of the WGS84/EGM96 model:
# J2 = -sqrt(5) C20_bar, C20_bar = -4.84165371736e-4) and R_E = 6378137 m (WGS84
# semi-major axis, the EGM96 reference radius); mu: MU_EARTH above (EGM96/WGS84).
J2_EARTH = 1.08262668e-3  # 1
R_EARTH = 6378137.0  # m
N_FRAME = 22  # per-stage frame data of the J2 kernel (see J2Reference.frame_data)


def j2_factor(mu: float = MU_EARTH, j2: float = J2_EARTH, re: float = R_EARTH) -> float:
    """k = 3/2 mu J2 R_E^2 (m^5/s^2) of :func:`j2_accel`."""
    return 1.5 * mu * j2 * re * re


def j2_accel(k: float, r: np.ndarray) -> np.ndarray:
    """J2 part of the gravity (m/s^2) at ECI positions r (..., 3) in m, k = j2_factor():
    -k / |r|^5 [x (1 - 5 z^2/r^2), y (1 - 5 z^2/r^2), z (3 - 5 z^2/r^2)] (minus the gradient
    of the J2 potential mu J2 R_E^2 (3 z^2/r^2 - 1) / (2 r^3))."""
    r = np.asarray(r, dtype=float)
    r2 = np.einsum("...i,...i->...", r, r)
    z2 = r[..., 2] ** 2 / r2
    f = -k / (r2 * r2 * np.sqrt(r2))
    out = (f * (1.0 - 5.0 * z2))[..., None] * r
    out[..., 2] = f * (3.0 - 5.0 * z2) * r[..., 2]
    return out


def j2_gradient(k: float, r: np.ndarray) -> np.ndarray:
    """d j2_accel / d r (..., 3, 3) in 1/s^2 (symmetric). With a_i = -k (x_i F + 2 d_iz z
    r^-5), F = r^-5 - 5 z^2 r^-7: G_ij = -k (d_ij F + x_i dF/dx_j + 2 d_iz (d_jz r^-5 -
    5 z x_j r^-7)), dF/dx_j = (35 z^2 r^-9 - 5 r^-7) x_j - 10 z r^-7 d_jz."""
    r = np.asarray(r, dtype=float)
    r2 = np.einsum("...i,...i->...", r, r)
    i5 = 1.0 / (r2 * r2 * np.sqrt(r2))
    i7 = i5 / r2
    z = r[..., 2]
    F = i5 - 5.0 * z * z * i7
    dF = (35.0 * z * z * i7 / r2 - 5.0 * i7)[..., None] * r
    dF[..., 2] -= 10.0 * z * i7
    G = F[..., None, None] * np.eye(3) + r[..., :, None] * dF[..., None, :]
    G[..., 2, :] += 2.0 * (np.eye(3)[2] * i5[..., None] - 5.0 * (z * i7)[..., None] * r)
    return -k * G


def gravity_j2(mu: float, k: float, r: np.ndarray) -> np.ndarray:
    """Point-mass + J2 gravity (m/s^2) at ECI positions r (..., 3) (m)."""
    r = np.asarray(r, dtype=float)
    r2 = np.einsum("...i,...i->...", r, r)
    return (-mu / (r2 * np.sqrt(r2)))[..., None] * r + j2_accel(k, r)


def gravity_j2_gradient(mu: float, k: float, r: np.ndarray) -> np.ndarray:
    """d gravity_j2 / d r (..., 3, 3) in 1/s^2."""
    r = np.asarray(r, dtype=float)
    r2 = np.einsum("...i,...i->...", r, r)
    i3 = mu / (r2 * np.sqrt(r2))
    G = (-i3)[..., None, None] * np.eye(3) + (3.0 * i3 / r2)[..., None, None] * (
        r[..., :, None] * r[..., None, :])
    return G + j2_gradient(k, r)


@dataclass(frozen=True)
class J2Reference:
    """The reference orbit flown with point-mass + J2 gravity in the ECI frame (m, m/s).

    At t = 0 its osculating elements are the Keplerian reference's a, e (``kepler``) at
    pericentre, inclination ``incl`` (rad) to the equator, argument of pericentre ``argp``
    (rad), right ascension of the ascending node 0 (J2 alone is axisymmetric: the node only
    rotates the whole problem about the Earth's axis). ``j2`` 0 flies it Keplerian (tests).

    Its local frame (LVLH, the paper's fig. 1 frame): x radial r/|r|, z along the angular
    momentum h = r x v, y = z x x (along-track on a circular orbit); R = [x y z] (ECI
    components of the axes, columns). Its angular velocity in LVLH components is
    w = (|r| a_h / |h|, 0, |h| / |r|^2), a_h = a_J2 . z the normal acceleration (only J2
    has one: without J2 w = theta_dot e_z), and w_dot (the same in both frames, w x w = 0)
    = (d/dt w_x, 0, d/dt w_z): with r_dot = r.v/|r|, h_dot = z . (r x a_J2),
    a_J2_dot = G_J2(r) v and d a_h/dt = a_J2_dot . z - w_x a_J2 . y (the point-mass
    gravity and its rate have no normal component),
    d w_x/dt = (r_dot a_h + |r| d a_h/dt) / |h| - |r| a_h h_dot / |h|^2 and
    d w_z/dt = h_dot / |r|^2 - 2 |h| r_dot / |r|^3 (= theta_ddot without J2).
    """

    kepler: ReferenceOrbit
    incl: float
    argp: float = 0.0
    j2: float = J2_EARTH
    re: float = R_EARTH

    @property
    def k(self) -> float:
        """3/2 mu J2 R_E^2 (m^5/s^2)."""
        return j2_factor(self.kepler.mu, self.j2, self.re)

    def initial_state(self) -> np.ndarray:
        """ECI [r, v] (m, m/s) at t = 0 (pericentre of the osculating Kepler orbit)."""
        ref = self.kepler
        rp = ref.p / (1.0 + ref.e)
        vp = ref.h / rp
        ci, si = math.cos(self.incl), math.sin(self.incl)
        cw, sw = math.cos(self.argp), math.sin(self.argp)
        P = np.array([cw, sw * ci, sw * si])  # pericentre direction (node on the x axis)
        Q = np.array([-sw, cw * ci, cw * si])
        return np.r_[rp * P, vp * Q]

    def states(self, t: np.ndarray, rtol: float = 1e-13) -> np.ndarray:
        """ECI [r, v] (..., 6) at times t (s, >= 0) by DOP853 (rtol) from t = 0."""
        t = np.asarray(t, dtype=float)
        tu, inv = np.unique(t.ravel(), return_inverse=True)
        mu, k = self.kepler.mu, self.k

        def rhs(_: float, y: np.ndarray) -> np.ndarray:
            return np.r_[y[3:], gravity_j2(mu, k, y[:3])]

        y0 = self.initial_state()
        if tu[-1] <= 0.0:
            Y = np.tile(y0, (len(tu), 1))
        else:
            vs = math.sqrt(mu / self.kepler.a)  # velocity scale (m/s)
            atol = 1e-3 * rtol * np.r_[np.full(3, self.kepler.a), np.full(3, vs)]
            sol = solve_ivp(rhs, (0.0, float(tu[-1])), y0, method="DOP853", t_eval=tu,
                            rtol=rtol, atol=atol)
            Y = sol.y.T
            Y[tu == 0.0] = y0
        return Y[inv].reshape(t.shape + (6,))

    def frame_data(self, t: np.ndarray) -> np.ndarray:
        """What the J2 kernel needs at times t (s): (..., N_FRAME) = [|r| (m), R row-major
        (9; R[i, j]: ECI component i of LVLH axis j), r (3, ECI, m), a_J2(r) (3, ECI,
        m/s^2), w (3, LVLH, rad/s), w_dot (3, LVLH, rad/s^2)] (formulas: class doc)."""
        Y = self.states(t)
        return frame_from_states(self.kepler.mu, self.k, Y)


def frame_from_states(mu: float, k: float, Y: np.ndarray) -> np.ndarray:
    """Frame data of :meth:`J2Reference.frame_data` from ECI states Y (..., 6)."""
    r, v = Y[..., :3], Y[..., 3:]
    rn = np.sqrt(np.einsum("...i,...i->...", r, r))
    hv = np.cross(r, v)
    hn = np.sqrt(np.einsum("...i,...i->...", hv, hv))
    ex = r / rn[..., None]
    ez = hv / hn[..., None]
    ey = np.cross(ez, ex)
    # the point-mass gravity and its rate lie in the orbit plane (along r, in the plane of
    # r and v): only J2 has normal and torque components (exact zeros without J2)
    aj = j2_accel(k, r)
    ah = np.einsum("...i,...i->...", aj, ez)
    wx = rn * ah / hn
    wz = hn / rn**2
    rdot = np.einsum("...i,...i->...", r, v) / rn
    hdot = np.einsum("...i,...i->...", ez, np.cross(r, aj))
    adot = np.einsum("...ij,...j->...i", j2_gradient(k, r), v)
    ahdot = np.einsum("...i,...i->...", adot, ez) - wx * np.einsum("...i,...i->...", aj, ey)
    dwx = (rdot * ah + rn * ahdot) / hn - rn * ah * hdot / hn**2
    dwz = hdot / rn**2 - 2.0 * hn * rdot / rn**3
    R = np.stack([ex, ey, ez], axis=-1)  # (..., 3, 3), columns the axes
    out = np.empty(Y.shape[:-1] + (N_FRAME,))
    out[..., 0] = rn
    out[..., 1:10] = R.reshape(Y.shape[:-1] + (9,))
    out[..., 10:13] = r
    out[..., 13:16] = aj
    zero = np.zeros_like(rn)
    out[..., 16:19] = np.stack([wx, zero, wz], axis=-1)
    out[..., 19:22] = np.stack([dwx, zero, dwz], axis=-1)
    return out
