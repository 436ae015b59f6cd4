"""Hydraulic element laws of the seed paper (eqs. 4-7), vectorised, with their derivatives.

Every function takes numpy arrays (broadcasting) and returns the flow (m^3/s) and its partial
derivative(s) with respect to the pressures (m^3/s/Pa), for the analytic Jacobians of the
implicit solvers. The paper's SIGN/MIN/MAX operators are written with np.sign/np.clip.
"""

from __future__ import annotations

import numpy as np

# |dp| floor (Pa) used only in the *derivative* of the square-root law, which is infinite at
# dp = 0; the flow itself is exact.
DP_EPS = 1.0


def laminar_turbulent(dp: np.ndarray, RL: np.ndarray, RQ: np.ndarray
                      ) -> tuple[np.ndarray, np.ndarray]:
    """Orifice with dp = RL Q + RQ Q|Q| (eq. 4, first line): flow Q and dQ/d(dp).

    Q = SIGN[(sqrt(RL^2 + 4 RQ |dp|) - RL) / (2 RQ), dp], written in the cancellation-free
    form 2|dp| / (sqrt(RL^2 + 4 RQ |dp|) + RL). RL in kg/s/m^4 (Pa s/m^3), RQ in kg/m^7.
    The paper prints "- 4 RQ (p_s - p_c1)" under the root; with RQ > 0 the physically
    consistent (real, increasing) branch is the "+" one used here.
    """
    a = np.abs(dp)
    s = np.sqrt(RL * RL + 4.0 * RQ * a)
    q = np.sign(dp) * 2.0 * a / (s + RL)
    return q, 1.0 / s


def turbulent(dp: np.ndarray, area: np.ndarray, rho: np.ndarray
              ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Sharp-edged orifice Q = SIGN(area sqrt(2|dp|/rho), dp) (eq. 4, fourth line).

    Returns Q, dQ/d(dp) at fixed area, and dQ/d(area). ``area`` already includes C_d (m^2).
    """
    a = np.abs(dp)
    v = np.sqrt(2.0 * a / rho)
    q = np.sign(dp) * area * v
    dq_ddp = area / np.sqrt(2.0 * rho * np.maximum(a, DP_EPS))
    return q, dq_ddp, np.sign(dp) * v


def relief_valve(p_up: np.ndarray, p_R: np.ndarray, A_vlp: np.ndarray, FRV0: np.ndarray,
                 KRV: np.ndarray, XRVM: np.ndarray, Cd: np.ndarray, Phi: np.ndarray,
                 rho: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Pressure relief valve VLP (eq. 4 lines 2-4, eq. 5 Omega_ARV).

    XRV = MIN{MAX[0, (A_vlp (p_up - p_R) - FRV0) / KRV], XRVM}; ARV = C_d pi Phi XRV;
    Q = SIGN(ARV sqrt(2 |p_up - p_R| / rho), p_up - p_R). Returns Q (m^3/s), dQ/dp_up
    (m^3/s/Pa) and the poppet lift XRV (m).
    """
    dp = p_up - p_R
    x_free = (A_vlp * dp - FRV0) / KRV
    xrv = np.clip(x_free, 0.0, XRVM)
    dx_dp = np.where((x_free > 0.0) & (x_free < XRVM), A_vlp / KRV, 0.0)
    k = Cd * np.pi * Phi
    q, dq_ddp, dq_da = turbulent(dp, k * xrv, rho)
    return q, dq_ddp + dq_da * k * dx_dp, xrv


def laminar_turbulent_area(dp: np.ndarray, RL: np.ndarray, a: np.ndarray, rho: np.ndarray
                           ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Eq. 7 orifice with RQ = rho / (2 a^2), a = C_d x area (m^2): Q, dQ/d(dp), dQ/da.

    Q = SIGN[(sqrt(RL^2 + 4 RQ |dp|) - RL) / (2 RQ), dp] rewritten as
    2 |dp| a / (sqrt((RL a)^2 + 2 rho |dp|) + RL a), finite as the area closes (a -> 0).
    """
    ad = np.abs(dp)
    ra = RL * a
    s = np.sqrt(ra * ra + 2.0 * rho * ad)
    den = s + ra
    safe = den > 0.0
    den_s = np.where(safe, den, 1.0)
    s_s = np.where(s > 0.0, s, 1.0)
    q = np.where(safe, np.sign(dp) * 2.0 * ad * a / den_s, 0.0)
    # dQ/d(dp) = a / s, -> 1/RL at dp = 0 with a > 0; 0 when closed
    dq_ddp = np.where(s > 0.0, a / s_s, np.where((a > 0) & (RL > 0),
                                                 1.0 / np.where(RL > 0, RL, 1.0), 0.0))
    dq_da = np.where(safe & (s > 0.0),
                     np.sign(dp) * 4.0 * rho * dp * dp / (s_s * den_s * den_s), 0.0)
    return q, dq_ddp, dq_da
