"""Task ``cam_follower``: LARM cam test-bed model (fig. 6-7, eq. 17-18, Table II).

One camshaft revolution (or ``n_revs``) at constant motor speed, starting from static
equilibrium in the middle of the base-circle dwell, with unilateral cam-follower contact
(jump when the contact force would turn tensile, re-contact when the gap closes). Outputs:
follower acceleration peaks, contact force extremes, contact-loss flag and first loss, impact
speeds, the energy balance of the run and, optionally, the contact-loss onset speed found by
a scan plus a root find on speed.

With ``drive = "dc_motor"`` the camshaft is driven by an open-loop DC gearmotor (torque
b (Omega_set - omega_m), see :mod:`tasks.cam.follower_model`) instead of a constant speed;
the run follows the cam angle (n_revs revolutions or a stall) and reports the shaft-speed
ratio, the continuous-motion flag and, optionally, the lowest set speed with continuous
motion (``find_low_limit``), the paper's ~100 rpm actuator limit (sec. 6.2).

``model`` selects the equations: ``two_dof`` (default) is the fig. 7 model, eq. 17-18, whose
dofs are the follower translation y_rfs and, with the compliant camshaft, the cam rotation
(the fig. 1 layout, its massless follower and ground springs in series with the contact);
``five_dof_gap`` is the fig. 2 model (:mod:`tasks.cam.five_dof`: spring, follower, roller
and cam masses, cam rotation, roller-pin clearance g_f, Table II cam mass m_c), at constant
motor speed; it reports the same follower/contact outputs plus the pin and cam-bearing
quantities and the 2-dof equivalents of its chain.
"""

from __future__ import annotations

import math
from typing import Literal

import numpy as np
from pydantic import model_validator
from scipy.optimize import brentq

from tasks.cam.contact_run import Integration
from tasks.cam.five_dof import FiveDofPhysics, FiveDofRun, equivalents, simulate5
from tasks.cam.follower_model import FollowerPhysics, Simulation, simulate
from tasks.cam.outputs import CAM_FOLLOWER_OUTPUTS
from tasks.cam.profiles import CircularArcCam, geometry_problem
from tasks.params import P, Params
from tasks.registry import TaskSpec
from tasks.result import CaseResult, RunContext, Series


