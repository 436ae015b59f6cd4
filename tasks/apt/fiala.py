"""Fiala tyre model (as in ADAMS/Tire "Fiala"), with longitudinal-lateral interaction.

Vectorised over wheels. Inputs in SI: vertical load Fz (N), slip angle alpha (rad), braking
slip kappa (1, >= 0 retards), cornering stiffness C_alpha (N/rad), longitudinal slip
stiffness C_s (N), peak and sliding friction mu0, mu1 (1), half contact length a (m).

Interaction of longitudinal and lateral slip, as the paper requires:
- the friction coefficient falls from mu0 to mu1 with the comprehensive slip
  S = sqrt(kappa^2 + tan(alpha)^2) (ADAMS Fiala);
- the lateral force may use only the friction left by the longitudinal force (friction
  ellipse): Fy_max = sqrt((mu Fz)^2 - Fx^2).

Lateral force and aligning moment follow Fiala's brush formulation:
H = 1 - C_alpha |tan alpha| / (3 Fy_max), Fy = Fy_max (1 - H^3), Mz = Fy_max a (1 - H) H^3
below full sliding (H > 0), Fy = Fy_max, Mz = 0 above. Initial slope dFy/dalpha = C_alpha,
initial pneumatic trail a/3.
"""

from __future__ import annotations

import math

import numpy as np


def fiala_forces(Fz: np.ndarray, alpha: np.ndarray, kappa: np.ndarray | float,
                 C_alpha: np.ndarray, C_s: np.ndarray, mu0: float, mu1: float,
                 a: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Return (Fx, Fy, Mz): longitudinal force magnitude along the braking slip (N, >= 0 for
    kappa >= 0), lateral force with the sign of alpha (N) and aligning moment magnitude with
    the sign of alpha (N m; it acts to reduce |alpha|)."""
    Fz = np.maximum(np.asarray(Fz, dtype=float), 0.0)
    alpha = np.asarray(alpha, dtype=float)
    kap = np.broadcast_to(np.asarray(kappa, dtype=float), Fz.shape)
    ta = np.abs(np.tan(alpha))
    s_s = np.abs(kap)
    s_comb = np.minimum(np.sqrt(s_s**2 + ta**2), 1.0)
    mu = mu0 - (mu0 - mu1) * s_comb
    f_max = mu * Fz
    with np.errstate(divide="ignore", invalid="ignore"):
        s_crit = f_max / (2.0 * C_s)
        fx = np.where(s_s <= s_crit, C_s * s_s, f_max - f_max**2 / (4.0 * s_s * C_s))
        fx = np.where(Fz > 0.0, np.sign(kap) * fx, 0.0)
        fy_max = np.sqrt(np.maximum(f_max**2 - fx**2, 0.0))
        x = np.where(fy_max > 0.0, C_alpha * ta / (3.0 * fy_max), np.inf)
    H = np.clip(1.0 - x, 0.0, 1.0)
    sliding = x >= 1.0
    fy = np.where(sliding, fy_max, fy_max * (1.0 - H**3))
    mz = np.where(sliding, 0.0, fy_max * a * (1.0 - H) * H**3)
    sgn = np.sign(alpha)
    return fx, sgn * fy, sgn * mz


def fiala_scalar(Fz: float, alpha: float, kappa: float, C_alpha: float, C_s: float,
                 mu0: float, mu1: float, a: float) -> tuple[float, float, float]:
    """Scalar twin of :func:`fiala_forces` (same formulas, plain floats) for the ODE
    right-hand side; tests check that both agree."""
    if Fz <= 0.0:
        return 0.0, 0.0, 0.0
    ta = abs(math.tan(alpha))
    s_s = abs(kappa)
    mu = mu0 - (mu0 - mu1) * min(math.sqrt(s_s * s_s + ta * ta), 1.0)
    f_max = mu * Fz
    linear = s_s <= f_max / (2.0 * C_s)
    fx = C_s * s_s if linear else f_max - f_max * f_max / (4.0 * s_s * C_s)
    fx = math.copysign(fx, kappa) if kappa != 0.0 else 0.0
    fy_max = math.sqrt(max(f_max * f_max - fx * fx, 0.0))
    x = C_alpha * ta / (3.0 * fy_max) if fy_max > 0.0 else math.inf
    if x >= 1.0:
        fy, mz = fy_max, 0.0
    else:
        H = 1.0 - x
        fy = fy_max * (1.0 - H**3)
        mz = fy_max * a * (1.0 - H) * H**3
    sgn = 1.0 if alpha > 0.0 else (-1.0 if alpha < 0.0 else 0.0)
    return fx, sgn * fy, sgn * mz
