"""The 5-dof cam-follower model with a gap of fig. 2 (paper sec. 3, after its ref. [24]).

The paper draws the model and names its elements but prints no equations ("details are
reported in [24]"); the equations below are ours, numbered (F2-1)...(F2-9) so the code and
the README can refer to them. Coordinates (paper's names), all along the follower axis y
(up, follower above the cam) except theta:

    y_s  spring mass m_s (the spring's mass lumped with its retainer at the moving end)
    y_f  follower mass m_f (accelerometer S1 sits here)
    y_r  roller mass m_r
    y_c  cam mass m_c (translation of the cam on its bearings/frame, Table II m_c)
    y_M  = y_c + s(theta), the cam-profile point under the roller (not a dof)
    theta cam rotation, inertia J_c, driven through the camshaft k_T (Table II) by a motor at
          constant speed Omega, as in the fig. 7 model.

Elements (fig. 2 names; "chosen" ones are ours, documented in conf/task/cam_follower.yaml):

    frame -[k_s, c_s, preload F0]- m_s            return spring (F0 at y_s = 0)
    m_s   -[k_sf, c_sf]- m_f                      spring seat on the follower (chosen; not
                                                   drawn in fig. 2, needed for y_s to be a dof)
    m_f   -[k_f, c_f, gap g_f]- m_r               follower stem + roller pin; g_f is the
                                                   clearance between cam and follower, read as
                                                   the radial clearance of the roller pin; a
                                                   dead band of width g_f in the form of eq. 15
    m_r   -[k_r, c_r]- y_M                        roller-cam contact, compression only
    m_c   -[k_g, c_g]- ground                     cam bearings and frame ("ground")

Element forces (compression positive):

    F_s  = F0 + k_s y_s + c_s y_s'                                               (F2-1)
    F_sf = k_sf (y_f - y_s) + c_sf (y_f' - y_s')                                 (F2-2)
    F_p  = k_f (x - g_f/2) + c_f x'   if x > g_f/2,                              (F2-3)
           0                          if |x| <= g_f/2,     x = y_r - y_f (eq. 15 form)
           k_f (x + g_f/2) + c_f x'   if x < -g_f/2
    P    = k_r delta + c_r delta'  while in contact (P >= 0), else 0,            (F2-4)
           delta = y_M - y_r = y_c + s(theta) - y_r
    F_g  = k_g y_c + c_g y_c'                                                    (F2-5)
    Q    = mu_g |P tan(phi)| tanh(y_f' / v_reg)   guide friction (eq. 18 reading)

Equations of motion (gravity g along -y on every mass):

    m_s y_s'' = -F_s + F_sf - m_s g                                              (F2-6)
    m_f y_f'' = -F_sf + F_p - Q - m_f g                                          (F2-7)
    m_r y_r'' = -F_p + P - m_r g                                                 (F2-8)
    m_c y_c'' = -F_g - P - m_c g                                                 (F2-9a)
    J_c theta'' = k_T (Omega t - theta) + c_T (Omega - theta') - P s'(theta)     (F2-9b)

Limit: with g_f = 0 and k_sf, k_f, k_g -> infinity, y_s = y_f = y_r and y_c = 0, and the
sum of (F2-6)-(F2-8) is eq. 17 of the fig. 7 model with m = m_s + m_f + m_r, c_rfs = c_s,
k_c = k_r, c_c = c_r (tested). That 2-dof model (follower translation y_rfs and cam
rotation theta through k_T) is the fig. 1 layout in which the follower (k_2) and ground
(k_3) springs, massless, sit in series with the contact; the equivalent contact stiffness
of this chain is the series value 1 / (1/k_f + 1/k_r + 1/k_g) (:func:`equivalents`).

Motor work and dissipated energy are integrated as states: every run carries its own
energy balance. SI units; angles in rad.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy.linalg import eig

from tasks.cam.contact_run import (
    DEFAULT_INTEGRATION,
    ContactRun,
    Integration,
    integrate_segment,
    locate_hidden_switch,
)
from tasks.cam.profiles import CircularArcCam

# state: [y_s, v_s, y_f, v_f, y_r, v_r, y_c, v_c, theta, omega, W, D]
N_STATE = 12


@dataclass(frozen=True)
class FiveDofPhysics:
    """Physical constants of the fig. 2 model (SI)."""

    m_s: float          # kg, spring (+ retainer) mass
    m_f: float          # kg, follower mass
    m_r: float          # kg, roller mass
    m_c: float          # kg, cam mass (Table II)
    k_s: float          # N/m, return spring
    c_s: float          # N s/m, spring (structural + guide) damping to the frame
    preload: float      # N, spring force at y_s = 0
    k_sf: float         # N/m, spring seat
    c_sf: float         # N s/m, spring seat damping
    k_f: float          # N/m, follower stem + roller pin
    c_f: float          # N s/m, follower structural damping
    gap: float          # m, g_f, total clearance of the roller pin
    k_r: float          # N/m, roller + cam contact
    c_r: float          # N s/m, contact damping
    k_g: float          # N/m, cam bearings / frame (ground)
    c_g: float          # N s/m, ground damping
    mu_guide: float     # 1, guide friction coefficient
    v_reg: float        # m/s, tanh regularisation speed
    gravity: float      # m/s^2
    k_T: float          # N m/rad, camshaft torsion
    c_T: float          # N m s/rad, camshaft torsional damping
    J_c: float          # kg m^2, cam inertia
    cam: CircularArcCam

    @property
    def masses(self) -> np.ndarray:
        return np.array([self.m_s, self.m_f, self.m_r, self.m_c])


@dataclass
class FiveDofRun:
    """Sampled histories of one run (arrays on the sample grid ``t``, from the start)."""

    t: np.ndarray
    y: np.ndarray               # m, follower lift y_f
    v: np.ndarray               # m/s
    a: np.ndarray               # m/s^2, follower acceleration (accelerometer S1)
    y_r: np.ndarray             # m, roller
    y_c: np.ndarray             # m, cam translation
    theta: np.ndarray           # rad
    omega: np.ndarray           # rad/s
    s: np.ndarray               # m, cam lift at theta
    contact_force: np.ndarray   # N
    pin_force: np.ndarray       # N
    in_contact: np.ndarray      # bool
    pin_open: np.ndarray        # bool, roller pin inside its clearance
    energy_error: float         # J
    energy_scale: float         # J
    loss_times: list[float] = field(default_factory=list)
    impact_times: list[float] = field(default_factory=list)
    impact_speeds: list[float] = field(default_factory=list)
    nfev: int = 0
    missed_switches: int = 0
    status: str = "ok"
    message: str = ""


def equivalents(ph: FiveDofPhysics) -> dict[str, float]:
    """2-dof (fig. 7 / fig. 1) parameters equivalent to the fig. 2 model, two definitions:

    * ``*_series``: element-wise, what a static reasoning gives: moving mass m_s + m_f +
      m_r (what a scale reads), k_c = series stiffness of stem, contact and ground
      1/(1/k_f + 1/k_r + 1/k_g) (the cam mass ignored), c_rfs = c_s.
    * ``*_modal``: what a vibration record sees: the fig. 2 model linearised on the base
      circle (contact closed, pin closed under the preload, cam rotation decoupled since
      s' = 0) has four translational modes; the "contact mode" is the one above the spring
      mode with the largest follower participation. k_c_modal = m w_d^2 - k_s makes the
      2-dof contact mode w = sqrt((k_s + k_c)/m) equal to it, c_c_modal = 2 zeta_d
      sqrt((k_s + k_c_modal) m) - c_rfs gives it the same damping ratio.
    Returns also the contact-mode frequency (Hz) and damping ratio."""
    m = ph.m_s + ph.m_f + ph.m_r
    k_ser = 1.0 / (1.0 / ph.k_f + 1.0 / ph.k_r + 1.0 / ph.k_g)
    M = np.diag(ph.masses)
    K = np.zeros((4, 4))
    C = np.zeros((4, 4))
    # springs between dofs i, j (-1 = frame/ground); order s, f, r, c
    links = [(-1, 0, ph.k_s, ph.c_s), (0, 1, ph.k_sf, ph.c_sf), (1, 2, ph.k_f, ph.c_f),
             (2, 3, ph.k_r, ph.c_r), (3, -1, ph.k_g, ph.c_g)]
    for i, j, k, c in links:
        for a_, b_, sgn in ((i, i, 1), (j, j, 1), (i, j, -1), (j, i, -1)):
            if a_ >= 0 and b_ >= 0:
                K[a_, b_] += sgn * k
                C[a_, b_] += sgn * c
    A = np.block([[np.zeros((4, 4)), np.eye(4)],
                  [-np.linalg.solve(M, K), -np.linalg.solve(M, C)]])
    lam, vec = eig(A)
    best = None
    w_spring = math.sqrt(ph.k_s / m)
    for li, vi in zip(lam, vec.T, strict=True):
        if li.imag <= 0.0:
            continue
        wn = abs(li)
        if wn < 3.0 * w_spring:
            continue
        x = vi[:4]
        # follower participation: |phi_f|^2 over the modal kinetic norm
        part = abs(x[1]) ** 2 / float(np.real(np.conj(x) @ M @ x)) * m
        if best is None or part > best[0]:
            best = (part, wn, -li.real / wn)
    assert best is not None
    _, wd, zd = best
    k_modal = m * wd ** 2 - ph.k_s
    c_modal = 2.0 * zd * math.sqrt((ph.k_s + k_modal) * m) - ph.c_s
    return {"mass": m, "k_c_series": k_ser, "k_c_modal": k_modal, "c_c_modal": c_modal,
            "c_rfs_series": ph.c_s, "contact_mode_hz": wd / (2.0 * math.pi),
            "contact_mode_zeta": zd}


class FiveDofSystem:
    """Right-hand side (F2-1)...(F2-9), contact events and energy."""

    def __init__(self, ph: FiveDofPhysics, Omega: float) -> None:
        self.ph = ph
        self.Omega = Omega
        self.r0 = ph.cam.r0

    def contact(self, z) -> tuple[float, float, float, float]:
        """Contact force formula (may be negative), delta, delta', s' at state z."""
        ph = self.ph
        s, s1, _ = ph.cam.lift_at(z[8])
        delta = z[6] + s - z[4]
        ddelta = z[7] + s1 * z[9] - z[5]
        return ph.k_r * delta + ph.c_r * ddelta, delta, ddelta, s1

    def pin(self, z) -> tuple[float, float, float]:
        """Pin force F_p (F2-3), its elastic deformation outside the band, x'."""
        ph = self.ph
        x, dx = z[4] - z[2], z[5] - z[3]
        h = 0.5 * ph.gap
        if x > h:
            e = x - h
        elif x < -h:
            e = x + h
        else:
            return 0.0, 0.0, dx
        return ph.k_f * e + ph.c_f * dx, e, dx

    def rhs(self, t: float, z, in_contact: bool) -> list[float]:
        ph = self.ph
        ys, vs, yf, vf, yr, vr, yc, vc, th, om = (float(x) for x in z[:10])
        s, s1, _ = ph.cam.lift_at(th)
        ddelta = vc + s1 * om - vr
        P = ph.k_r * (yc + s - yr) + ph.c_r * ddelta if in_contact else 0.0   # (F2-4)
        F_s = ph.preload + ph.k_s * ys + ph.c_s * vs                          # (F2-1)
        F_sf = ph.k_sf * (yf - ys) + ph.c_sf * (vf - vs)                      # (F2-2)
        F_p, e_p, dx = self.pin(z)                                            # (F2-3)
        F_g = ph.k_g * yc + ph.c_g * vc                                       # (F2-5)
        tanphi = s1 / (self.r0 + s)
        Q = ph.mu_guide * abs(P * tanphi) * math.tanh(vf / ph.v_reg)
        g = ph.gravity
        a_s = (-F_s + F_sf - ph.m_s * g) / ph.m_s                             # (F2-6)
        a_f = (-F_sf + F_p - Q - ph.m_f * g) / ph.m_f                         # (F2-7)
        a_r = (-F_p + P - ph.m_r * g) / ph.m_r                                # (F2-8)
        a_c = (-F_g - P - ph.m_c * g) / ph.m_c                                # (F2-9a)
        T_sh = ph.k_T * (self.Omega * t - th) + ph.c_T * (self.Omega - om)
        alpha = (T_sh - P * s1) / ph.J_c                                      # (F2-9b)
        diss = (ph.c_s * vs * vs + ph.c_sf * (vf - vs) ** 2
                + (ph.c_f * dx * dx if F_p != 0.0 or e_p != 0.0 else 0.0)
                + (ph.c_r * ddelta * ddelta if in_contact else 0.0)
                + ph.c_g * vc * vc + ph.c_T * (self.Omega - om) ** 2 + Q * vf)
        return [vs, a_s, vf, a_f, vr, a_r, vc, a_c, om, alpha, T_sh * self.Omega, diss]

    def energy(self, t: float, z, in_contact: bool) -> float:
        """Kinetic + elastic + gravity + preload energy (J) of the current mode."""
        ph = self.ph
        ys, vs, yf, vf, yr, vr, yc, vc, th, om = z[:10]
        _, e_p, _ = self.pin(z)
        _, delta, _, _ = self.contact(z)
        ke = 0.5 * (ph.m_s * vs * vs + ph.m_f * vf * vf + ph.m_r * vr * vr + ph.m_c * vc * vc
                    + ph.J_c * om * om)
        pe = (ph.preload * ys + 0.5 * ph.k_s * ys * ys + 0.5 * ph.k_sf * (yf - ys) ** 2
              + 0.5 * ph.k_f * e_p * e_p + 0.5 * ph.k_g * yc * yc
              + 0.5 * ph.k_T * (self.Omega * t - th) ** 2
              + ph.gravity * (ph.m_s * ys + ph.m_f * yf + ph.m_r * yr + ph.m_c * yc))
        if in_contact:
            pe += 0.5 * ph.k_r * delta * delta
        return ke + pe

    def static_start(self, theta0: float) -> np.ndarray:
        """Static equilibrium on the base circle (s' = 0), pin closed in compression."""
        ph = self.ph
        s = ph.cam.lift_at(theta0)[0]
        g, h = ph.gravity, 0.5 * ph.gap
        K = np.array([[ph.k_s + ph.k_sf, -ph.k_sf, 0.0, 0.0],
                      [-ph.k_sf, ph.k_sf + ph.k_f, -ph.k_f, 0.0],
                      [0.0, -ph.k_f, ph.k_f + ph.k_r, -ph.k_r],
                      [0.0, 0.0, -ph.k_r, ph.k_r + ph.k_g]])
        f = np.array([-ph.preload - ph.m_s * g, -ph.m_f * g - ph.k_f * h,
                      ph.k_f * h + ph.k_r * s - ph.m_r * g, -ph.k_r * s - ph.m_c * g])
        ys, yf, yr, yc = np.linalg.solve(K, f)
        z = np.zeros(N_STATE)
        z[[0, 2, 4, 6]] = ys, yf, yr, yc
        z[8], z[9] = theta0, self.Omega
        return z


def simulate5(ph: FiveDofPhysics, Omega: float, t_end: float, theta0: float = 0.0,
              how: Integration = DEFAULT_INTEGRATION) -> FiveDofRun:
    """Integrate (F2-6)-(F2-9) from static equilibrium at cam angle theta0 (motor angle
    Omega t, time shifted so that theta(0) = theta0) for t_end seconds, switching the
    roller-cam contact at solve_ivp events (loss: P turns tensile; re-contact: the gap
    closes). The step is capped at half the shortest element period, and a switch
    hidden inside one step is located by brentq on the dense output. ``how``: sample rate,
    rtol and event budget (the method is DOP853)."""
    seg = _Segments5(FiveDofSystem(ph, Omega), theta0, t_end, how)
    run = ContactRun(t=seg.t0, z=seg.system.static_start(theta0))
    e0 = seg.system.energy(seg.t0, run.z, True)
    while run.t < seg.tf and seg.advance(run):
        pass
    z, t0 = run.z, seg.t0
    energy_err = (seg.system.energy(run.t, z, run.contact) - e0) + z[11] + run.d_switch - z[10]
    return _sampled5(seg.system, run, t0, float(energy_err), float(seg.scale))


class _Segments5:
    """The segments of one five-dof run: in contact until loss, in flight until impact."""

    def __init__(self, system: FiveDofSystem, theta0: float, t_end: float, how: Integration
                 ) -> None:
        ph, Omega = system.ph, system.Omega
        self.system, self.how = system, how
        self.t0 = theta0 / Omega
        self.tf = self.t0 + t_end
        n_samp = int(math.floor(t_end * how.sample_rate)) + 1
        self.t_grid = self.t0 + np.arange(n_samp) / how.sample_rate
        w_max = math.sqrt(max((ph.k_s + ph.k_sf) / ph.m_s, (ph.k_sf + ph.k_f) / ph.m_f,
                              (ph.k_f + ph.k_r) / ph.m_r, (ph.k_r + ph.k_g) / ph.m_c))
        self.max_step = 0.5 * 2.0 * math.pi / w_max
        self.scale = max(abs(ph.preload) * ph.cam.lift,
                         (ph.m_s + ph.m_f + ph.m_r) * (Omega * ph.cam.lift) ** 2, 1e-12)
        self.atol = np.array([1e-12, 1e-9] * 4 + [1e-12, 1e-9] + [1e-4 * self.scale] * 2) \
            * (how.rtol / 1e-8)

    def f_end(self, tt: float, zz: np.ndarray) -> float:
        """Contact force P (N): contact ends where it turns tensile."""
        return self.system.contact(zz)[0]

    def f_start(self, tt: float, zz: np.ndarray) -> float:
        """Closing force of the gap (N): contact starts where it turns compressive."""
        ph = self.system.ph
        P, delta, ddelta, _ = self.system.contact(zz)
        return ph.k_r * delta + min(0.0, ph.c_r * ddelta)

    def advance(self, run: ContactRun) -> bool:
        """Integrate one segment of ``run`` in its mode; False when the run ends here."""
        sy, ph, t0, tf, contact = self.system, self.system.ph, self.t0, self.tf, run.contact
        fn = self.f_end if contact else self.f_start
        sol = integrate_segment(run, sy.rhs, fn, tf, self.t_grid, "DOP853", self.how.rtol,
                                self.atol, self.max_step)
        if sol.status < 0:
            run.fail(t0, sol.message)
            return False
        ts, zs = np.asarray(sol.t), np.asarray(sol.y).reshape(N_STATE, -1)
        hit = sol.status == 1 and sol.t_events[0].size > 0
        t_hit = float(sol.t_events[0][0]) if hit else math.inf
        z_hit = sol.y_events[0][0].copy() if hit else None
        sgn = 1.0 if contact else -1.0
        before = ts < t_hit
        wrong = np.array([sgn * fn(tt, zz) < -1e-9 * ph.k_r * ph.cam.lift
                          for tt, zz in zip(ts[before], zs[:, before].T, strict=True)])
        if wrong.size:
            wrong[0] = False
        if wrong.any():
            t_hit = locate_hidden_switch(fn, sol, ts, zs, int(np.flatnonzero(wrong)[0]),
                                         contact, need_sign_change=True)
            z_hit, hit = sol.sol(t_hit), True
            run.n_missed += 1
        run.keep_samples(ts, zs, min(tf, t_hit), t0)
        if not hit:
            run.t, run.z = tf, zs[:, -1]
            return True
        run.switch(t_hit, z_hit, sy.energy, lambda t, z: sy.contact(z)[2])
        if run.n_events > self.how.max_events:
            run.status = "not_converged"
            run.message = f"more than {self.how.max_events} contact changes"
            return False
        return True


def _sampled5(sy: FiveDofSystem, run: ContactRun, t0: float, energy_err: float,
              scale: float) -> FiveDofRun:
    """The run on its sample grid: accelerations, contact and pin forces, pin state."""
    T, Z, C = run.samples(N_STATE)
    acc = np.empty(T.size)
    P = np.empty(T.size)
    Fp = np.empty(T.size)
    open_ = np.empty(T.size, bool)
    for i in range(T.size):
        acc[i] = sy.rhs(T[i], Z[:, i], bool(C[i]))[3]
        P[i] = sy.contact(Z[:, i])[0] if C[i] else 0.0
        Fp[i], e_p, _ = sy.pin(Z[:, i])
        open_[i] = e_p == 0.0
    s = sy.ph.cam.lift_array(Z[8])[0] if T.size else np.empty(0)
    return FiveDofRun(t=T - t0, y=Z[2], v=Z[3], a=acc, y_r=Z[4], y_c=Z[6], theta=Z[8],
                      omega=Z[9], s=s, contact_force=P, pin_force=Fp,
                      in_contact=C.astype(bool), pin_open=open_,
                      energy_error=energy_err, energy_scale=scale,
                      loss_times=[x - t0 for x in run.loss],
                      impact_times=[x - t0 for x in run.impact_t],
                      impact_speeds=list(run.impact_v), nfev=run.nfev,
                      missed_switches=run.n_missed, status=run.status, message=run.message)


# Values of the fig. 2 model used as the "real" test-bed (SI). Table II where it has them;
# the rest are chosen (units and reasons also in conf/task/cam_follower.yaml):
FIVE_DOF_NOMINAL = {
    "m_s": 0.018, "m_f": 0.325, "m_r": 0.040,   # kg, Table II
    "m_c": 0.374,                               # kg, Table II cam mass
    "k_s": 235.0,                               # N/m, Table II
    "c_s": 10.0,            # N s/m, Table II c_rfs: the only damper to the frame
    "spring_preload": 22.0,  # N, as the fig. 7 model (calibrated there)
    "k_sf": 5.0e7,          # N/m, spring seat: steel retainer on a 20 mm shoulder (chosen)
    "c_sf": 50.0,           # N s/m, seat damping, ratio ~0.03 of the m_s seat mode (chosen)
    "k_f": 1.6e8,           # N/m, eq. 1 EA/L: steel stem d = 10 mm, L = 100 mm (chosen)
    "c_f": 100.0,           # N s/m, ratio 0.02 of the roller-on-stem mode (chosen)
    "gap": 20.0e-6,         # m, roller-pin radial clearance, needle bearing C3 (chosen)
    "k_r": 2.5e7,           # N/m, roller + pin bearing + line contact (chosen)
    "c_r": 0.0,             # N s/m, fig. 2 draws no contact damper
    "k_g": 2.0e7,           # N/m, camshaft bending + bearings + frame (chosen)
    "c_g": 270.0,           # N s/m, ratio 0.05 of the cam-on-ground mode (chosen)
    "mu_guide": 0.05, "k_T": 5.0e4, "c_T": 0.5, "J_c": 3.76e-3,  # as the fig. 7 model
}


def physics5_of(values: dict[str, float], cam: CircularArcCam, gravity: float = 9.81,
                v_reg: float = 1e-3) -> FiveDofPhysics:
    """Fig. 2 physics from a parameter dict (keys of FIVE_DOF_NOMINAL)."""
    v = values
    return FiveDofPhysics(
        m_s=v["m_s"], m_f=v["m_f"], m_r=v["m_r"], m_c=v["m_c"], k_s=v["k_s"], c_s=v["c_s"],
        preload=v["spring_preload"], k_sf=v["k_sf"], c_sf=v["c_sf"], k_f=v["k_f"],
        c_f=v["c_f"], gap=v["gap"], k_r=v["k_r"], c_r=v["c_r"], k_g=v["k_g"], c_g=v["c_g"],
        mu_guide=v["mu_guide"], v_reg=v_reg, gravity=gravity, k_T=v["k_T"], c_T=v["c_T"],
        J_c=v["J_c"], cam=cam)