class CamFollowerParams(Params):
    """LARM three-circular-arc cam with translating roller follower (fig. 7)."""

    speed_rpm: float = P(176.0, "rpm", "camshaft speed (paper sec. 6.2: 176 rpm, 0.34 s/rev)",
                         gt=1.0, le=2000.0)
    m_f: float = P(0.325, "kg", "follower mass m_f (Table II)", gt=0.0, le=100.0)
    m_r: float = P(0.040, "kg", "roller mass m_r (Table II)", ge=0.0, le=100.0)
    m_s: float = P(0.018, "kg", "spring mass m_s (Table II)", ge=0.0, le=100.0)
    c_rfs: float = P(10.0, "N s/m", "internal damping of roller-follower-spring c_rfs (Table II)",
                     ge=0.0, le=1e5)
    k_s: float = P(235.0, "N/m", "return spring stiffness k_s (Table II)", ge=0.0, le=1e8)
    k_c: float = P(1.0e7, "N/m", "cam-follower contact stiffness k_c (Table II)",
                   gt=1e3, le=1e11)
    c_c: float = P(200.0, "N s/m", "contact damping c_c (not in Table II; chosen: damping "
                   "ratio 0.05 of the contact mode, 2*0.05*sqrt(k_c*m))", ge=0.0, le=1e6)
    k_T: float = P(5.0e4, "N m/rad", "camshaft torsional stiffness k_T (Table II)",
                   gt=1.0, le=1e10)
    J_c: float = P(3.76e-3, "kg m^2", "cam moment of inertia J_c (Table II)", gt=1e-7, le=1e3)
    c_T: float = P(0.5, "N m s/rad", "camshaft torsional damping (not in Table II; chosen: "
                   "damping ratio ~0.02 of the torsion mode)", ge=0.0, le=1e5)
    spring_preload: float = P(22.0, "N", "return-spring force on the base circle, F0 = "
                              "k_s (y_g0 - y_rfs0) in eq. 17; calibrated so that contact is "
                              "lost above ~200 rpm (sec. 6.2)", ge=0.0, le=1e5)
    mu_guide: float = P(0.05, "1", "friction coefficient of the follower guide; Q = mu |P "
                        "tan(phi)| (eq. 18 reading; chosen, lubricated bushing)", ge=0.0, le=1.0)
    friction_v_reg: float = P(1e-3, "m/s", "speed scale of the tanh regularisation of Q",
                              gt=1e-8, le=1.0)
    gravity: float = P(9.81, "m/s^2", "gravity along -y (follower above the cam; chosen)",
                       ge=0.0, le=100.0)
    base_radius: float = P(0.040, "m", "cam base-circle radius (chosen LARM-like geometry)",
                           gt=1e-3, le=1.0)
    lift: float = P(0.010, "m", "total follower lift h (chosen)", gt=1e-5, le=0.5)
    nose_radius: float = P(0.015, "m", "nose-circle radius (chosen)", gt=1e-4, le=1.0)
    flank_radius: float = P(0.100, "m", "convex flank-arc radius (chosen)", gt=1e-3, le=10.0)
    roller_radius: float = P(0.010, "m", "roller radius (chosen)", ge=0.0, le=0.5)
    compliant_camshaft: bool = P(True, "", "camshaft as torsional spring k_T + inertia J_c "
                                 "(False: rigid, theta = Omega t)")
    n_revs: int = P(1, "1", "camshaft revolutions simulated; outputs over the last one",
                    ge=1, le=20)
    rtol: float = P(1e-7, "1", "relative tolerance of solve_ivp (DOP853)", ge=1e-12, le=1e-3)
    sample_rate: float = P(20000.0, "Hz", "output sampling rate", ge=100.0, le=1e6)
    find_onset: bool = P(False, "", "also locate the contact-loss onset speed (scan + brentq)")
    onset_lo_rpm: float = P(100.0, "rpm", "onset search: lowest speed", gt=1.0, le=2000.0)
    onset_hi_rpm: float = P(300.0, "rpm", "onset search: highest speed", gt=1.0, le=2000.0)
    onset_scan_step_rpm: float = P(25.0, "rpm", "onset search: coarse scan step", gt=0.1,
                                   le=500.0)
    onset_xtol_rpm: float = P(0.5, "rpm", "onset search: brentq tolerance", gt=1e-4, le=50.0)
    model: Literal["two_dof", "five_dof_gap"] = P(
        "two_dof", "", "equations: two_dof = fig. 7 model, eq. 17-18 (follower translation + "
        "cam rotation through k_T); five_dof_gap = fig. 2 model (spring, follower, roller "
        "and cam masses, cam rotation, roller-pin gap; equations F2-1..F2-9 of "
        "tasks/cam/five_dof.py); there c_rfs is the spring damper c_s and k_c, c_c are "
        "unused (k_r, c_r, k_f, k_g replace them)")
    m_c: float = P(0.374, "kg", "five_dof_gap: cam mass m_c (Table II)", gt=0.0, le=100.0)
    k_sf: float = P(5.0e7, "N/m", "five_dof_gap: spring-seat stiffness between spring mass "
                    "and follower (chosen: steel retainer on a 20 mm shoulder)", gt=1e3, le=1e12)
    c_sf: float = P(50.0, "N s/m", "five_dof_gap: spring-seat damping (chosen: ratio ~0.03)",
                    ge=0.0, le=1e6)
    k_f: float = P(1.6e8, "N/m", "five_dof_gap: follower stem + roller pin k_f (chosen: eq. 1 "
                   "EA/L, steel, d = 10 mm, L = 100 mm)", gt=1e3, le=1e12)
    c_f: float = P(100.0, "N s/m", "five_dof_gap: follower structural damping c_f (chosen: "
                   "ratio 0.02 of the roller-on-stem mode)", ge=0.0, le=1e6)
    pin_gap: float = P(20.0e-6, "m", "five_dof_gap: gap g_f, total radial clearance of the "
                       "roller pin (chosen: needle bearing, C3 class)", ge=0.0, le=1e-3)
    k_r: float = P(2.5e7, "N/m", "five_dof_gap: roller + pin bearing + line contact k_r "
                   "(chosen; with k_f, k_g the series stiffness is 1.04e7 ~ Table II k_c)",
                   gt=1e3, le=1e12)
    c_r: float = P(0.0, "N s/m", "five_dof_gap: roller-cam contact damping (fig. 2 draws "
                   "none)", ge=0.0, le=1e6)
    k_g: float = P(2.0e7, "N/m", "five_dof_gap: ground stiffness k_g of the cam (camshaft "
                   "bending + bearings + frame; chosen)", gt=1e3, le=1e12)
    c_g: float = P(270.0, "N s/m", "five_dof_gap: ground damping c_g (chosen: ratio 0.05 of "
                   "the cam-on-ground mode)", ge=0.0, le=1e6)
    drive: Literal["constant_speed", "dc_motor"] = P(
        "constant_speed", "", "camshaft drive: constant motor speed (the paper's model of "
        "fig. 7) or an open-loop armature-controlled DC gearmotor, T_m = b (Omega_set - "
        "omega_m) with V = k_e Omega_set (chosen actuator model, sec. 6.2 low-speed limit)")
    motor_gain: float = P(0.0135, "N m s/rad", "DC motor torque-speed slope b = k_t k_e / R "
                          "referred to the camshaft (dc_motor drive); calibrated so that "
                          "continuous motion is lost below ~100 rpm (sec. 6.2)",
                          gt=1e-6, le=1e4)
    motor_inertia: float = P(6.5e-4, "kg m^2", "rotor + gearbox inertia J_m referred to the "
                             "camshaft (dc_motor drive); chosen: a 6.5e-6 kg m^2 rotor "
                             "(small 10-20 W DC motor) through a 10:1 gearbox", gt=1e-7, le=1e3)
    stall_time_factor: float = P(3.0, "1", "dc_motor drive: time limit of a run in nominal "
                                 "periods 2 pi / Omega_set per revolution simulated; not "
                                 "reaching the end angle by then counts as a stall",
                                 ge=1.1, le=100.0)
    find_low_limit: bool = P(False, "", "dc_motor drive: also locate the lowest set speed "
                             "with continuous motion (scan + brentq)")
    low_lo_rpm: float = P(40.0, "rpm", "low-limit search: lowest set speed", gt=1.0,
                          le=2000.0)
    low_hi_rpm: float = P(200.0, "rpm", "low-limit search: highest set speed", gt=1.0,
                          le=2000.0)
    low_scan_step_rpm: float = P(20.0, "rpm", "low-limit search: coarse scan step", gt=0.1,
                                 le=500.0)
    low_xtol_rpm: float = P(0.1, "rpm", "low-limit search: brentq tolerance", gt=1e-4,
                            le=50.0)

    @model_validator(mode="after")
    def _check(self) -> CamFollowerParams:
        problem = geometry_problem(self.base_radius, self.lift, self.nose_radius,
                                   self.flank_radius, self.roller_radius)
        if problem:
            raise ValueError(problem)
        if self.onset_lo_rpm >= self.onset_hi_rpm:
            raise ValueError("onset_lo_rpm must be below onset_hi_rpm")
        if self.low_lo_rpm >= self.low_hi_rpm:
            raise ValueError("low_lo_rpm must be below low_hi_rpm")
        if self.model == "five_dof_gap" and (self.drive != "constant_speed"
                                              or not self.compliant_camshaft):
            raise ValueError("model = 'five_dof_gap' needs drive = 'constant_speed' and "
                             "compliant_camshaft = true (fig. 2 has the camshaft k_T, J_c)")
        if self.find_low_limit and self.drive != "dc_motor":
            raise ValueError("find_low_limit needs drive = 'dc_motor' (a constant-speed "
                             "drive never stalls)")
        return self

    @property
    def mass(self) -> float:
        """Equivalent moving mass m_f + m_r + m_s (kg), fig. 7."""
        return self.m_f + self.m_r + self.m_s

    def cam(self) -> CircularArcCam:
        return CircularArcCam(self.base_radius, self.lift, self.nose_radius, self.flank_radius,
                              self.roller_radius)

    def integration(self) -> Integration:
        """The integrator settings of this case (sample rate, rtol)."""
        return Integration(sample_rate=self.sample_rate, rtol=self.rtol)

    def physics(self) -> FollowerPhysics:
        return FollowerPhysics(
            mass=self.mass, k_s=self.k_s, preload=self.spring_preload, c_rfs=self.c_rfs,
            k_c=self.k_c, c_c=self.c_c, mu_guide=self.mu_guide, v_reg=self.friction_v_reg,
            gravity=self.gravity, k_T=self.k_T, c_T=self.c_T, J_c=self.J_c,
            compliant_shaft=self.compliant_camshaft, cam=self.cam(), drive=self.drive,
            motor_gain=self.motor_gain, J_m=self.motor_inertia)

    def physics5(self) -> FiveDofPhysics:
        """Fig. 2 physics (five_dof_gap)."""
        return FiveDofPhysics(
            m_s=self.m_s, m_f=self.m_f, m_r=self.m_r, m_c=self.m_c, k_s=self.k_s,
            c_s=self.c_rfs, preload=self.spring_preload, k_sf=self.k_sf, c_sf=self.c_sf,
            k_f=self.k_f, c_f=self.c_f, gap=self.pin_gap, k_r=self.k_r, c_r=self.c_r,
            k_g=self.k_g, c_g=self.c_g, mu_guide=self.mu_guide, v_reg=self.friction_v_reg,
            gravity=self.gravity, k_T=self.k_T, c_T=self.c_T, J_c=self.J_c, cam=self.cam())


