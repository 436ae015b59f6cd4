"""Cam geometry and motion laws.

``CircularArcCam``: a symmetric three-circular-arc disc cam (base circle, two convex flank
arcs, nose circle, each arc tangent to the next) driving a radial translating roller
follower. The lift is that of the roller centre (pitch curve), in closed form per arc.

Indexing laws: dimensionless rise y(x), x in [0, 1], y(0)=0, y(1)=1 (modified sine and
cycloidal), used by the indexing-cam output law beta(alpha).

Angles in rad, lengths in m.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

TWO_PI = 2.0 * math.pi


def _arc_pitch(a: float, R: float, x: float) -> tuple[float, float, float]:
    """Distance from the cam centre to the roller centre along a ray at angle x from the
    direction of an arc centre placed at distance ``a``; pitch radius R (arc + roller).
    Returns r, dr/dx, d2r/dx2 (m, m/rad, m/rad^2)."""
    sx, cx = math.sin(x), math.cos(x)
    S = math.sqrt(R * R - a * a * sx * sx)
    r = a * cx + S
    r1 = -a * sx - a * a * sx * cx / S
    r2 = -a * cx - a * a * (cx * cx - sx * sx) / S - a ** 4 * sx * sx * cx * cx / S ** 3
    return r, r1, r2


def _arc_pitch_vec(a: float, R: float, x: np.ndarray) -> tuple[np.ndarray, ...]:
    sx, cx = np.sin(x), np.cos(x)
    S = np.sqrt(np.maximum(R * R - a * a * sx * sx, 1e-30))  # masked where not in use
    r = a * cx + S
    r1 = -a * sx - a * a * sx * cx / S
    r2 = -a * cx - a * a * (cx * cx - sx * sx) / S - a ** 4 * sx * sx * cx * cx / S ** 3
    return r, r1, r2


@dataclass(frozen=True)
class CircularArcCam:
    """Three-circular-arc cam (base r_b, flank rho, nose r_n; lift h) with roller r_r.

    Geometry (cam frame, nose on the +x axis): base circle centre O, nose centre N at
    d = r_b + h - r_n from O, flank centres F at |OF| = rho - r_b and |NF| = rho - r_n
    (the flank arc is internally tangent to both circles). The follower ray sits at cam
    angle theta; the nose tip passes the follower at theta = pi, so theta = 0 is the
    middle of the base-circle dwell.
    """

    base_radius: float
    lift: float
    nose_radius: float
    flank_radius: float
    roller_radius: float

    def __post_init__(self) -> None:
        problem = geometry_problem(self.base_radius, self.lift, self.nose_radius,
                                   self.flank_radius, self.roller_radius)
        if problem:
            raise ValueError(problem)
        rb, rn, rho, rr = self.base_radius, self.nose_radius, self.flank_radius, \
            self.roller_radius
        d = rb + self.lift - rn
        a_f = rho - rb
        xf = (d * d - (rho - rn) ** 2 + a_f ** 2) / (2.0 * d)
        yf = -math.sqrt(max(a_f * a_f - xf * xf, 0.0))  # flank serving psi > 0
        object.__setattr__(self, "_d", d)
        object.__setattr__(self, "_a_f", a_f)
        object.__setattr__(self, "_psi_f", math.atan2(yf, xf))
        # pitch-curve junctions lie on the lines joining adjacent arc centres
        psi_bf = math.atan2(-yf, -xf)
        nx, ny = d - xf, -yf
        nn = math.hypot(nx, ny)
        jx, jy = d + (rn + rr) * nx / nn, (rn + rr) * ny / nn
        object.__setattr__(self, "_psi_bf", psi_bf)
        object.__setattr__(self, "_psi_fn", math.atan2(jy, jx))

    @property
    def r0(self) -> float:
        """Pitch radius on the base circle, r_b + r_r (m)."""
        return self.base_radius + self.roller_radius

    @property
    def rise_angle(self) -> float:
        """Cam angle of the rise (base -> nose tip) (rad)."""
        return self._psi_bf  # type: ignore[attr-defined]

    @property
    def junction_angles(self) -> tuple[float, float]:
        """|psi| of the base/flank and flank/nose pitch junctions (rad, from the nose)."""
        return self._psi_bf, self._psi_fn  # type: ignore[attr-defined]

    def lift_at(self, theta: float) -> tuple[float, float, float]:
        """Follower lift s, ds/dtheta, d2s/dtheta2 at cam angle theta (m, m/rad, m/rad^2)."""
        psi = theta % TWO_PI - math.pi  # ray angle from the nose axis
        sgn = 1.0 if psi >= 0.0 else -1.0
        p = abs(psi)
        if p >= self._psi_bf:  # type: ignore[attr-defined]
            return 0.0, 0.0, 0.0
        if p <= self._psi_fn:  # type: ignore[attr-defined]
            r, r1, r2 = _arc_pitch(self._d, self.nose_radius + self.roller_radius, p)  # type: ignore[attr-defined]
        else:
            r, r1, r2 = _arc_pitch(self._a_f, self.flank_radius + self.roller_radius,  # type: ignore[attr-defined]
                                   p - self._psi_f)  # type: ignore[attr-defined]
        return r - self.r0, sgn * r1, r2

    def lift_array(self, theta: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Vectorised :meth:`lift_at`."""
        theta = np.asarray(theta, dtype=float)
        psi = np.mod(theta, TWO_PI) - math.pi
        sgn = np.where(psi >= 0.0, 1.0, -1.0)
        p = np.abs(psi)
        rn, r1n, r2n = _arc_pitch_vec(self._d, self.nose_radius + self.roller_radius, p)  # type: ignore[attr-defined]
        rf, r1f, r2f = _arc_pitch_vec(self._a_f, self.flank_radius + self.roller_radius,  # type: ignore[attr-defined]
                                      p - self._psi_f)  # type: ignore[attr-defined]
        nose = p <= self._psi_fn  # type: ignore[attr-defined]
        base = p >= self._psi_bf  # type: ignore[attr-defined]
        s = np.where(nose, rn, rf) - self.r0
        s1 = sgn * np.where(nose, r1n, r1f)
        s2 = np.where(nose, r2n, r2f)
        return (np.where(base, 0.0, s), np.where(base, 0.0, s1), np.where(base, 0.0, s2))

    def pressure_angle(self, s: np.ndarray | float, s1: np.ndarray | float):
        """Pressure angle of the radial roller follower, tan(phi) = s'/(r0 + s) (rad)."""
        return np.arctan2(s1, self.r0 + s)


