"""LARM cam-follower model of fig. 7 (eq. 17-18) with unilateral contact.

One translating mass m = m_f + m_r + m_s (y, lift of the roller centre, y = 0 on the base
circle) pressed on the cam by a preloaded spring (k_s, preload F0) and gravity, with
internal damping c_rfs (eq. 17). The cam-follower contact is a spring-damper (k_c, c_c) that
acts only in compression: with interference delta = s(theta) - y,

    P = k_c delta + c_c d(delta)/dt   while in contact (P >= 0),     P = 0 in flight.

Contact ends when P would become tensile and starts again when the gap closes; both are
solve_ivp events. The lateral load that the pressure angle phi puts on the follower guide is
P tan(phi) (our reading of eq. 18) and the guide friction force is

    Q = mu_g |P tan(phi)| tanh(v / v_reg)          (opposes the follower velocity v).

The camshaft is either rigid (theta = Omega t) or a torsional spring k_T (+ damper c_T)
between the motor, turning at constant Omega, and the cam inertia J_c (Table II):

    J_c theta'' = k_T (Omega t - theta) + c_T (Omega - theta') - P s'(theta).

With ``drive = "dc_motor"`` the motor speed is a state instead of a given: an
armature-controlled DC gearmotor at a fixed supply voltage V = k_e Omega_set (no speed loop;
armature inductance neglected) gives, at the camshaft side of the gearbox, the straight
torque-speed line

    T_m = (k_t / R) (V - k_e omega_m) = b (Omega_set - omega_m),     b = k_t k_e / R,

whose stall torque b Omega_set falls with the set speed. The rotor and gearbox (reflected
inertia J_m) drive the cam either rigidly, (J_m + J_c) theta'' = T_m - P s'(theta), or
through the camshaft spring:

    J_m theta_m'' = T_m - k_T (theta_m - theta) - c_T (theta_m' - theta'),
    J_c theta''   = k_T (theta_m - theta) + c_T (theta_m' - theta') - P s'(theta).

The run then ends when the cam reaches a given angle, when its speed reverses (a stall
event) or at a time limit (a creeping stall).

Work done by the motor and energy dissipated are integrated as extra states so every run
carries its own energy balance. SI units; angles in rad.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from tasks.cam.contact_run import (
    DEFAULT_INTEGRATION,
    ContactRun,
    Integration,
    integrate_segment,
    locate_hidden_switch,
)
from tasks.cam.profiles import CircularArcCam


@dataclass(frozen=True)
class FollowerPhysics:
    """Physical constants of the cam-follower system (SI)."""

    mass: float                 # kg, m_f + m_r + m_s
    k_s: float                  # N/m, return spring
    preload: float              # N, spring force with y = 0
    c_rfs: float                # N s/m, internal damping of roller-follower-spring
    k_c: float                  # N/m, contact stiffness
    c_c: float                  # N s/m, contact damping
    mu_guide: float             # 1, follower guide friction coefficient
    v_reg: float                # m/s, friction regularisation speed
    gravity: float              # m/s^2, along -y
    k_T: float                  # N m/rad, camshaft torsional stiffness
    c_T: float                  # N m s/rad, camshaft torsional damping
    J_c: float                  # kg m^2, cam inertia
    compliant_shaft: bool       # False: theta = Omega t
    cam: CircularArcCam
    drive: str = "constant_speed"   # or "dc_motor"
    motor_gain: float = 0.0     # N m s/rad, b = k_t k_e / R at the camshaft (dc_motor)
    J_m: float = 0.0            # kg m^2, motor + gearbox inertia at the camshaft (dc_motor)

    @property
    def dc(self) -> bool:
        """True if the motor speed is a state (DC motor drive)."""
        return self.drive == "dc_motor"

    @property
    def shaft_state(self) -> bool:
        """True if the cam angle and speed are states (z[2], z[3])."""
        return self.compliant_shaft or self.drive == "dc_motor"


@dataclass
class Simulation:
    """Sampled histories and event log of one run (arrays on the sample grid ``t``)."""

    t: np.ndarray
    y: np.ndarray
    v: np.ndarray
    a: np.ndarray
    theta: np.ndarray
    omega: np.ndarray
    s: np.ndarray
    s1: np.ndarray
    s2: np.ndarray
    contact_force: np.ndarray
    friction: np.ndarray
    in_contact: np.ndarray
    energy_error: float
    energy_scale: float
    loss_times: list[float] = field(default_factory=list)
    impact_times: list[float] = field(default_factory=list)
    impact_speeds: list[float] = field(default_factory=list)
    nfev: int = 0
    missed_switches: int = 0
    status: str = "ok"
    message: str = ""
    motor_angle: np.ndarray | None = None    # rad (dc_motor drive only)
    motor_speed: np.ndarray | None = None    # rad/s (dc_motor drive only)
    motor_torque: np.ndarray | None = None   # N m at the camshaft (dc_motor drive only)
    stall_time: float = float("nan")         # s, cam speed reversed (dc_motor drive only)
    end_reached: bool = True                 # the run reached theta_end (or t_end)
    planned_span: float = float("nan")       # rad, theta_end - theta0 (dc_motor drive)
    end_time: float = float("nan")           # s, time at which the run ended


class FollowerSystem:
    """Right-hand side, contact events and energy of the model (scalar, fast)."""

    def __init__(self, ph: FollowerPhysics, Omega: float) -> None:
        self.ph = ph
        self.Omega = Omega
        self.lift = ph.cam.lift_at
        self.r0 = ph.cam.r0

    # state: rigid   z = [y, v, W, D]
    #        compliant z = [y, v, theta, omega, W, D]   (W motor work, D dissipated energy)
    #        dc_motor, rigid shaft  z = [y, v, theta, omega, W, D]
    #        dc_motor, compliant    z = [y, v, theta, omega, theta_m, omega_m, W, D]
    def kin(self, t: float, z: np.ndarray) -> tuple[float, float]:
        if self.ph.shaft_state:
            return z[2], z[3]
        return self.Omega * t, self.Omega

    def forces(self, t: float, z) -> tuple[float, ...]:
        """Contact-mode force formula (may be negative) and the cam quantities."""
        ph = self.ph
        th, om = self.kin(t, z)
        s, s1, _ = self.lift(th)
        delta = s - z[0]
        ddelta = s1 * om - z[1]
        return ph.k_c * delta + ph.c_c * ddelta, delta, ddelta, s, s1, th, om

    def rhs(self, t: float, z, contact: bool) -> list[float]:
        ph = self.ph
        y, v = z[0], z[1]
        P, delta, ddelta, s, s1, th, om = self.forces(t, z)
        if not contact:
            P = 0.0
        tanphi = s1 / (self.r0 + s)
        Q = ph.mu_guide * abs(P * tanphi) * math.tanh(v / ph.v_reg)
        acc = (P - ph.preload - ph.k_s * y - ph.c_rfs * v - ph.mass * ph.gravity - Q) / ph.mass
        diss = ph.c_rfs * v * v + Q * v + (ph.c_c * ddelta * ddelta if contact else 0.0)
        if ph.dc:
            if ph.compliant_shaft:
                thm, omm = z[4], z[5]
                T_m = ph.motor_gain * (self.Omega - omm)
                T_shaft = ph.k_T * (thm - th) + ph.c_T * (omm - om)
                diss += ph.c_T * (omm - om) ** 2
                return [v, acc, om, (T_shaft - P * s1) / ph.J_c, omm,
                        (T_m - T_shaft) / ph.J_m, T_m * omm, diss]
            T_m = ph.motor_gain * (self.Omega - om)
            return [v, acc, om, (T_m - P * s1) / (ph.J_m + ph.J_c), T_m * om, diss]
        if ph.compliant_shaft:
            Om = self.Omega
            T_shaft = ph.k_T * (Om * t - th) + ph.c_T * (Om - om)
            alpha = (T_shaft - P * s1) / ph.J_c
            diss += ph.c_T * (Om - om) ** 2
            return [v, acc, om, alpha, T_shaft * Om, diss]
        return [v, acc, P * s1 * self.Omega, diss]

    def energy(self, t: float, z, contact: bool) -> float:
        """Mechanical energy (J) of the current mode, spring energy from y = 0."""
        ph = self.ph
        y, v = z[0], z[1]
        _, delta, _, _, _, th, om = self.forces(t, z)
        e = 0.5 * ph.mass * v * v + 0.5 * ph.k_s * y * y + (ph.preload + ph.mass * ph.gravity) * y
        if contact:
            e += 0.5 * ph.k_c * delta * delta
        if ph.dc:
            if ph.compliant_shaft:
                return e + 0.5 * ph.J_c * om * om + 0.5 * ph.J_m * z[5] ** 2 \
                    + 0.5 * ph.k_T * (z[4] - th) ** 2
            return e + 0.5 * (ph.J_m + ph.J_c) * om * om
        if ph.compliant_shaft:
            e += 0.5 * ph.J_c * om * om + 0.5 * ph.k_T * (self.Omega * t - th) ** 2
        return e

    def event_contact_end(self, t: float, z) -> float:
        return self.forces(t, z)[0]

    def event_contact_start(self, t: float, z) -> float:
        ph = self.ph
        _, delta, ddelta, *_ = self.forces(t, z)
        return ph.k_c * delta + min(0.0, ph.c_c * ddelta)

    def static_start(self, theta0: float) -> np.ndarray:
        """Static equilibrium on the base circle at cam angle theta0 (s = s' = 0 there)."""
        ph = self.ph
        s, s1, _ = self.lift(theta0)
        # k_c (s - y) = F0 + k_s y + m g
        y = (ph.k_c * s - ph.preload - ph.mass * ph.gravity) / (ph.k_c + ph.k_s)
        v = s1 * self.Omega
        if ph.dc:  # on the dwell the load torque is nil: the motor runs at Omega_set
            shaft = [theta0, self.Omega] * (2 if ph.compliant_shaft else 1)
            return np.array([y, v, *shaft, 0.0, 0.0])
        if ph.compliant_shaft:
            return np.array([y, v, theta0, self.Omega, 0.0, 0.0])
        return np.array([y, v, 0.0, 0.0])


def simulate(ph: FollowerPhysics, Omega: float, t_end: float, theta0: float = 0.0,
             how: Integration = DEFAULT_INTEGRATION, theta_end: float | None = None) -> Simulation:
    """Integrate from static equilibrium at cam angle theta0 (time shifted so that
    theta(0) = theta0) to t_end, switching contact modes at events.

    DC motor drive only: the run also ends when the cam angle reaches ``theta_end`` (if
    given; t_end is then a time limit and ``end_reached`` tells whether it was reached) or
    when the cam speed reverses (``stall_time``).

    solve_ivp looks for event sign changes only at step ends, so the step is capped at
    ``how.max_step_fraction`` of the contact period 2 pi sqrt(m/k_c). If a sample still
    shows the other mode inside a segment (a switch hidden inside one step), the switch is
    located by brentq on the dense output between the last sample in the right mode and
    the first in the wrong one (counted in ``Simulation.missed_switches``).
    """
    seg = _Segments(FollowerSystem(ph, Omega), theta0, t_end, how, theta_end)
    run = ContactRun(t=seg.t0, z=seg.system.static_start(theta0))
    e0 = seg.system.energy(seg.t0, run.z, True)
    while run.t < seg.tf and seg.advance(run):
        pass
    e_end = seg.system.energy(run.t, run.z, run.contact)
    W, D = run.z[-2], run.z[-1]
    energy_err = (e_end - e0) + D + run.d_switch - W
    sim = _sampled(seg.system, run, seg.t0, energy_err, seg.scale)
    sim.missed_switches = run.n_missed
    sim.stall_time = seg.stall_time
    sim.end_reached = seg.end_reached
    sim.end_time = run.t - seg.t0
    if theta_end is not None:
        sim.planned_span = theta_end - theta0
    return sim


class _Segments:
    """The segments of one run: in contact until loss, in flight until impact (eq. 17)."""

    def __init__(self, system: FollowerSystem, theta0: float, t_end: float,
                 how: Integration, theta_end: float | None) -> None:
        ph, Omega = system.ph, system.Omega
        self.system, self.how = system, how
        self.t0 = theta0 / Omega          # motor angle is Omega*t, so theta(t0) = theta0
        self.tf = self.t0 + t_end
        n_samp = int(math.floor(t_end * how.sample_rate)) + 1
        self.t_grid = self.t0 + np.arange(n_samp) / how.sample_rate
        self.scale = max(abs(ph.preload) * ph.cam.lift, ph.mass * (Omega * ph.cam.lift) ** 2,
                         1e-12)
        base_atol = ([1e-12, 1e-9, 1e-12, 1e-9] if ph.shaft_state else [1e-12, 1e-9]) \
            + ([1e-12, 1e-9] if ph.dc and ph.compliant_shaft else []) \
            + [1e-12 * self.scale / 1e-8] * 2
        self.atol = np.array(base_atol) * (how.rtol / 1e-8)
        t_contact = 2.0 * math.pi * math.sqrt(ph.mass / ph.k_c)
        self.max_step = how.max_step_fraction * t_contact
        self.stops = _drive_stops(theta_end) if ph.dc else []
        self.stall_time = math.nan
        self.end_reached = theta_end is None

    def advance(self, run: ContactRun) -> bool:
        """Integrate one segment of ``run`` in its mode; False when the run ends here."""
        sys_, t0, tf, contact = self.system, self.t0, self.tf, run.contact
        fn = sys_.event_contact_end if contact else sys_.event_contact_start
        sol = integrate_segment(run, sys_.rhs, fn, tf, self.t_grid, self.how.method,
                                self.how.rtol, self.atol, self.max_step, self.stops)
        if sol.status < 0:
            run.fail(t0, sol.message)
            return False
        ts = np.asarray(sol.t, dtype=float)
        zs = np.asarray(sol.y, dtype=float).reshape(len(run.z), -1)
        hit = sol.status == 1 and sol.t_events[0].size > 0
        t_hit = float(sol.t_events[0][0]) if hit else np.inf
        z_hit = sol.y_events[0][0].copy() if hit else None
        stop_kind, t_stop, z_stop = _drive_stop(sol) if self.stops else ("", math.inf, None)
        bad = _first_wrong_mode(sys_, ts, zs, contact, t_hit)
        if bad is not None:
            t_hit = locate_hidden_switch(fn, sol, ts, zs, bad, contact)
            z_hit, hit = sol.sol(t_hit), True
            run.n_missed += 1
        run.keep_samples(ts, zs, min(tf, t_hit), t0)
        if not hit and stop_kind:
            run.t, run.z = t_stop, z_stop
            if stop_kind == "stall":
                self.stall_time = t_stop - t0
            else:
                self.end_reached = True
            return False
        if not hit:
            run.t, run.z = tf, zs[:, -1]
            return True
        run.switch(t_hit, z_hit, sys_.energy, lambda t, z: sys_.forces(t, z)[2])
        if run.n_events > self.how.max_events:
            run.status = "not_converged"
            run.message = (f"more than {self.how.max_events} contact changes (chattering) "
                           f"before t={run.t - t0:.4g} s")
            return False
        return True


def _drive_stops(theta_end: float | None) -> list:
    """Terminal events of the DC drive: the cam speed reverses (stall), theta_end reached."""

    def ev_end(tt, zz):
        return zz[2] - theta_end

    def ev_stall(tt, zz):
        return zz[3]

    for e_, d_ in ((ev_end, 1.0), (ev_stall, -1.0)):
        e_.terminal = True  # type: ignore[attr-defined]
        e_.direction = d_  # type: ignore[attr-defined]
    return [ev_stall] + ([ev_end] if theta_end is not None else [])


def _drive_stop(sol) -> tuple[str, float, np.ndarray | None]:
    """Which DC-drive stop a segment ended at ("stall", "end" or ""), its time and state."""
    stop_kind, t_stop, z_stop = "", math.inf, None
    if sol.status == 1:
        for k, kind in ((1, "stall"), (2, "end")):
            if len(sol.t_events) > k and sol.t_events[k].size:
                stop_kind, t_stop = kind, float(sol.t_events[k][0])
                z_stop = sol.y_events[k][0].copy()
    return stop_kind, t_stop, z_stop


def _first_wrong_mode(sys_: FollowerSystem, ts: np.ndarray, zs: np.ndarray, contact: bool,
                      t_hit: float) -> int | None:
    """Index of the first sample (before the located event) that lies in the other mode."""
    keep = ts < t_hit
    if keep.sum() < 2:
        return None
    ph = sys_.ph
    ts, zs = ts[keep], zs[:, keep]
    if ph.shaft_state:
        th, om = zs[2], zs[3]
    else:
        th, om = sys_.Omega * ts, sys_.Omega
    s, s1, _ = ph.cam.lift_array(th)
    delta, ddelta = s - zs[0], s1 * om - zs[1]
    tol = 1e-9 * ph.k_c * max(ph.cam.lift, 1e-3)
    if contact:
        wrong = ph.k_c * delta + ph.c_c * ddelta < -tol
    else:
        wrong = ph.k_c * delta + np.minimum(0.0, ph.c_c * ddelta) > tol
    wrong[0] = False  # the segment start sits on the switching surface
    idx = np.flatnonzero(wrong)
    return int(idx[0]) if idx.size else None


def _sampled(sys_: FollowerSystem, run: ContactRun, t0: float, energy_err: float,
             scale: float) -> Simulation:
    """Vectorised outputs on the sample grid."""
    T, Z, C = run.samples(len(run.z))
    t_rel = T - t0
    ph = sys_.ph
    y, v = Z[0], Z[1]
    if ph.shaft_state:
        th, om = Z[2], Z[3]
    else:
        th, om = sys_.Omega * T, np.full(T.shape, sys_.Omega)
    s, s1, s2 = ph.cam.lift_array(th)
    delta = s - y
    P = np.where(C, ph.k_c * delta + ph.c_c * (s1 * om - v), 0.0)
    tanphi = s1 / (ph.cam.r0 + s)
    Q = ph.mu_guide * np.abs(P * tanphi) * np.tanh(v / ph.v_reg)
    a = (P - ph.preload - ph.k_s * y - ph.c_rfs * v - ph.mass * ph.gravity - Q) / ph.mass
    motor = {}
    if ph.dc:
        thm, omm = (Z[4], Z[5]) if ph.compliant_shaft else (th, om)
        motor = dict(motor_angle=thm, motor_speed=omm,
                     motor_torque=ph.motor_gain * (sys_.Omega - omm))
    return Simulation(t=t_rel, y=y, v=v, a=a, theta=th, omega=om, s=s, s1=s1, s2=s2,
                      contact_force=P, friction=Q, in_contact=C.astype(bool),
                      energy_error=float(energy_err), energy_scale=float(scale),
                      loss_times=[x - t0 for x in run.loss],
                      impact_times=[x - t0 for x in run.impact_t],
                      impact_speeds=list(run.impact_v), nfev=run.nfev, status=run.status,
                      message=run.message, **motor)