def omega_of(speed_rpm: float) -> float:
    """Camshaft speed in rad/s from rpm."""
    return speed_rpm * 2.0 * math.pi / 60.0


def run_speed(p: CamFollowerParams, speed_rpm: float, active_only: bool = False) -> Simulation:
    """Simulate ``p.n_revs`` revolutions at the given speed (rpm) from mid-dwell; with
    ``active_only`` only the lift event: from 0.1 rad before the rise to 1 rad after the
    return (the base-circle dwell starts and ends at static equilibrium)."""
    Om = omega_of(speed_rpm)
    if p.model == "five_dof_gap":
        return run_speed5(p, speed_rpm, active_only)
    if p.drive == "dc_motor":   # follow the cam angle; the time is only a limit
        if active_only:
            th0 = math.pi - p.cam().rise_angle - 0.1
            th1 = math.pi + p.cam().rise_angle + 1.0
        else:
            th0, th1 = 0.0, p.n_revs * 2.0 * math.pi
        return simulate(p.physics(), Om, p.stall_time_factor * (th1 - th0) / Om, theta0=th0,
                        how=p.integration(), theta_end=th1)
    if active_only:
        psi_bf = p.cam().rise_angle
        th0 = math.pi - psi_bf - 0.1
        return simulate(p.physics(), Om, (2.0 * psi_bf + 1.1) / Om, theta0=th0,
                        how=p.integration())
    return simulate(p.physics(), Om, p.n_revs * 2.0 * math.pi / Om, theta0=0.0,
                    how=p.integration())


