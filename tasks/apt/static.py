"""APT facility static design calculations (paper section 4, eqs. 1-15, figs. 5-8).

Rotational facility: ``n_trolleys`` single-axle trolleys on rigid arms run on a circle of
radius ``R`` at speed ``v``. All formulas are closed form and vectorised over numpy arrays;
``run_batch`` evaluates a whole sweep in one pass.

Sign convention for eq. 9 (the paper prints ``eta_t P_mot + P_4,tot``): we use

    alpha_max = sqrt((eta_t P_mot - P_n,tot(v)) / (n C_alpha v))

with ``P_n,tot`` the (positive) power absorbed by rolling, aerodynamic and longitudinal-slip
resistance of the n trolleys. This is the energy balance ``eta_t P_mot = P_n,tot +
n C_alpha alpha^2 v`` (eq. 8 summed over trolleys), i.e. exactly eqs. 10-12 solved for
alpha instead of v. Only the minus sign makes alpha_max(v_max(alpha)) = alpha and makes
alpha_max fall with speed as in fig. 6; the printed plus would be right only if P_4,tot were
counted as a negative (resistive) power.

Sign convention for eq. 1: a positive sideslip angle is produced by steering the wheels
towards the outside of the circle, so the tyre side force on the trolley points outwards,
like the centrifugal force, and the two add up in the arm (arm in tension). The scalar
``arm_axial_force_steer_inward`` gives the opposite steer (forces subtract).

Eqs. 10-12 ignore longitudinal slip; with a slip ``s`` (eq. 7, linear in v) we add
``n C_s s`` to ``A`` so that the cubic stays the exact energy balance; with ``s = 0`` (the
paper's figs. 6-7) A and B are the paper's.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from pydantic import model_validator

from tasks.apt.outputs import APT_STATIC_OUTPUTS
from tasks.params import P, Params
from tasks.registry import TaskSpec
from tasks.result import CaseResult, RunContext

G = 9.80665  # m/s^2, standard gravity


class AptStaticParams(Params):
    """Static power balance and regulation diagrams of a rotational APT facility."""

    v: float = P(13.0, "m/s", "trolley speed on its circle (case input; figs. 5-8 axis)",
                 ge=0.0, le=40.0)
    alpha_deg: float = P(3.0, "deg", "tyre sideslip angle, degrees in config (paper's 3 deg "
                         "design target); positive = steered outwards", ge=0.0, le=20.0)
    s: float = P(0.0, "1", "longitudinal (braking) slip of each axle, eq. 7; 0 in figs. 5-7",
                 ge=0.0, le=0.3)
    n_trolleys: int = P(4, "1", "number of trolleys (paper sec. 3: four arms)", ge=1, le=8)
    W_tot: float = P(120.0e3, "N", "static vertical load per trolley (paper sec. 3: 120 kN)",
                     gt=0.0, le=1.0e6)
    R: float = P(10.0, "m", "trajectory radius (paper sec. 3: 20 m diameter)", gt=0.5, le=100.0)
    C_alpha: float = P(800.0e3, "N/rad", "axle equivalent cornering stiffness, eq. 2; "
                       "calibrated: 2 super-single tyres at 60 kN, 0.116/deg each",
                       gt=0.0, le=1.0e8)
    C_s: float = P(1.5e6, "N", "axle equivalent longitudinal slip stiffness, eq. 7; "
                   "calibrated: 2 tyres x 12.5 x 60 kN", gt=0.0, le=1.0e8)
    f0: float = P(0.010, "1", "speed-independent rolling resistance coefficient, eq. 4; "
                  "calibrated: truck tyre on pavement plus guide friction", ge=0.0, le=0.1)
    K: float = P(6.5e-6, "s^2/m^2", "speed-dependent rolling resistance coefficient, eq. 4 "
                 "(Genta's form f0 + K v^2)", ge=0.0, le=1.0e-3)
    rho: float = P(1.225, "kg/m^3", "air density, eq. 5 (ISA sea level)", gt=0.0, le=2.0)
    S: float = P(3.0, "m^2", "trolley front surface, eq. 5; calibrated: 2.5 m x 1.2 m",
                 gt=0.0, le=50.0)
    C_x: float = P(0.9, "1", "trolley aerodynamic drag coefficient, eq. 5 (bluff box)",
                   gt=0.0, le=3.0)
    eta_t: float = P(0.90, "1", "driveline efficiency, eqs. 9-10", gt=0.0, le=1.0)
    P_mot: float = P(220.0e3, "W", "motor power, eqs. 9-15; calibrated: v_max(3 deg) = 13 m/s "
                     "(paper sec. 4)", gt=0.0, le=1.0e8)
    alpha_cap_deg: float = P(10.0, "deg", "actuator/linear-tyre limit applied to alpha_max for "
                             "the full-power arm force of fig. 8 (calibrated)", gt=0.0, le=30.0)

    @model_validator(mode="after")
    def _check(self) -> AptStaticParams:
        if self.alpha_deg > self.alpha_cap_deg:
            raise ValueError(
                f"alpha_deg={self.alpha_deg} exceeds alpha_cap_deg={self.alpha_cap_deg}: "
                "the linear tyre law (eq. 2) is not valid beyond the cap"
            )
        return self


# ---------------------------------------------------------------- equations (vectorised)

def side_force_sideslip(C_alpha: np.ndarray, alpha: np.ndarray) -> np.ndarray:
    """Eq. 2: axle side force F_y,alpha = C_alpha alpha (N); alpha in rad."""
    return C_alpha * alpha


def centrifugal_force(m: np.ndarray, v: np.ndarray, R: np.ndarray) -> np.ndarray:
    """Eq. 3: F_y,c = m v^2 / R (N)."""
    return m * v**2 / R


def arm_axial_force(C_alpha: np.ndarray, alpha: np.ndarray, m: np.ndarray, v: np.ndarray,
                    R: np.ndarray) -> np.ndarray:
    """Eq. 1: F_y,tot = F_y,alpha + F_y,c (N), arm in tension positive."""
    return side_force_sideslip(C_alpha, alpha) + centrifugal_force(m, v, R)


def power_roll(W_tot: np.ndarray, v: np.ndarray, f0: np.ndarray, K: np.ndarray) -> np.ndarray:
    """Eq. 4: P_roll = W_tot v (f0 + K v^2) (W), one trolley."""
    return W_tot * v * (f0 + K * v**2)


def power_air(rho: np.ndarray, S: np.ndarray, C_x: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Eq. 5: P_air = 1/2 rho S C_x v^3 (W), one trolley."""
    return 0.5 * rho * S * C_x * v**3


