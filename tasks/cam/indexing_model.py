"""Brescia indexing-cam model of fig. 4 (eq. 14-15, Table I).

Degrees of freedom: motor angle gamma, cam angle alpha, table (platform) angle phi. The
reducer (ratio tau) output alpha_0 = tau gamma drives the cam through the spring-damper
k1, c1 with backlash g1; the cam moves the follower/output shaft by the law beta(alpha),
which drives the table through k2, c2 with clearance g2 (eq. 15):

    J(alpha) alpha'' = M1 + beta' M2 - J_f beta' beta'' alpha'^2,  J = J_c + J_f beta'^2
    J_t phi''        = -(T_r + M2)
    J_m gamma''      = T_m(gamma') - tau M1                                   (eq. 14)

M1 = k1 (x1 -+ g1/2) + c1 x1' outside the dead band |x1| <= g1/2 (x1 = alpha_0 - alpha),
zero inside; M2 likewise with x2 = phi - beta (sign convention: M2 > 0 when the table leads
the output shaft, so M2 drives the cam forward and brakes the table). Leaving or entering a
dead band is a solve_ivp event (with a 1e-12 rad hysteresis so that a restart on the
switching surface cannot re-trigger). T_m: induction motor on an open-loop V/f inverter (Kloss
curve at constant breakdown slip speed). T_r: table bearing friction (Coulomb, tanh
regularised). Motor work and dissipated energy are extra states. SI units, rad.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy.integrate import solve_ivp

from tasks.cam.profiles import IndexingLaw, indexing_law_scalar

HYST = 1e-12  # rad, switching hysteresis of the dead bands (force error <= k * HYST)


@dataclass(frozen=True)
class IndexingPhysics:
    """Physical constants of the indexing drive (SI)."""

    k1: float
    k2: float
    c1: float
    c2: float
    tau: float
    J_t: float
    J_f: float
    J_c: float
    J_m: float
    g1: float
    g2: float
    law: IndexingLaw
    motor: str                 # "induction" or "ideal_speed"
    omega_sync: float          # rad/s, inverter synchronous speed of the motor
    T_break: float             # N m, Kloss breakdown torque
    slip_break: float          # rad/s, slip speed at breakdown torque
    T_friction: float          # N m, table Coulomb friction
    omega_reg: float           # rad/s, friction regularisation


def motor_torque(ph: IndexingPhysics, gamma_dot: float) -> float:
    """Induction motor on an open-loop V/f inverter: Kloss formula with the slip speed
    ds = omega_sync - gamma_dot, T = 2 T_b (ds/ds_b) / (1 + (ds/ds_b)^2) (N m)."""
    u = (ph.omega_sync - gamma_dot) / ph.slip_break
    return 2.0 * ph.T_break * u / (1.0 + u * u)


def dead_band(k: float, c: float, g: float, x: float, xd: float, mode: int) -> float:
    """Eq. 15: torque of a spring-damper with clearance g in a given mode (-1, 0, +1)."""
    if mode == 0:
        return 0.0
    return k * (x - mode * 0.5 * g) + c * xd


@dataclass
class IndexingRun:
    t: np.ndarray
    z: np.ndarray              # (8, n) states on the sample grid
    modes: np.ndarray          # (2, n) modes of M1 and M2
    energy_error: float
    energy_scale: float
    impacts: list[tuple[float, int, float]] = field(default_factory=list)  # (t, which, speed)
    nfev: int = 0
    status: str = "ok"
    message: str = ""


class IndexingSystem:
    """RHS, dead-band events and energy of the model; state
    z = [gamma, gamma', alpha, alpha', phi, phi', W, D]."""

    def __init__(self, ph: IndexingPhysics) -> None:
        self.ph = ph

    def rel(self, z) -> tuple[float, float, float, float, float, float, float]:
        ph = self.ph
        beta, b1, b2 = indexing_law_scalar(ph.law, z[2])
        x1 = ph.tau * z[0] - z[2]
        x1d = ph.tau * z[1] - z[3]
        x2 = z[4] - beta
        x2d = z[5] - b1 * z[3]
        return x1, x1d, x2, x2d, beta, b1, b2

    def rhs(self, t: float, z, m1: int, m2: int) -> list[float]:
        ph = self.ph
        x1, x1d, x2, x2d, _, b1, b2 = self.rel(z)
        M1 = dead_band(ph.k1, ph.c1, ph.g1, x1, x1d, m1)
        M2 = dead_band(ph.k2, ph.c2, ph.g2, x2, x2d, m2)
        Tr = ph.T_friction * math.tanh(z[5] / ph.omega_reg)
        J = ph.J_c + ph.J_f * b1 * b1
        a_dd = (M1 + b1 * M2 - ph.J_f * b1 * b2 * z[3] ** 2) / J            # eq. 14
        p_dd = -(Tr + M2) / ph.J_t
        if ph.motor == "induction":
            Tm = motor_torque(ph, z[1])
            g_dd = (Tm - ph.tau * M1) / ph.J_m
            power = Tm * z[1]
        else:  # imposed motor speed: the reducer delivers whatever tau*M1 needs
            g_dd = 0.0
            power = ph.tau * M1 * z[1]
        diss = (ph.c1 * x1d * x1d if m1 else 0.0) + (ph.c2 * x2d * x2d if m2 else 0.0) \
            + Tr * z[5]
        return [z[1], g_dd, z[3], a_dd, z[5], p_dd, power, diss]

    def energy(self, z) -> float:
        ph = self.ph
        x1, _, x2, _, _, b1, _ = self.rel(z)
        v1 = max(abs(x1) - 0.5 * ph.g1, 0.0)
        v2 = max(abs(x2) - 0.5 * ph.g2, 0.0)
        e = 0.5 * (ph.J_c + ph.J_f * b1 * b1) * z[3] ** 2 + 0.5 * ph.J_t * z[5] ** 2 \
            + 0.5 * ph.k1 * v1 * v1 + 0.5 * ph.k2 * v2 * v2
        if ph.motor == "induction":
            e += 0.5 * ph.J_m * z[1] ** 2
        return e

    def events(self, m1: int, m2: int) -> list:
        """Dead-band boundary crossings that end the current modes."""
        ph = self.ph
        out = []

        def make(which: int, sign: float, direction: float):
            g = ph.g1 if which == 1 else ph.g2
            # boundary shifted by HYST outwards for entry, inwards for exit, so that a
            # segment never starts on its own switching surface (no Zeno restarts)
            edge = sign * 0.5 * g + direction * HYST

            def f(t, z):
                x1, _, x2, *_ = self.rel(z)
                return (x1 if which == 1 else x2) - edge

            f.terminal = True  # type: ignore[attr-defined]
            f.direction = direction  # type: ignore[attr-defined]
            f.which, f.sign = which, sign  # type: ignore[attr-defined]
            return f

        for which, m, g in ((1, m1, ph.g1), (2, m2, ph.g2)):
            if g == 0.0:
                continue  # no clearance: the element stays linear
            if m == 0:
                out += [make(which, +1.0, +1.0), make(which, -1.0, -1.0)]
            else:
                out.append(make(which, float(m), -float(m)))
        return out


def mode_of(x: float, g: float) -> int:
    if g == 0.0:
        return 1 if x >= 0 else -1
    return 1 if x > 0.5 * g else (-1 if x < -0.5 * g else 0)


def simulate_indexing(ph: IndexingPhysics, t_end: float, sample_rate: float = 1000.0,
                      rtol: float = 1e-8, max_events: int = 5000) -> IndexingRun:
    """Start in mid-dwell at steady speed (motor at synchronous speed, cam and table at
    rest relative to it, both clearances closed on their driving flanks with zero torque)
    and integrate to t_end."""
    sysm = IndexingSystem(ph)
    law = ph.law
    alpha0 = -(2.0 * math.pi - law.index_angle_in) / 2.0  # mid-dwell, beta = 0
    w_cam = ph.tau * ph.omega_sync
    gamma0 = (alpha0 + 0.5 * ph.g1) / ph.tau
    z = np.array([gamma0, ph.omega_sync, alpha0, w_cam, 0.5 * ph.g2, 0.0, 0.0, 0.0])
    m1, m2 = 1, 1  # touching the driving flank (and the table coupling) with zero torque
    t_grid = np.arange(int(math.floor(t_end * sample_rate)) + 1) / sample_rate
    e0 = sysm.energy(z)
    scale = 0.5 * (ph.J_c + ph.J_f + ph.J_t * (law.index_angle_out / law.index_angle_in) ** 2
                   ) * w_cam ** 2 + (0.5 * ph.J_m * ph.omega_sync ** 2
                                     if ph.motor == "induction" else 0.0)
    atol = np.r_[1e-9 / ph.tau, 1e-7 / ph.tau, 1e-10, 1e-8, 1e-10, 1e-8,
                 1e-9 * scale, 1e-9 * scale] * (rtol / 1e-8)
    ts_out, zs_out, md_out, impacts = [], [], [], []
    t, nfev, n_ev = 0.0, 0, 0
    status, message = "ok", ""
    while t < t_end:
        evs = sysm.events(m1, m2)
        sel = np.r_[t, t_grid[(t_grid > t) & (t_grid < t_end)], t_end]
        sol = solve_ivp(lambda tt, zz, a=m1, b=m2: sysm.rhs(tt, zz, a, b), (t, t_end), z,
                        method="RK45", rtol=rtol, atol=atol, t_eval=sel, events=evs or None)
        nfev += sol.nfev
        if sol.status < 0:
            status, message = "failed", f"integrator failed at t={t:.6g} s: {sol.message}"
            break
        ts = np.asarray(sol.t, dtype=float)
        zs = np.asarray(sol.y, dtype=float).reshape(8, -1)
        hits = [(float(te[0]), k) for k, te in enumerate(sol.t_events or []) if te.size]
        t_hit = min(hits)[0] if hits else np.inf
        keep = (ts < min(t_end, t_hit)) & ((ts > t) | (ts == 0.0))
        ts_out.append(ts[keep])
        zs_out.append(zs[:, keep])
        md_out.append(np.tile([[m1], [m2]], int(keep.sum())))
        if not hits:
            t, z = t_end, zs[:, -1]
            break
        t_hit, k = min(hits)
        f = evs[k]
        t, z = t_hit, sol.y_events[k][0].copy()
        which, side = f.which, int(f.sign)
        modes = [m1, m2]
        old = modes[which - 1]
        modes[which - 1] = side if old == 0 else 0
        speed = abs(sysm.rel(z)[2 * which - 1])
        m1, m2 = modes
        if old == 0 and modes[which - 1] != 0:
            impacts.append((t, which, speed))
        n_ev += 1
        if n_ev > max_events:
            status, message = "not_converged", f"more than {max_events} backlash events"
            break
    energy_err = sysm.energy(z) - e0 + z[7] - z[6]
    return IndexingRun(t=np.concatenate(ts_out), z=np.concatenate(zs_out, axis=1),
                       modes=np.concatenate(md_out, axis=1), energy_error=float(energy_err),
                       energy_scale=float(scale), impacts=impacts, nfev=nfev, status=status,
                       message=message)


def post(ph: IndexingPhysics, run: IndexingRun) -> dict[str, np.ndarray]:
    """Vectorised derived histories: beta, torques, accelerations, motor torque."""
    z = run.z
    beta, b1, b2 = ph.law(z[2])
    x1 = ph.tau * z[0] - z[2]
    x1d = ph.tau * z[1] - z[3]
    x2 = z[4] - beta
    x2d = z[5] - b1 * z[3]
    m1, m2 = run.modes
    M1 = np.where(m1 != 0, ph.k1 * (x1 - m1 * 0.5 * ph.g1) + ph.c1 * x1d, 0.0)
    M2 = np.where(m2 != 0, ph.k2 * (x2 - m2 * 0.5 * ph.g2) + ph.c2 * x2d, 0.0)
    Tr = ph.T_friction * np.tanh(z[5] / ph.omega_reg)
    J = ph.J_c + ph.J_f * b1 ** 2
    a_dd = (M1 + b1 * M2 - ph.J_f * b1 * b2 * z[3] ** 2) / J
    p_dd = -(Tr + M2) / ph.J_t
    u = (ph.omega_sync - z[1]) / ph.slip_break
    Tm = 2.0 * ph.T_break * u / (1.0 + u * u) if ph.motor == "induction" \
        else ph.tau * M1
    return {"beta": beta, "beta1": b1, "beta2": b2, "x1": x1, "x2": x2, "M1": M1, "M2": M2,
            "alpha_dd": a_dd, "phi_dd": p_dd, "T_m": Tm,
            "beta_dd_kin": b2 * (ph.tau * ph.omega_sync) ** 2}