def run_speed5(p: CamFollowerParams, speed_rpm: float, active_only: bool = False
               ) -> FiveDofRun:
    """As :func:`run_speed` for the fig. 2 model (constant motor speed)."""
    Om = omega_of(speed_rpm)
    if active_only:
        psi = p.cam().rise_angle
        return simulate5(p.physics5(), Om, (2.0 * psi + 1.1) / Om,
                         theta0=math.pi - psi - 0.1, how=p.integration())
    return simulate5(p.physics5(), Om, p.n_revs * 2.0 * math.pi / Om, theta0=0.0,
                     how=p.integration())


def last_rev(sim: Simulation | FiveDofRun, speed_rpm: float) -> np.ndarray:
    """Mask of the samples in the last revolution."""
    if not sim.t.size:
        return np.zeros(0, bool)
    return sim.t > sim.t[-1] - 60.0 / speed_rpm


def contact_margin(sim: Simulation | FiveDofRun, speed_rpm: float, k_c: float) -> float:
    """Continuous loss indicator (N): min contact force over the last revolution (or the
    whole run if shorter) if contact holds, else -k_c * (largest sampled gap), so the
    onset is its zero."""
    m = last_rev(sim, speed_rpm)
    T0 = sim.t[-1] - 60.0 / speed_rpm
    lost = any(t >= T0 for t in sim.loss_times)
    if not lost:
        return float(sim.contact_force[m].min())
    if isinstance(sim, FiveDofRun):   # roller off the moving cam profile
        gap = np.where(sim.in_contact[m], 0.0, sim.y_r[m] - sim.y_c[m] - sim.s[m])
    else:
        gap = np.where(sim.in_contact[m], 0.0, sim.y[m] - sim.s[m])
    return -max(float(k_c * gap.max()), 1e-9)