def geometry_problem(rb: float, h: float, rn: float, rho: float, rr: float) -> str:
    """Empty string if the three-arc cam can be built, else why not (names the fields)."""
    d = rb + h - rn
    if rn >= rb + h or d <= 0.0:
        return "nose_radius must be smaller than base_radius + lift"
    if rho <= rb:
        return "flank_radius must exceed base_radius"
    a_f, b_f = rho - rb, rho - rn
    if not (abs(a_f - d) < b_f < a_f + d):
        return ("flank_radius, base_radius, nose_radius, lift: the flank arc cannot be "
                "tangent to both the base and the nose circles")
    return ""


# ---------------------------------------------------------------- indexing laws

def modified_sine(x: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Modified sine law: y, dy/dx, d2y/dx2 for x in [0, 1] (peak y'' = 4 pi^2/(4+pi))."""
    x = np.asarray(x, dtype=float)
    k = 4.0 + math.pi
    outer = (x <= 0.125) | (x >= 0.875)
    off = np.where(x >= 0.875, 4.0 / k, 0.0)
    y_o = off + math.pi * x / k - np.sin(4 * math.pi * x) / (4 * k)
    d_o = math.pi / k - math.pi / k * np.cos(4 * math.pi * x)
    a_o = 4 * math.pi ** 2 / k * np.sin(4 * math.pi * x)
    arg = math.pi / 3.0 * (1.0 + 4.0 * x)
    y_m = 2.0 / k + math.pi * x / k - 9.0 / (4 * k) * np.sin(arg)
    d_m = math.pi / k - 3 * math.pi / k * np.cos(arg)
    a_m = 4 * math.pi ** 2 / k * np.sin(arg)
    return (np.where(outer, y_o, y_m), np.where(outer, d_o, d_m), np.where(outer, a_o, a_m))


def cycloidal(x: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Cycloidal law: y = x - sin(2 pi x)/(2 pi), with y' and y'' (peak y'' = 2 pi)."""
    x = np.asarray(x, dtype=float)
    return (x - np.sin(TWO_PI * x) / TWO_PI, 1.0 - np.cos(TWO_PI * x),
            TWO_PI * np.sin(TWO_PI * x))


LAWS = {"modified_sine": modified_sine, "cycloidal": cycloidal}


@dataclass(frozen=True)
class IndexingLaw:
    """Output law beta(alpha) of an indexing cam: every cam revolution the output turns by
    ``index_angle_out`` during the first ``index_angle_in`` of cam rotation, then dwells."""

    index_angle_in: float
    index_angle_out: float
    law: str = "modified_sine"

    def __call__(self, alpha: np.ndarray | float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """beta (rad), beta' = dbeta/dalpha (1), beta'' (1/rad) at cam angle alpha (rad)."""
        alpha = np.asarray(alpha, dtype=float)
        rev = np.floor(alpha / TWO_PI)
        a = alpha - rev * TWO_PI
        x = np.clip(a / self.index_angle_in, 0.0, 1.0)
        y, y1, y2 = LAWS[self.law](x)
        moving = a < self.index_angle_in
        h, ai = self.index_angle_out, self.index_angle_in
        beta = h * (rev + y)
        return beta, np.where(moving, h * y1 / ai, 0.0), np.where(moving, h * y2 / ai ** 2, 0.0)


def modified_sine_scalar(x: float) -> tuple[float, float, float]:
    """Scalar :func:`modified_sine` (fast path for ODE right-hand sides)."""
    k = 4.0 + math.pi
    if x <= 0.125 or x >= 0.875:
        off = 4.0 / k if x >= 0.875 else 0.0
        s4, c4 = math.sin(4 * math.pi * x), math.cos(4 * math.pi * x)
        return (off + math.pi * x / k - s4 / (4 * k), math.pi / k * (1.0 - c4),
                4 * math.pi ** 2 / k * s4)
    arg = math.pi / 3.0 * (1.0 + 4.0 * x)
    sa, ca = math.sin(arg), math.cos(arg)
    return (2.0 / k + math.pi * x / k - 9.0 / (4 * k) * sa, math.pi / k - 3 * math.pi / k * ca,
            4 * math.pi ** 2 / k * sa)


def cycloidal_scalar(x: float) -> tuple[float, float, float]:
    """Scalar :func:`cycloidal`."""
    s, c = math.sin(TWO_PI * x), math.cos(TWO_PI * x)
    return x - s / TWO_PI, 1.0 - c, TWO_PI * s


LAWS_SCALAR = {"modified_sine": modified_sine_scalar, "cycloidal": cycloidal_scalar}


def indexing_law_scalar(law: IndexingLaw, alpha: float) -> tuple[float, float, float]:
    """Scalar beta, beta', beta'' of an :class:`IndexingLaw` (rad, 1, 1/rad)."""
    rev = math.floor(alpha / TWO_PI)
    a = alpha - rev * TWO_PI
    h, ai = law.index_angle_out, law.index_angle_in
    if a >= ai:
        return h * (rev + 1.0), 0.0, 0.0
    y, y1, y2 = LAWS_SCALAR[law.law](a / ai)
    return h * (rev + y), h * y1 / ai, h * y2 / ai ** 2