def power_sideslip(C_alpha: np.ndarray, alpha: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Eq. 6: P_alpha = C_alpha alpha^2 v (W), one trolley; alpha in rad."""
    return C_alpha * alpha**2 * v


def power_slip(C_s: np.ndarray, s: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Eq. 7: P_s = C_s s v (W), one trolley."""
    return C_s * s * v


def alpha_max(v: np.ndarray, eta_t: np.ndarray, P_mot: np.ndarray, P_res_all: np.ndarray,
              n: np.ndarray, C_alpha: np.ndarray) -> np.ndarray:
    """Eq. 9 with the consistent sign: sqrt((eta_t P_mot - P_res_all)/(n C_alpha v)) (rad).

    ``P_res_all``: rolling + aero + longitudinal-slip power of all n trolleys (W). Returns
    inf at v = 0 and nan where the motor cannot even overcome the resistances.
    """
    num = eta_t * P_mot - P_res_all
    with np.errstate(divide="ignore", invalid="ignore"):
        out = np.sqrt(num / (n * C_alpha * v))
    return np.where(num < 0.0, np.nan, out)


def cubic_coefficients(W: np.ndarray, f0: np.ndarray, K: np.ndarray, n: np.ndarray,
                       C_alpha: np.ndarray, alpha: np.ndarray, rho: np.ndarray, S: np.ndarray,
                       C_x: np.ndarray, C_s: np.ndarray | float = 0.0,
                       s: np.ndarray | float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """Eqs. 11-12: A = W f0 + n C_alpha alpha^2 (+ n C_s s) in N, B = W K + n/2 rho S C_x.

    W is the total weight of the n trolleys (N); with n = 4 these are the paper's
    A = W f0 + 4 C_alpha alpha^2 and B = W K + 2 rho S C_x.
    """
    A = W * f0 + n * C_alpha * alpha**2 + n * C_s * s
    B = W * K + 0.5 * n * rho * S * C_x
    return A, B


def vmax_cardano(A: np.ndarray, B: np.ndarray, eta_t: np.ndarray,
                 P_mot: np.ndarray) -> np.ndarray:
    """Eqs. 13-15 exactly as printed: v_max = A* (cbrt(B*+1) - cbrt(B*-1)) (m/s).

    Real root of eta_t P_mot = A v + B v^3 (eq. 10). Needs B > 0.
    """
    A_star = np.cbrt(eta_t * P_mot / (2.0 * B))                                  # eq. 14
    B_star = np.sqrt(1.0 + 4.0 * A**3 / (27.0 * P_mot**2 * eta_t**2 * B))       # eq. 15
    return A_star * (np.cbrt(B_star + 1.0) - np.cbrt(B_star - 1.0))             # eq. 13


def vmax_cardano_stable(A: np.ndarray, B: np.ndarray, eta_t: np.ndarray,
                        P_mot: np.ndarray) -> np.ndarray:
    """Eq. 13 rearranged without cancellation (m/s).

    cbrt(a) - cbrt(b) = (a - b) / (cbrt(a)^2 + cbrt(a) cbrt(b) + cbrt(b)^2) with
    a - b = 2: the same root, but accurate also when B* >> 1 (large sideslip).
    """
    A_star = np.cbrt(eta_t * P_mot / (2.0 * B))
    B_star = np.sqrt(1.0 + 4.0 * A**3 / (27.0 * P_mot**2 * eta_t**2 * B))
    p, q = np.cbrt(B_star + 1.0), np.cbrt(B_star - 1.0)
    return A_star * 2.0 / (p * p + p * q + q * q)


# ---------------------------------------------------------------- task

_FIELDS = tuple(AptStaticParams.model_fields)


class StaticBatch:
    """A batch of AptStaticParams: every field as an (m,) float array (SI, as declared)."""

    def __init__(self, params: Sequence[AptStaticParams]) -> None:
        for f in _FIELDS:
            setattr(self, f, np.array([getattr(p, f) for p in params], dtype=float))


def evaluate(c: StaticBatch) -> dict[str, np.ndarray]:
    """All outputs (name -> (m,) array, units in UNITS) of a batch of cases."""
    v, n, R = c.v, c.n_trolleys, c.R
    alpha = np.deg2rad(c.alpha_deg)
    alpha_cap = np.deg2rad(c.alpha_cap_deg)
    m = c.W_tot / G                                  # trolley mass (tyres carry it all)
    W = n * c.W_tot                                  # total weight of the trolleys
    p_roll = power_roll(c.W_tot, v, c.f0, c.K)
    p_air = power_air(c.rho, c.S, c.C_x, v)
    p_alpha = power_sideslip(c.C_alpha, alpha, v)
    p_slip = power_slip(c.C_s, c.s, v)
    p_tot = p_roll + p_air + p_alpha + p_slip          # eq. 8
    p_avail = c.eta_t * c.P_mot
    p_res_all = n * (p_roll + p_air + p_slip)
    a_max = alpha_max(v, c.eta_t, c.P_mot, p_res_all, n, c.C_alpha)
    a_full = np.minimum(a_max, alpha_cap)              # nan stays nan
    A, B = cubic_coefficients(W, c.f0, c.K, n, c.C_alpha, alpha, c.rho, c.S,
                              c.C_x, c.C_s, c.s)
    v_max = vmax_cardano(A, B, c.eta_t, c.P_mot)
    v_max_stable = vmax_cardano_stable(A, B, c.eta_t, c.P_mot)
    f_alpha = side_force_sideslip(c.C_alpha, alpha)
    f_c = centrifugal_force(m, v, R)
    with np.errstate(divide="ignore", invalid="ignore"):
        roll_over_air = np.where(p_air > 0, p_roll / p_air, np.nan)
    return {
        "p_roll": p_roll, "p_air": p_air, "p_alpha": p_alpha, "p_slip": p_slip,
        "p_tot": p_tot, "p_tot_all": n * p_tot, "p_available": p_avail,
        "power_margin": p_avail - n * p_tot,
        "p_roll_over_air": roll_over_air,
        "p_alpha_all_over_motor": n * p_alpha / c.P_mot,
        "p_slip_all_over_motor": n * p_slip / c.P_mot,
        "alpha_max": a_max, "alpha_max_deg": np.rad2deg(a_max),
        "alpha_full_power": a_full, "alpha_full_power_deg": np.rad2deg(a_full),
        "cubic_A": A, "cubic_B": B,
        "v_max": v_max, "v_max_stable": v_max_stable,
        "side_force": f_alpha, "centrifugal_force": f_c,
        "side_force_over_weight": f_alpha / c.W_tot,
        "lateral_acceleration": v**2 / R,
        "arm_axial_force": f_alpha + f_c,
        "arm_axial_force_steer_inward": f_c - f_alpha,
        "side_force_full_power": side_force_sideslip(c.C_alpha, a_full),
        "arm_axial_force_full_power": arm_axial_force(c.C_alpha, a_full, m, v, R),
    }


UNITS: dict[str, str] = {
    "p_roll": "W", "p_air": "W", "p_alpha": "W", "p_slip": "W", "p_tot": "W",
    "p_tot_all": "W", "p_available": "W", "power_margin": "W", "p_roll_over_air": "1",
    "p_alpha_all_over_motor": "1", "p_slip_all_over_motor": "1",
    "alpha_max": "rad", "alpha_max_deg": "deg", "alpha_full_power": "rad",
    "alpha_full_power_deg": "deg",
    "cubic_A": "N", "cubic_B": "N s^2/m^2", "v_max": "m/s", "v_max_stable": "m/s",
    "side_force": "N", "centrifugal_force": "N", "side_force_over_weight": "1",
    "lateral_acceleration": "m/s^2",
    "arm_axial_force": "N", "arm_axial_force_steer_inward": "N",
    "side_force_full_power": "N", "arm_axial_force_full_power": "N",
}


def run_batch(params: Sequence[AptStaticParams],
              ctx: RunContext = RunContext()) -> list[CaseResult]:
    """Evaluate many cases at once (vectorised closed forms), one CaseResult per input."""
    if not params:
        return []
    out = evaluate(StaticBatch(params))
    results = []
    for i, p in enumerate(params):
        res = CaseResult(status="ok", message="closed form (eqs. 1-15)", iterations=0, nfev=1)
        for name, unit in UNITS.items():
            res.add(name, float(out[name][i]), unit)
        # residual of eq. 10 at v_max, relative to eta_t P_mot
        A, B, vm = out["cubic_A"][i], out["cubic_B"][i], out["v_max"][i]
        res.residual = float(abs(A * vm + B * vm**3 - out["p_available"][i])
                             / out["p_available"][i])
        if np.isnan(out["alpha_max"][i]):
            res.status = "infeasible"
            res.message = (f"v={p.v} m/s: eta_t P_mot={out['p_available'][i]:.4g} W cannot "
                           "overcome rolling+aero+slip resistance; alpha_max undefined")
        elif p.v == 0.0:
            res.message = "v=0: alpha_max unbounded (eq. 9 divides by v)"
        results.append(res)
    return results


def run(p: AptStaticParams, ctx: RunContext = RunContext()) -> CaseResult:
    """One case: power terms (eqs. 4-8), alpha_max (eq. 9), v_max (eqs. 10-15), arm forces."""
    return run_batch([p], ctx)[0]


TASK = TaskSpec(name="apt_static", version="2", params=AptStaticParams, run=run,
                run_batch=run_batch,
                doc="APT facility static power balance and regulation diagrams (eqs. 1-15)",
                outputs=APT_STATIC_OUTPUTS)