def find_onset(p: CamFollowerParams) -> tuple[float, int, str]:
    """First speed of contact loss in [onset_lo_rpm, onset_hi_rpm]: coarse scan upwards for
    the first speed that loses contact, then brentq on :func:`contact_margin`; each speed
    simulates only the lift event (``active_only``).
    Returns (onset rpm or nan, simulations used, note)."""
    count = 0

    def g(rpm: float) -> float:
        nonlocal count
        count += 1
        k = p.k_r if p.model == "five_dof_gap" else p.k_c
        return contact_margin(run_speed(p, rpm, active_only=True), rpm, k)

    lo = p.onset_lo_rpm
    g_lo = g(lo)
    if g_lo <= 0.0:
        return lo, count, "contact already lost at onset_lo_rpm"
    n = int(math.ceil((p.onset_hi_rpm - lo) / p.onset_scan_step_rpm))
    for k in range(1, n + 1):
        hi = min(lo + p.onset_scan_step_rpm, p.onset_hi_rpm) if k < n else p.onset_hi_rpm
        g_hi = g(hi)
        if g_hi <= 0.0:
            root = brentq(g, lo, hi, xtol=p.onset_xtol_rpm)
            return float(root), count, "bracketed by scan, located by brentq"
        lo = hi
    return float("nan"), count, "no contact loss up to onset_hi_rpm"


def continuous_motion(sim: Simulation) -> bool:
    """DC drive: the cam reached the end angle without its speed reversing."""
    return bool(sim.end_reached and math.isnan(sim.stall_time) and sim.t.size > 1)


def motion_margin(sim: Simulation, speed_rpm: float) -> float:
    """Continuous-motion indicator (1), DC drive: min cam speed / set speed over the run if
    the motion is continuous (> 0), else minus the fraction of the simulated cam angle not
    covered (< 0). Its sign change in the set speed is the low speed limit."""
    if continuous_motion(sim):
        return float(sim.omega.min() / omega_of(speed_rpm))
    th = sim.theta
    if th.size < 2:
        return -1.0
    # the run was planned over [th[0], th_end]; theta_end = th[0] + planned span
    return -max(1.0 - (th.max() - th[0]) / sim.planned_span, 1e-9)


