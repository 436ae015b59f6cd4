"""APT loading-trolley dynamics: reduced multibody model (paper section 5, figs. 10-17).

The paper used ADAMS/View; here a 9-DOF model (see :mod:`tasks.apt.trolley_model` for every
degree of freedom and force element) is brought to static equilibrium with
``scipy.optimize.root`` and then integrated with ``scipy.integrate.solve_ivp`` (implicit
Radau by default: the bearings and the tie rod make it stiff).

Cases of the paper: flat road at constant sideslip (fig. 10), tie-rod force against sideslip
(fig. 11), bearing stiffness sweep (fig. 12), steer angle against tie-rod displacement
(fig. 13), left track sinusoidal / right track flat at 10 km/h with independent trailing arms
or with a stiff bar joining them (figs. 15-17).

Steering input: ``steer_mode="sideslip"`` solves the tie-rod displacement that gives the
requested static sideslip angle (the paper's way of stating its cases); ``"tie_rod"`` imposes
the tie-rod displacement and reports the resulting steer and sideslip angles (fig. 13).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Literal

import numpy as np
from pydantic import model_validator
from scipy.integrate import solve_ivp
from scipy.optimize import root

from tasks.apt import shaft as sh
from tasks.apt.outputs import APT_TROLLEY_OUTPUTS
from tasks.apt.trolley_model import (
    DEL,
    N_DOF,
    PHI,
    PSI,
    THE,
    ZL,
    ZR,
    G,
    TrolleyModel,
    build_model,
)
from tasks.apt.trolley_model import Z as ZC
from tasks.params import P, Params
from tasks.registry import TaskSpec
from tasks.result import CaseResult, RunContext, Series

T_END_MAX = 400.0  # s, longest simulated time a case may ask for


class AptTrolleyParams(Params):
    """One APT trolley on its arm: road, steering, suspension, tyres, bearings, numerics."""

    # --- operating point
    v: float = P(10.0 / 3.6, "m/s", "trolley speed (paper figs. 15-17: 10 km/h)",
                 ge=0.2, le=30.0)
    R: float = P(10.0, "m", "trajectory radius (paper sec. 3: 20 m diameter)", gt=0.5,
                 le=100.0)
    profile: Literal["flat", "sine_left"] = P(
        "flat", "", "road: flat (figs. 10-13) or left track sinusoidal, right flat (15-17)")
    wavelength: float = P(2.5, "m", "sine profile wavelength (paper sec. 5)", gt=0.1, le=100.0)
    amplitude: float = P(0.05, "m", "sine profile amplitude (paper sec. 5: 50 mm)", ge=0.0,
                         le=0.2)
    steer_mode: Literal["sideslip", "tie_rod"] = P(
        "sideslip", "", "sideslip: solve tie-rod travel for sideslip_deg; tie_rod: impose it")
    sideslip_deg: float = P(3.0, "deg", "static sideslip target, degrees (paper: 3 deg), "
                            "+ = steered outwards", ge=-12.0, le=12.0)
    tie_rod_disp: float = P(0.0, "m", "imposed tie-rod actuator displacement "
                            "(steer_mode=tie_rod, fig. 13)", ge=-0.05, le=0.05)
    steer_ramp_time: float = P(0.0, "s", "0: start in the steered equilibrium; > 0: start "
                               "unsteered and ramp the tie rod to its travel (fig. 11)",
                               ge=0.0, le=50.0)
    s: float = P(0.0, "1", "imposed braking slip of both wheels (Fiala longitudinal force)",
                 ge=0.0, le=0.3)
    profile_slope_force: bool = P(
        True, "", "tyre reaction along the road normal of the profile (point-follower "
        "contact on the sec. 5 sine road): adds the travel-direction component -Fz dz_r/ds "
        "at the contact point; False = vertical tyre force only (task version 2)")
    # --- masses and geometry (calibrated, see conf/task/apt_trolley.yaml)
    W_tot: float = P(120.0e3, "N", "static load of the trolley (paper sec. 3: 120 kN)",
                     gt=1.0e3, le=1.0e6)
    m_u: float = P(400.0, "kg", "unsprung mass per side: wheel, hub, brake, half arm "
                   "(calibrated, super-single axle)", gt=10.0, le=3000.0)
    I_xx: float = P(6900.0, "kg m^2", "chassis roll inertia (calibrated: 11.4 t box "
                    "2.5 x 1 m)", gt=0.0, le=1e6)
    I_yy: float = P(9500.0, "kg m^2", "chassis pitch inertia (calibrated: 3 x 1 m)", gt=0.0,
                    le=1e6)
    I_zz: float = P(14500.0, "kg m^2", "trolley yaw inertia (calibrated: 3 x 2.5 m)", gt=0.0,
                    le=1e6)
    h_g: float = P(1.1, "m", "height of the sprung CG above the road (calibrated: steel "
                   "blocks on the chassis)", gt=0.1, le=5.0)
    r_w: float = P(0.54, "m", "wheel radius (385/65 R22.5 super single)", gt=0.1, le=2.0)
    track: float = P(2.0, "m", "distance between the left and right wheel tracks (calibrated)",
                     gt=0.3, le=5.0)
    x_a: float = P(0.0, "m", "axle position ahead of the sprung CG (single axle under CG)",
                   ge=-2.0, le=2.0)
    # --- suspension (trailing arms, wheel rates)
    k_s: float = P(60.0e3, "N/m", "suspension wheel rate per side (calibrated: hydro-pneumatic"
                   ", 0.52 Hz heave)", gt=0.0, le=1e8)
    c_s: float = P(8.0e3, "N s/m", "suspension damping per side (calibrated: heave damping "
                   "ratio 0.22)", ge=0.0, le=1e7)
    bar_stiffness: float = P(0.0, "N/m", "bar joining the two trailing arms, on the difference "
                             "of arm travels: 0 = independent arms (fig. 16), 5e7 = stiff bar "
                             "(fig. 17)", ge=0.0, le=1e9)
    # --- tyres
    k_t: float = P(1.0e6, "N/m", "tyre radial stiffness (super single truck tyre)", gt=0.0,
                   le=1e8)
    c_t: float = P(2.0e3, "N s/m", "tyre radial damping", ge=0.0, le=1e6)
    C_alpha: float = P(800.0e3, "N/rad", "axle cornering stiffness at the static load, scaled "
                       "with load per tyre (same value as apt_static)", gt=0.0, le=1e8)
    C_s: float = P(1.5e6, "N", "axle longitudinal slip stiffness at the static load, scaled "
                   "with load (same as apt_static)", gt=0.0, le=1e8)
    mu0: float = P(0.9, "1", "Fiala peak friction (U_MAX), dry asphalt", gt=0.0, le=2.0)
    mu1: float = P(0.75, "1", "Fiala sliding friction (U_MIN)", gt=0.0, le=2.0)
    contact_half_length: float = P(0.12, "m", "half length of the contact patch (Fiala "
                                   "aligning moment; pneumatic trail a/3 = 4 cm)", gt=0.0,
                                   le=0.5)
    f0: float = P(0.010, "1", "rolling resistance coefficient, eq. 4 (as apt_static)", ge=0.0,
                  le=0.1)
    K: float = P(6.5e-6, "s^2/m^2", "speed-dependent rolling coefficient, eq. 4", ge=0.0,
                 le=1e-3)
    rho: float = P(1.225, "kg/m^3", "air density, eq. 5", gt=0.0, le=2.0)
    S: float = P(3.0, "m^2", "front surface, eq. 5 (as apt_static)", gt=0.0, le=50.0)
    C_x: float = P(0.9, "1", "drag coefficient, eq. 5 (as apt_static)", gt=0.0, le=3.0)
    # --- steering
    r_s: float = P(0.25, "m", "steering arm length (tie rod to kingpin)", gt=0.01, le=2.0)
    t_m: float = P(0.03, "m", "mechanical trail (caster offset)", ge=0.0, le=0.3)
    I_k: float = P(30.0, "kg m^2", "inertia of both wheels about their kingpins", gt=0.0,
                   le=1e4)
    c_k: float = P(500.0, "N m s/rad", "kingpin friction damping", ge=0.0, le=1e6)
    k_tr: float = P(2.0e7, "N/m", "tie rod + actuator stiffness (hydraulic cylinder)", gt=0.0,
                    le=1e10)
    c_tr: float = P(5.0e3, "N s/m", "tie rod + actuator damping", ge=0.0, le=1e8)
    # --- trolley-arm bearings (4 rails x 2 ball-recirculation bearings)
    K_b: float = P(5.0e7, "N/m", "horizontal stiffness of one bearing incl. its mount "
                   "(fig. 12 sweeps it)", gt=1.0e3, le=1.0e10)
    c_b: float = P(5.0e3, "N s/m", "horizontal damping of one bearing", ge=0.0, le=1e8)
    rail_x: float = P(1.2, "m", "rails at x = +-rail_x from the CG", gt=0.05, le=5.0)
    rail_y: float = P(1.1, "m", "rails at y = +-rail_y from the CG", gt=0.05, le=5.0)
    h_b_low: float = P(-0.2, "m", "height of the lower bearing of each rail w.r.t. the CG",
                       ge=-2.0, le=2.0)
    h_b_high: float = P(0.4, "m", "height of the upper bearing of each rail w.r.t. the CG",
                        ge=-2.0, le=2.0)
    rail_misalignment: float = P(0.0, "m", "lateral misfit of the front-left rail (makes the "
                                 "statically indeterminate bearing set load itself)", ge=-0.005,
                                 le=0.005)
    # --- numerics
    method: Literal["Radau", "BDF", "LSODA"] = P("Radau", "", "scipy solve_ivp method")
    rtol: float = P(1.0e-6, "1", "integrator relative tolerance (absolute tolerances scale "
                    "with it)", ge=1e-11, le=1e-2)
    t_settle: float = P(6.0, "s", "simulated time before the measuring window", ge=0.0,
                        le=200.0)
    n_periods: int = P(3, "1", "measuring window in profile periods wavelength/v", ge=1,
                       le=50)
    sample_dt: float = P(0.005, "s", "output sampling step", gt=1e-4, le=0.5)

    @model_validator(mode="after")
    def _check(self) -> AptTrolleyParams:
        if self.W_tot / G <= 2.0 * self.m_u:
            raise ValueError(f"W_tot={self.W_tot} N leaves no sprung mass with m_u={self.m_u}")
        if self.h_b_low >= self.h_b_high:
            raise ValueError(f"h_b_low={self.h_b_low} must be below h_b_high={self.h_b_high}")
        if self.mu1 > self.mu0:
            raise ValueError(f"mu1={self.mu1} (sliding) must not exceed mu0={self.mu0}")
        if self.steer_ramp_time > self.t_settle:
            raise ValueError(f"steer_ramp_time={self.steer_ramp_time} s must end before the "
                             f"measuring window (t_settle={self.t_settle} s)")
        t_end = self.t_settle + self.n_periods * self.wavelength / self.v
        if t_end > T_END_MAX:
            raise ValueError(f"t_settle + n_periods*wavelength/v = {t_end:.1f} s exceeds "
                             f"{T_END_MAX} s (fields t_settle, n_periods, wavelength, v)")
        return self


# ---------------------------------------------------------------- equilibrium

_QSCALE = np.array([1e-3, 1e-3, 1e-2, 1e-3, 1e-3, 1e-3, 1e-2, 1e-2, 1e-2])
_FSCALE = 1e3


@dataclass(frozen=True)
class RootInfo:
    """How a static equilibrium was found: scipy's flag and message, residual evaluations,
    and the largest generalised force left (N)."""

    success: bool
    nfev: int
    residual: float
    message: str


def equilibrium(m: TrolleyModel, u_fixed: float | None = None
                ) -> tuple[np.ndarray, float, RootInfo]:
    """Static equilibrium on the flat road at t = 0: (q, tie-rod displacement u, info).

    The tie-rod travel is ``u_fixed`` if given, else set by ``steer_mode``: solved for the
    target sideslip, or the imposed ``tie_rod_disp``.
    """
    p = m.p
    u_imp = p.tie_rod_disp if u_fixed is None else u_fixed
    mode = "tie_rod" if u_fixed is not None else p.steer_mode
    qd0 = np.zeros(N_DOF)
    Fz0 = 0.5 * p.W_tot
    q0 = np.zeros(N_DOF)
    q0[[ZL, ZR]] = -Fz0 / p.k_t
    q0[ZC] = q0[ZL]
    alpha_t = np.deg2rad(p.sideslip_deg)
    if mode == "sideslip":
        q0[DEL] = alpha_t

        def fun(x: np.ndarray) -> np.ndarray:
            q, u = x[:N_DOF] * _QSCALE, x[N_DOF] * 1e-2
            Q, _, _ = m.generalized_forces(0.0, q, qd0, u)
            return np.append(Q / _FSCALE, (q[DEL] - q[PSI] - alpha_t) * 1e3)

        x0 = np.append(q0 / _QSCALE, p.r_s * alpha_t / 1e-2)
    else:
        q0[DEL] = u_imp / p.r_s

        def fun(x: np.ndarray) -> np.ndarray:
            Q, _, _ = m.generalized_forces(0.0, x * _QSCALE, qd0, u_imp)
            return Q / _FSCALE

        x0 = q0 / _QSCALE
    sol = root(fun, x0, method="hybr", options={"xtol": 1e-12})
    if mode == "sideslip":
        q, u = sol.x[:N_DOF] * _QSCALE, float(sol.x[N_DOF] * 1e-2)
    else:
        q, u = sol.x * _QSCALE, u_imp
    Q, _, _ = m.generalized_forces(0.0, q, qd0, u)
    return q, u, RootInfo(success=bool(sol.success), nfev=int(sol.nfev),
                          residual=float(np.max(np.abs(Q))), message=str(sol.message))


# ---------------------------------------------------------------- outputs

def _amp(x: np.ndarray) -> float:
    return float(0.5 * (np.max(x) - np.min(x)))


@dataclass
class TrolleyHistory:
    """A trolley run on its sample grid t (s): states, tyre and bearing forces, checks.

    ``q``/``qd`` (n, 9) generalised coordinates and speeds (m, rad; m/s, rad/s); tyre loads
    ``Fz``, ``Fy``, ``Fx``, ``F_lat``, ``Fx_slope`` (n, 2) N, sideslip ``alpha`` (n, 2) rad,
    road height ``zr`` (n, 2) m, aligning moments ``Mz`` (n, 2) N m; tie-rod force ``F_tr``
    N and actuator travel ``u`` m; bearing forces ``Fbx``/``Fby`` (n, k) N, the arm's
    axial/tangential force N, the largest bearing force N and the bearing moments N m;
    residuals of the vertical, lateral, longitudinal force balances N; ``energy`` and the
    non-conservative work ``work_nc`` J. After a full run: ``shaft`` (the central-shaft
    loads) and ``state`` (the dense solution y(t)).
    """

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    Fz: np.ndarray
    Fy: np.ndarray
    Fx: np.ndarray
    F_lat: np.ndarray
    alpha: np.ndarray
    zr: np.ndarray
    Mz: np.ndarray
    Fx_slope: np.ndarray
    F_tr: np.ndarray
    Fbx: np.ndarray
    Fby: np.ndarray
    arm_axial: np.ndarray
    arm_tangential: np.ndarray
    bearing_max: np.ndarray
    bearing_Mx: np.ndarray
    bearing_My: np.ndarray
    bearing_Mz: np.ndarray
    res_vert: np.ndarray
    res_lat: np.ndarray
    res_lon: np.ndarray
    energy: np.ndarray
    work_nc: np.ndarray
    u: np.ndarray
    shaft: ShaftLoads | None = None
    state: Callable[[np.ndarray], np.ndarray] | None = None


@dataclass(frozen=True)
class ShaftLoads:
    """Central-shaft loads of the four-trolley facility on the window grid t (s): force F
    (n, 3) N and moment M (n, 3) N m at the shaft, motor torque ``drive`` N m, trolley 0's
    arm loads F0 N / M0 N m, its resistance power ``p_res`` W and profile power ``p_vert``
    W."""

    t: np.ndarray
    F: np.ndarray
    M: np.ndarray
    drive: np.ndarray
    F0: np.ndarray
    M0: np.ndarray
    p_res: np.ndarray
    p_vert: np.ndarray


def _outputs(m: TrolleyModel, t: np.ndarray, Y: np.ndarray, u: np.ndarray,
             ud: np.ndarray) -> TrolleyHistory:
    """The history of states Y (n, 19) at times t under steering input u, ud."""
    q, qd = Y[:, :N_DOF], Y[:, N_DOF:2 * N_DOF]
    Q, ty, _ = m.generalized_forces(t, q, qd, u, ud)
    acc = Q / m.mass
    Fbx, Fby = m.bearing_forces(q, qd)
    p = m.p
    F_tr = p.k_tr * (u - p.r_s * q[:, DEL]) + p.c_tr * (ud - p.r_s * qd[:, DEL])
    # force balances (independent of the assembly: external loads vs mass x acceleration)
    vert = ty["Fz"].sum(-1) - p.W_tot - (m.m_s * acc[:, ZC] + p.m_u * (acc[:, ZL] + acc[:, ZR]))
    F_c = m.m_tot * p.v**2 / p.R
    lat = ty["Fy"].sum(-1) + Fby.sum(-1) - F_c - m.cor * qd[:, 0] - m.m_tot * acc[:, 1]
    lon = (ty["Fx"].sum(-1) + Fbx.sum(-1) - 0.5 * p.rho * p.S * p.C_x * p.v**2
           + m.cor * qd[:, 1] - m.m_tot * acc[:, 0])
    r_b = m.r_b
    return TrolleyHistory(
        t=t, q=q, qd=qd, Fz=ty["Fz"], Fy=ty["Fy"], Fx=ty["Fx"],
        F_lat=ty["F_lat"], alpha=ty["alpha"], zr=ty["zr"], Mz=ty["Mz"],
        Fx_slope=ty["Fx_slope"],
        F_tr=F_tr, Fbx=Fbx, Fby=Fby,
        arm_axial=Fby.sum(-1), arm_tangential=Fbx.sum(-1),
        bearing_max=np.sqrt(Fbx**2 + Fby**2).max(-1),
        bearing_Mx=-(Fby * r_b[:, 2]).sum(-1), bearing_My=(Fbx * r_b[:, 2]).sum(-1),
        bearing_Mz=(Fby * r_b[:, 0] - Fbx * r_b[:, 1]).sum(-1),
        res_vert=vert, res_lat=lat, res_lon=lon,
        energy=m.energy(t, q, qd, u),
        work_nc=Y[:, 2 * N_DOF], u=u,
    )


def _static_scalars(res: CaseResult, o: TrolleyHistory, p: AptTrolleyParams, u: float) -> None:
    """Scalars of the (target) static equilibrium, ``o`` evaluated at that one state."""
    i = 0
    res.add("Fz_left_static", o.Fz[i, 0], "N")
    res.add("Fz_right_static", o.Fz[i, 1], "N")
    res.add("Fz_sum_static", o.Fz[i].sum(), "N")
    res.add("Fy_left_static", -o.F_lat[i, 0], "N")       # outward side force, + outwards
    res.add("Fy_right_static", -o.F_lat[i, 1], "N")
    res.add("Fx_left_static", -o.Fx[i, 0], "N")          # drag on the pavement, + backwards
    res.add("Fx_right_static", -o.Fx[i, 1], "N")
    res.add("side_force_over_weight_static", -o.F_lat[i].sum() / p.W_tot, "1")
    res.add("sideslip_static", o.alpha[i].mean(), "rad")
    res.add("sideslip_static_deg", np.rad2deg(o.alpha[i].mean()), "deg")
    res.add("steer_angle", o.q[i, DEL], "rad")
    res.add("steer_angle_deg", np.rad2deg(o.q[i, DEL]), "deg")
    res.add("yaw_static", o.q[i, PSI], "rad")
    res.add("roll_static", o.q[i, PHI], "rad")
    res.add("tie_rod_travel_static", u, "m")
    res.add("tie_rod_force_static", o.F_tr[i], "N")
    res.add("aligning_moment_static", o.Mz[i].sum(), "N m")
    res.add("arm_axial_force_static", o.arm_axial[i], "N")
    res.add("arm_tangential_force_static", o.arm_tangential[i], "N")
    res.add("trolley_power_static", o.arm_tangential[i] * p.v, "W")
    res.add("bearing_force_max_static", o.bearing_max[i], "N")
    res.add("bearing_moment_roll_static", o.bearing_Mx[i], "N m")
    res.add("bearing_moment_pitch_static", o.bearing_My[i], "N m")
    res.add("bearing_moment_yaw_static", o.bearing_Mz[i], "N m")


def _window_scalars(res: CaseResult, o: TrolleyHistory, w: np.ndarray, W_tot: float) -> None:
    """Scalars over the measuring window (boolean mask w); the right/left ratio is nan
    when the left wheel does not oscillate (amplitude below 1e-6 of the static load)."""
    Fz, q = o.Fz[w], o.q[w]
    amp_l, amp_r = _amp(Fz[:, 0]), _amp(Fz[:, 1])
    res.add("Fz_left_mean", Fz[:, 0].mean(), "N")
    res.add("Fz_right_mean", Fz[:, 1].mean(), "N")
    res.add("Fz_left_amp", amp_l, "N")
    res.add("Fz_right_amp", amp_r, "N")
    res.add("Fz_left_min", Fz[:, 0].min(), "N")
    res.add("Fz_right_min", Fz[:, 1].min(), "N")
    res.add("Fz_amp_ratio_right_left", amp_r / amp_l if amp_l > 1e-6 * W_tot else float("nan"),
            "1")
    res.add("wheel_lift_off", bool(np.any(Fz <= 0.0)), "")
    res.add("z_left_amp", _amp(q[:, ZL]), "m")
    res.add("z_right_amp", _amp(q[:, ZR]), "m")
    res.add("heave_amp", _amp(q[:, ZC]), "m")
    res.add("roll_amp", _amp(q[:, PHI]), "rad")
    res.add("pitch_amp", _amp(q[:, THE]), "rad")
    res.add("arm_axial_force_mean", o.arm_axial[w].mean(), "N")
    res.add("arm_axial_force_amp", _amp(o.arm_axial[w]), "N")
    res.add("arm_tangential_force_mean", o.arm_tangential[w].mean(), "N")
    res.add("tie_rod_force_mean", o.F_tr[w].mean(), "N")
    res.add("tie_rod_force_amp", _amp(o.F_tr[w]), "N")
    res.add("bearing_force_max", o.bearing_max[w].max(), "N")
    res.add("bearing_moment_roll_amp", _amp(o.bearing_Mx[w]), "N m")


def simulate(p: AptTrolleyParams, road_shift: float = 0.0
             ) -> tuple[CaseResult, TrolleyHistory | None]:
    """Equilibrium + time integration; returns the result and the raw output arrays
    (``o.state`` is the dense solution y(t)). ``road_shift`` (s) advances the sine
    profile (the trolley sees at time t the road of t + road_shift): the four-arm direct
    check of the shaft composition runs one trolley per arm with it."""
    m = build_model(p)
    m.road_shift = road_shift
    q_eq, u, info = equilibrium(m)
    q_start = q_eq
    if info.residual <= 1e-7 * p.W_tot and p.steer_ramp_time > 0.0:
        q_start, _, info0 = equilibrium(m, u_fixed=0.0)       # unsteered start
        info = RootInfo(success=info0.success, nfev=info.nfev + info0.nfev,
                        residual=max(info.residual, info0.residual), message=info0.message)
        m.u_start, m.t_ramp = 0.0, p.steer_ramp_time
    m.u_end = u
    if info.residual > 1e-7 * p.W_tot:        # judged on the force residual itself
        return CaseResult(status="not_converged",
                          message=f"static equilibrium failed: {info.message} "
                                  f"(max |Q| = {info.residual:.3g})",
                          nfev=info.nfev, residual=info.residual), None
    period = p.wavelength / p.v
    t_end = p.t_settle + p.n_periods * period
    n_s = int(round(t_end / p.sample_dt)) + 1
    t_eval = np.linspace(0.0, t_end, n_s)
    y0 = np.concatenate([q_start, np.zeros(N_DOF), [0.0]])
    scale = np.concatenate([np.array([1e-2, 1e-2, 0.05, 1e-2, 1e-2, 1e-2, 0.05, 0.05, 1e-2]),
                            np.array([0.1, 0.1, 0.5, 0.1, 0.1, 0.1, 0.5, 0.5, 0.1]), [1e3]])
    sol = solve_ivp(m.rhs_fast, (0.0, t_end), y0, method=p.method, t_eval=t_eval,
                    rtol=p.rtol, atol=p.rtol * scale, dense_output=True)
    if sol.status != 0 or sol.y.shape[1] != n_s:
        return CaseResult(status="failed", message=f"solve_ivp: {sol.message}",
                          nfev=int(sol.nfev)), None
    o = _outputs(m, sol.t, sol.y.T, *m.steer_input(sol.t))
    y_eq = np.concatenate([q_eq, np.zeros(N_DOF), [0.0]])[None, :]
    o_eq = _outputs(m, np.zeros(1), y_eq, np.full(1, u), np.zeros(1))
    w = sol.t >= p.t_settle - 1e-12
    e_res = o.energy - o.energy[0] - o.work_nc
    e_scale = max(float(np.ptp(o.energy)), float(np.max(np.abs(o.work_nc))), 1.0)
    bal = max(np.max(np.abs(o.res_vert)), np.max(np.abs(o.res_lat)),
              np.max(np.abs(o.res_lon)))
    res = CaseResult(status="ok",
                     message=f"equilibrium in {info.nfev} evals; {p.method}: "
                             f"{len(sol.t)} samples, {sol.nfev} rhs evals",
                     iterations=int(sol.t.size), nfev=int(sol.nfev) + info.nfev,
                     residual=float(np.max(np.abs(e_res)) / e_scale))
    _static_scalars(res, o_eq, p, u)
    # flat road: the end state must be the static equilibrium (ramped runs settle into it)
    dq = np.abs(sol.y[:N_DOF, -1] - q_eq) if p.profile == "flat" else np.full(N_DOF, np.nan)
    res.add("settle_error_translation", float(np.max(dq[[0, 1, ZC, ZL, ZR]])), "m")
    res.add("settle_error_rotation", float(np.max(dq[[PHI, THE, PSI, DEL]])), "rad")
    _window_scalars(res, o, w, p.W_tot)
    res.add("energy_residual", float(np.max(np.abs(e_res))), "J")
    res.add("energy_residual_rel", float(np.max(np.abs(e_res)) / e_scale), "1")
    res.add("force_balance_residual", float(bal), "N")
    res.add("equilibrium_residual", info.residual, "N")
    res.add("rhs_evals", int(sol.nfev), "1")
    _series(res, o)
    o.shaft = _shaft(res, m, sol.sol, p)
    o.state = sol.sol
    return res, o


def _shaft(res: CaseResult, m: TrolleyModel, state: Callable[[np.ndarray], np.ndarray],
           p: AptTrolleyParams) -> ShaftLoads:
    """Central-shaft loads of the four-trolley facility (fig. 14), see tasks.apt.shaft.

    Evaluated on a uniform grid of the measuring window (n_periods whole periods, right end
    excluded) so that window means of periodic signals are spectrally accurate.
    """
    period = p.wavelength / p.v
    t0 = p.t_settle
    omega = p.v / p.R
    n_per = max(16, math.ceil(period / p.sample_dt))
    t = t0 + period / n_per * np.arange(p.n_periods * n_per)
    F, M = sh.compose(sh.shifted_loads(m, state, t0, period), t, t0, omega)
    drive = -M[:, 2]                                       # motor torque on the shaft
    y0 = state(t).T                                        # trolley 0, unshifted
    q0, qd0 = y0[:, :N_DOF], y0[:, N_DOF:2 * N_DOF]
    F0, M0 = sh.arm_loads(m, q0, qd0)
    p_res = sh.resistance_power(m, t, q0, qd0)
    p_slope = sh.slope_power(m, t, q0, qd0)
    p_damp = sh.damper_power(m, t, q0, qd0)
    ty = m.tyres(t, q0, qd0)
    p_vert = (ty["Fz"] * ty["zrd"]).sum(-1)
    # power of the tyres' horizontal forces and aligning moments (slope force included) on
    # the chassis' motion relative to its arm (+ into the trolley)
    p_rel = (qd0 * (ty["Fx"] @ m.J_cx + ty["Fy"] @ m.J_cy)).sum(-1) + (
        qd0[:, PSI] - qd0[:, DEL]) * ty["Mz"].sum(-1)
    if p.n_periods >= 2:
        y1 = state(t[:n_per] + period).T
        _, M1 = sh.arm_loads(m, y1[:, :N_DOF], y1[:, N_DOF:2 * N_DOF])
        per_err = float(np.max(np.abs(M1 - M0[:n_per])))
    else:
        per_err = float("nan")
    for i, ax in ((0, "x"), (1, "y")):
        res.add(f"shaft_torque_bending_{ax}_mean", M[:, i].mean(), "N m")
        res.add(f"shaft_torque_bending_{ax}_ptp", np.ptp(M[:, i]), "N m")
    res.add("shaft_torque_bending_max", np.hypot(M[:, 0], M[:, 1]).max(), "N m")
    res.add("shaft_torque_drive_mean", drive.mean(), "N m")
    res.add("shaft_torque_drive_ptp", np.ptp(drive), "N m")
    res.add("shaft_force_max", np.hypot(F[:, 0], F[:, 1]).max(), "N")
    res.add("shaft_drive_power_mean", drive.mean() * omega, "W")
    res.add("trolley_resistance_power_mean", p_res.mean(), "W")
    res.add("trolley_slope_power_mean", p_slope.mean(), "W")
    p_road = p_res.mean() + p_slope.mean()
    res.add("shaft_power_balance_residual_rel",
            abs(drive.mean() * omega - sh.N_ARMS * p_road)
            / max(sh.N_ARMS * abs(p_road), 1e-300), "1")
    res.add("profile_vertical_power_mean", p_vert.mean(), "W")
    res.add("trolley_damper_power_mean", p_damp.mean(), "W")
    res.add("trolley_tyre_relative_power_mean", -p_rel.mean(), "W")
    res.add("shaft_periodicity_error", per_err, "N m")
    res.add("track_wavelengths", 2.0 * math.pi * p.R / p.wavelength, "1")
    res.series["shaft/torque"] = Series(t, np.c_[M[:, :2], drive], "N m",
                                        labels=("bending_X", "bending_Y", "drive"))
    res.series["shaft/force"] = Series(t, F[:, :2], "N", labels=("X", "Y"))
    rot = sh.ground_to_arm(M, omega * (t - t0))
    res.series["shaft/torque_rotating"] = Series(
        t, np.c_[rot[:, :2], drive], "N m",
        labels=("bending_tangential", "bending_radial", "drive"))
    res.series["arm/moment_at_shaft"] = Series(t, M0, "N m", labels=("x", "y", "z"))
    return ShaftLoads(t=t, F=F, M=M, drive=drive, F0=F0, M0=M0, p_res=p_res, p_vert=p_vert)


def _series(res: CaseResult, o: TrolleyHistory) -> None:
    """Time histories of a run for the recording and the series store."""
    t = o.t
    lr = ("left", "right")
    res.series["wheel/load"] = Series(t, o.Fz, "N", labels=lr)
    res.series["wheel/displacement"] = Series(t, o.q[:, [ZL, ZR]], "m", labels=lr)
    res.series["wheel/side_force"] = Series(t, -o.F_lat, "N", labels=lr)
    res.series["wheel/slope_force"] = Series(t, o.Fx_slope, "N", labels=lr)  # + forward
    res.series["wheel/sideslip"] = Series(t, o.alpha, "rad", labels=lr)
    res.series["road/height"] = Series(t, o.zr, "m", labels=lr)
    res.series["chassis/heave"] = Series(t, o.q[:, ZC], "m")
    res.series["chassis/roll_pitch_yaw"] = Series(t, o.q[:, [PHI, THE, PSI]], "rad",
                                                  labels=("roll", "pitch", "yaw"))
    res.series["arm/force"] = Series(t, np.c_[o.arm_axial, o.arm_tangential], "N",
                                     labels=("axial", "tangential"))
    res.series["steering/tie_rod_force"] = Series(t, o.F_tr, "N")
    res.series["steering/actuator_travel"] = Series(t, o.u, "m")
    res.series["steering/steer_angle"] = Series(t, o.q[:, DEL], "rad")
    res.series["bearings/force_max"] = Series(t, o.bearing_max, "N")
    res.series["bearings/moment"] = Series(
        t, np.c_[o.bearing_Mx, o.bearing_My, o.bearing_Mz], "N m",
        labels=("roll", "pitch", "yaw"))
    res.series["check/energy_residual"] = Series(
        t, o.energy - o.energy[0] - o.work_nc, "J")


def run(p: AptTrolleyParams, ctx: RunContext = RunContext()) -> CaseResult:
    """Static equilibrium and time history of one trolley case."""
    # numeric errors propagate: pipeline/execute.py stores them as failed with file:line
    res, _ = simulate(p)
    return res


TASK = TaskSpec(name="apt_trolley", version="4", params=AptTrolleyParams, run=run,
                doc="APT trolley reduced multibody model (9 DOF, Fiala tyres, bearings)",
                outputs=APT_TROLLEY_OUTPUTS)