def find_low_limit(p: CamFollowerParams) -> tuple[float, int, str]:
    """Lowest set speed in [low_lo_rpm, low_hi_rpm] with continuous motion (DC drive):
    coarse scan downwards from low_hi_rpm for the first speed that stalls, then brentq on
    :func:`motion_margin`; each speed simulates only the lift event (from 0.1 rad before
    the rise, motor at the set speed after the dwell, to 1 rad after the return).
    Returns (limit rpm or nan, simulations used, note)."""
    count = 0

    def g(rpm: float) -> float:
        nonlocal count
        count += 1
        return motion_margin(run_speed(p, rpm, active_only=True), rpm)

    hi = p.low_hi_rpm
    g_hi = g(hi)
    if g_hi <= 0.0:
        return float("nan"), count, "motion not continuous even at low_hi_rpm"
    n = int(math.ceil((hi - p.low_lo_rpm) / p.low_scan_step_rpm))
    for k in range(1, n + 1):
        lo = max(hi - p.low_scan_step_rpm, p.low_lo_rpm) if k < n else p.low_lo_rpm
        if g(lo) <= 0.0:
            root = brentq(g, lo, hi, xtol=p.low_xtol_rpm)
            return float(root), count, "bracketed by scan, located by brentq"
        hi = lo
    return float("nan"), count, "motion continuous down to low_lo_rpm"


def _add_motion_outputs(res: CaseResult, p: CamFollowerParams, Om: float,
                        sim: Simulation | FiveDofRun, kin: np.ndarray, m: np.ndarray) -> None:
    """Outputs both follower models share, over the last-revolution mask m: period (s),
    camshaft speed (rad/s), follower and kinematic accelerations (m/s^2), contact force (N)."""
    res.add("period", 60.0 / p.speed_rpm, "s")
    res.add("camshaft_speed", Om, "rad/s")
    res.add("peak_follower_acc", float(np.abs(sim.a[m]).max()), "m/s^2")
    res.add("max_follower_acc", float(sim.a[m].max()), "m/s^2")
    res.add("min_follower_acc", float(sim.a[m].min()), "m/s^2")
    res.add("max_kinematic_acc", float(kin[m].max()), "m/s^2")
    res.add("min_kinematic_acc", float(kin[m].min()), "m/s^2")
    res.add("min_contact_force", float(sim.contact_force[m].min()), "N")
    res.add("max_contact_force", float(sim.contact_force[m].max()), "N")


def run(p: CamFollowerParams, ctx: RunContext = RunContext()) -> CaseResult:
    """Simulate the cam-follower at ``p.speed_rpm`` (see module doc)."""
    if p.model == "five_dof_gap":
        return run_five(p)
    sim = run_speed(p, p.speed_rpm)
    if sim.status != "ok" and sim.t.size < 2:
        return CaseResult.failure(sim.message, "failed")
    Om = omega_of(p.speed_rpm)
    dc = p.drive == "dc_motor"
    if dc:   # last revolution by cam angle (after a stall: the last 2 pi turned)
        m = sim.theta >= min(sim.theta[0] + sim.planned_span, sim.theta[-1]) - 2.0 * math.pi
        T0 = float(sim.t[np.argmax(m)])
        kin = sim.s2 * sim.omega ** 2   # s'' omega^2 at the actual cam speed
    else:
        m = last_rev(sim, p.speed_rpm)
        T0 = sim.t[-1] - 60.0 / p.speed_rpm
        kin = sim.s2 * Om ** 2 + 0.0  # rigid-follower acceleration s'' Omega^2 (rigid shaft)
    losses = [t for t in sim.loss_times if t >= T0]
    impacts = [v for t, v in zip(sim.impact_times, sim.impact_speeds, strict=True) if t >= T0]
    phi = p.cam().pressure_angle(sim.s, sim.s1)
    flight = ~sim.in_contact[m]
    res = CaseResult(status=sim.status, message=sim.message or
                     f"{len(sim.loss_times)} contact losses, {sim.nfev} rhs evaluations",
                     nfev=sim.nfev, iterations=len(sim.loss_times) + len(sim.impact_times),
                     residual=abs(sim.energy_error))
    _add_motion_outputs(res, p, Om, sim, kin, m)
    res.add("max_guide_friction", float(np.abs(sim.friction[m]).max()), "N")
    res.add("max_pressure_angle", float(np.abs(phi[m]).max()), "rad")
    res.add("max_follower_lift", float(sim.y[m].max()), "m")
    res.add("contact_lost", bool(losses), "")
    res.add("n_contact_losses", len(losses), "1")
    res.add("first_loss_time", float(losses[0] - T0) if losses else float("nan"), "s")
    res.add("first_loss_cam_angle",
            float(np.interp(losses[0], sim.t, sim.theta) % (2 * math.pi)) if losses
            else float("nan"), "rad")
    res.add("flight_time", float(flight.sum() / p.sample_rate), "s")
    res.add("max_gap", float(np.where(flight, sim.y[m] - sim.s[m], 0.0).max()), "m")
    res.add("max_impact_speed", float(max(impacts)) if impacts else 0.0, "m/s")
    res.add("energy_balance_error", sim.energy_error / sim.energy_scale, "1")
    if dc:
        _add_drive_outputs(res, p, sim, m)
    if p.find_low_limit:
        low, n_sim, note = find_low_limit(p)
        res.add("low_limit", omega_of(low), "rad/s")
        res.add("low_limit_rpm", low, "rpm")
        res.add("low_limit_simulations", n_sim, "1")
        res.message += f"; low-limit search: {note} ({n_sim} simulations)"
    if p.find_onset:
        _add_onset(res, p)
    t = sim.t
    res.series["follower/lift"] = Series(t, np.c_[sim.y, sim.s], "m", labels=("y", "s_cam"))
    res.series["follower/velocity"] = Series(t, sim.v, "m/s")
    res.series["follower/acceleration"] = Series(t, np.c_[sim.a, kin], "m/s^2",
                                                 labels=("a", "s''Omega^2"))
    res.series["contact/force"] = Series(t, sim.contact_force, "N")
    res.series["contact/guide_friction"] = Series(t, sim.friction, "N")
    res.series["contact/in_contact"] = Series(t, sim.in_contact.astype(float), "1")
    res.series["cam/pressure_angle"] = Series(t, phi, "rad")
    if dc:
        res.series["cam/speed"] = Series(t, np.c_[sim.omega, sim.motor_speed], "rad/s",
                                         labels=("cam", "motor"))
        res.series["motor/torque"] = Series(t, np.c_[sim.motor_torque,
                                                     sim.contact_force * sim.s1], "N m",
                                            labels=("motor", "cam_load"))
        if p.compliant_camshaft:
            res.series["cam/shaft_twist"] = Series(t, sim.motor_angle - sim.theta, "rad")
    elif p.compliant_camshaft:
        res.series["cam/shaft_twist"] = Series(t, Om * (t + 0.0) - sim.theta, "rad")
    return res


def run_five(p: CamFollowerParams) -> CaseResult:
    """The fig. 2 model at ``p.speed_rpm``: outputs over the last revolution."""
    sim = run_speed5(p, p.speed_rpm)
    if sim.status != "ok" and sim.t.size < 2:
        return CaseResult.failure(sim.message, "failed")
    Om = omega_of(p.speed_rpm)
    m = last_rev(sim, p.speed_rpm)
    T0 = sim.t[-1] - 60.0 / p.speed_rpm
    kin = p.cam().lift_array(sim.theta)[2] * Om ** 2
    losses = [t for t in sim.loss_times if t >= T0]
    impacts = [v for t, v in zip(sim.impact_times, sim.impact_speeds, strict=True) if t >= T0]
    flight = ~sim.in_contact[m]
    res = CaseResult(status=sim.status, message=sim.message or
                     f"fig. 2 model: {len(sim.loss_times)} contact losses, {sim.nfev} rhs "
                     "evaluations", nfev=sim.nfev,
                     iterations=len(sim.loss_times) + len(sim.impact_times),
                     residual=abs(sim.energy_error))
    eq = equivalents(p.physics5())
    _add_motion_outputs(res, p, Om, sim, kin, m)
    res.add("max_follower_lift", float(sim.y[m].max()), "m")
    res.add("contact_lost", bool(losses), "")
    res.add("n_contact_losses", len(losses), "1")
    res.add("first_loss_time", float(losses[0] - T0) if losses else float("nan"), "s")
    res.add("flight_time", float(flight.sum() / p.sample_rate), "s")
    res.add("max_gap", float(np.where(flight, sim.y_r[m] - sim.y_c[m] - sim.s[m], 0.0)
                             .max()), "m")
    res.add("max_impact_speed", float(max(impacts)) if impacts else 0.0, "m/s")
    res.add("energy_balance_error", sim.energy_error / sim.energy_scale, "1")
    res.add("pin_opened", bool(sim.pin_open[m].any()), "")
    res.add("max_pin_force", float(sim.pin_force[m].max()), "N")
    res.add("max_cam_displacement", float(np.abs(sim.y_c[m]).max()), "m")
    res.add("contact_mode_hz", eq["contact_mode_hz"], "Hz")
    res.add("k_c_series_equiv", eq["k_c_series"], "N/m")
    res.add("k_c_modal_equiv", eq["k_c_modal"], "N/m")
    if p.find_onset:
        _add_onset(res, p)
    t = sim.t
    res.series["follower/lift"] = Series(t, np.c_[sim.y, sim.s], "m", labels=("y", "s_cam"))
    res.series["follower/acceleration"] = Series(t, np.c_[sim.a, kin], "m/s^2",
                                                 labels=("a", "s''Omega^2"))
    res.series["contact/force"] = Series(t, np.c_[sim.contact_force, sim.pin_force], "N",
                                         labels=("cam_roller", "roller_pin"))
    res.series["contact/in_contact"] = Series(t, sim.in_contact.astype(float), "1")
    res.series["cam/translation"] = Series(t, sim.y_c, "m")
    res.series["cam/shaft_twist"] = Series(t, Om * t - sim.theta, "rad")
    return res


def _add_onset(res: CaseResult, p: CamFollowerParams) -> None:
    """Locate the contact-loss onset speed (both models) and add it, in rad/s and rpm."""
    onset, n_sim, note = find_onset(p)
    res.add("onset_speed", omega_of(onset), "rad/s")
    res.add("onset_speed_rpm", onset, "rpm")
    res.add("onset_simulations", n_sim, "1")
    res.message += f"; onset search: {note} ({n_sim} simulations)"


def _add_drive_outputs(res: CaseResult, p: CamFollowerParams, sim: Simulation,
                       m: np.ndarray) -> None:
    """DC-drive scalars over the last revolution (mask m): speed ratios, torques, stall."""
    Om = omega_of(p.speed_rpm)
    ok = continuous_motion(sim)
    load = sim.contact_force * sim.s1       # N m, cam-follower reaction torque P s'
    res.add("continuous_motion", ok, "")
    res.add("min_shaft_speed_ratio", float(sim.omega[m].min() / Om), "1")
    res.add("max_shaft_speed_ratio", float(sim.omega[m].max() / Om), "1")
    res.add("min_motor_speed_ratio", float(sim.motor_speed[m].min() / Om), "1")
    res.add("motion_margin", motion_margin(sim, p.speed_rpm), "1")   # whole run
    # actual duration of the last revolution (nan if the shaft stalled); the run ends
    # exactly at theta_end, the revolution starts where theta crosses theta_end - 2 pi
    i0 = int(np.argmax(m))
    th_start = sim.theta[0] + sim.planned_span - 2.0 * math.pi
    t_start = float(np.interp(th_start, sim.theta[i0 - 1:i0 + 1],
                              sim.t[i0 - 1:i0 + 1])) if i0 > 0 else sim.t[0]
    res.add("actual_period", sim.end_time - t_start if ok else float("nan"), "s")
    res.add("motor_stall_torque", p.motor_gain * Om, "N m")
    res.add("max_motor_torque", float(sim.motor_torque[m].max()), "N m")
    res.add("max_load_torque", float(load[m].max()), "N m")
    res.add("min_load_torque", float(load[m].min()), "N m")
    res.add("stall_time", sim.stall_time, "s")
    res.add("stall_cam_angle", float(sim.theta[-1] % (2 * math.pi)) if not ok
            else float("nan"), "rad")


TASK = TaskSpec(name="cam_follower", version="2", params=CamFollowerParams, run=run,
                doc="LARM cam test-bed (fig. 7, eq. 17-18) with unilateral contact",
                outputs=CAM_FOLLOWER_OUTPUTS)
