"""Equations of motion of the reduced multibody model of one APT loading trolley.

Frame: moves with the trolley's arm station along the circle, i.e. rotates at omega = v/R
about the vertical (facility turning anticlockwise seen from above). x forward, y left
(towards the facility's centre), z up; origin at the static sprung-mass centre of gravity.
Inertial effects of the rotation: centrifugal force (constant, as eq. 3) and the Coriolis
force of the chassis' small horizontal motions (it does no work); the gyroscopic terms of
roll/pitch/yaw rates with omega (< 0.6 rad/s) are neglected.
Left wheel = inner wheel (y = +track/2), right wheel = outer (y = -track/2).

Generalised coordinates q (small displacements from the reference geometry in which the
tyres touch the flat road undeflected):

====  =======  ====================================================================
 0    x_c      chassis longitudinal displacement relative to the arm (m)
 1    y_c      chassis lateral displacement relative to the arm, + towards centre (m)
 2    z_c      chassis heave (m)
 3    phi      chassis roll about x (rad)
 4    theta    chassis pitch about y (rad)
 5    psi      chassis yaw about z (rad)
 6    z_L      left wheel-centre vertical displacement = trailing-arm travel (m)
 7    z_R      right wheel-centre vertical displacement (m)
 8    delta    steer angle of both wheels (one tie rod), + towards the outside (rad)
====  =======  ====================================================================

Mass matrix: diagonal. The unsprung masses move laterally and longitudinally with the
chassis (trailing arms are rigid in those directions) and are lumped into x/y inertia.

Force elements (small-angle kinematics; a point r = (x, y, z) of the chassis moves by
dx = x_c + z theta - y psi, dy = y_c + x psi - z phi, dz = z_c + y phi - x theta):
- suspension spring (preload m_s g/2) + damper per side, between wheel and chassis at
  (x_a, +-track/2) as a wheel rate (massless trailing arm);
- optional bar joining the two trailing arms (spring on the difference of arm travels);
- tyre vertical: point follower, spring-damper on the road height, no tension (lift-off);
- road-slope force (``profile_slope_force``): the road reaction acts along the exact normal
  of the profile, so besides its vertical component Fz (the point-follower load) it has a
  horizontal component -Fz dz_r/ds along the contact point's travel direction (s = arc
  length along the wheel's own track, at radius R - y_w); applied at the contact point like
  the longitudinal tyre forces, so it reaches the bearings and the arm. See
  :meth:`TrolleyModel.tyres`;
- tyre horizontal: Fiala forces (tasks.apt.fiala) at the contact point (x_a, +-track/2,
  -h_g), carried to the chassis by the arms; rolling resistance (f0 + K v^2) Fz (eq. 4)
  along the wheel heading; slip angle alpha = delta - psi + dy_contact/dt / v;
  aligning moment on the wheel (reaction on the chassis yaw), mechanical trail t_m;
- tie rod: actuator displacement u, rod stiffness/damping, steering arm r_s; kingpin damping;
- bearings: 4 vertical rails (x = +-rail_x, y = +-rail_y) with 2 ball-recirculation bearings
  each (heights h_b_low, h_b_high w.r.t. the CG); each bearing is a horizontal x-y spring +
  damper and carries no vertical force (rails are vertical); optional lateral misfit of the
  front-left rail;
- gravity, centrifugal force m v^2/R (sprung at the CG, unsprung at the wheel centres),
  aerodynamic drag 1/2 rho S C_x v^2 (eq. 5) at the CG.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from tasks.apt.fiala import fiala_forces, fiala_scalar

G = 9.80665
N_DOF = 9
X, Y, Z, PHI, THE, PSI, ZL, ZR, DEL = range(N_DOF)
DOF_NAMES = ("x_c", "y_c", "z_c", "phi", "theta", "psi", "z_L", "z_R", "delta")


def jx(r: tuple[float, float, float]) -> np.ndarray:
    """Row d(dx)/dq of a chassis point r = (x, y, z) relative to the CG."""
    row = np.zeros(N_DOF)
    row[X], row[THE], row[PSI] = 1.0, r[2], -r[1]
    return row


def jy(r: tuple[float, float, float]) -> np.ndarray:
    """Row d(dy)/dq of a chassis point."""
    row = np.zeros(N_DOF)
    row[Y], row[PSI], row[PHI] = 1.0, r[0], -r[2]
    return row


def jz(r: tuple[float, float, float]) -> np.ndarray:
    """Row d(dz)/dq of a chassis point."""
    row = np.zeros(N_DOF)
    row[Z], row[PHI], row[THE] = 1.0, r[1], -r[0]
    return row


@dataclass
class TrolleyModel:
    """Assembled constant matrices and the parameters needed by the nonlinear forces."""

    p: object                      # AptTrolleyParams (kept untyped to avoid an import cycle)
    mass: np.ndarray               # (9,) diagonal mass matrix, kg / kg m^2
    K: np.ndarray                  # (9, 9) stiffness of the linear elements
    C: np.ndarray                  # (9, 9) damping of the linear elements
    f_const: np.ndarray            # (9,) constant generalised forces (gravity, preload, ...)
    f_u: np.ndarray                # (9,) generalised force per unit tie-rod displacement
    J_susp: np.ndarray             # (2, 9) suspension travel rows (left, right)
    J_bx: np.ndarray               # (8, 9) bearing x rows
    J_by: np.ndarray               # (8, 9) bearing y rows
    e_by: np.ndarray               # (8,) bearing y misfit (m)
    r_b: np.ndarray                # (8, 3) bearing positions
    J_cx: np.ndarray               # (2, 9) contact-point x rows
    J_cy: np.ndarray               # (2, 9) contact-point y rows (with trail)
    y_w: np.ndarray                # (2,) wheel lateral positions
    m_s: float
    m_tot: float
    Fz_nom: float
    f_rr: float                    # rolling coefficient f0 + K v^2
    A_lin: np.ndarray = field(init=False)   # (9, 18) -[K C] / mass
    b_lin: np.ndarray = field(init=False)   # (9,) f_const / mass
    b_u: np.ndarray = field(init=False)     # (9,) f_u / mass
    b_ud: np.ndarray = field(init=False)    # (9,) f_ud / mass
    f_ud: np.ndarray = field(init=False)    # (9,) generalised force per unit actuator rate
    u_start: float = 0.0                    # tie-rod actuator travel at t = 0 (m)
    u_end: float = 0.0                      # ... after the ramp (m)
    t_ramp: float = 0.0                     # ramp duration (s); 0 = constant u_end
    road_shift: float = 0.0                 # time advance of the sine profile (s): the
                                            # trolley sees the road of time t + road_shift
    slope: bool = field(init=False)         # apply the road-slope force
    slope_dir: np.ndarray = field(init=False)  # (2, 2) u_c / |u_c|^2 per wheel (s/m)
    _sdir: list = field(init=False, repr=False)  # slope_dir as nested floats for rhs_fast
    _c: tuple = field(init=False, repr=False)  # plain-float parameters for rhs_fast
    cor: float = field(init=False)          # 2 m_tot omega, Coriolis coefficient (kg/s)

    def __post_init__(self) -> None:
        self.A_lin = -np.hstack([self.K, self.C]) / self.mass[:, None]
        self.b_lin = self.f_const / self.mass
        self.b_u = self.f_u / self.mass
        self.f_ud = np.zeros(N_DOF)
        self.f_ud[DEL] = self.p.c_tr * self.p.r_s
        self.b_ud = self.f_ud / self.mass
        p = self.p
        self.cor = 2.0 * self.m_tot * p.v / p.R
        # ground velocity of the contact points when the chassis rests on its arm (arm frame
        # components): u_c = omega (R - y_w, x_a); the profile's slope along the track is
        # dz_r/ds = zrd / |u_c| and its direction u_c / |u_c|
        omega = p.v / p.R
        u_c = omega * np.stack([p.R - self.y_w, np.full(2, p.x_a)], axis=-1)
        self.slope_dir = u_c / (u_c**2).sum(-1, keepdims=True)
        self._sdir = self.slope_dir.tolist()
        self.slope = bool(p.profile_slope_force)      # on the flat road zrd = 0: no force
        self._c = (float(p.v), float(p.k_t), float(p.c_t), float(p.s), 0.5 * p.C_alpha,
                   0.5 * p.C_s, float(p.mu0), float(p.mu1), float(p.contact_half_length),
                   float(self.f_rr), float(p.amplitude), 2.0 * math.pi * p.v / p.wavelength,
                   p.wavelength / p.v, p.profile == "sine_left", float(p.m_u), float(p.x_a))

    # ------------------------------------------------------------------ road
    def road(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Road height and its rate under (left, right) wheels: arrays (..., 2) in m, m/s."""
        p = self.p
        t = np.asarray(t, dtype=float)
        z = np.zeros(t.shape + (2,))
        zd = np.zeros(t.shape + (2,))
        if p.profile == "sine_left":
            w = 2.0 * np.pi * p.v / p.wavelength
            T_r = p.wavelength / p.v                       # amplitude fade-in over 1 period
            ramp = t < T_r
            env = np.where(ramp, 0.5 * (1.0 - np.cos(np.pi * t / T_r)), 1.0)
            envd = np.where(ramp, 0.5 * np.pi / T_r * np.sin(np.pi * t / T_r), 0.0)
            ph = w * (t + self.road_shift + p.x_a / p.v)
            s, c = np.sin(ph), np.cos(ph)
            z[..., 0] = p.amplitude * env * s
            zd[..., 0] = p.amplitude * (envd * s + env * w * c)
        return z, zd

    # ------------------------------------------------------------------ forces
    def tyres(self, t: np.ndarray, q: np.ndarray, qd: np.ndarray) -> dict[str, np.ndarray]:
        """Tyre forces for states q, qd of shape (..., 9); per-wheel arrays (..., 2)."""
        p = self.p
        zr, zrd = self.road(t)
        pen = zr - q[..., [ZL, ZR]]
        pend = zrd - qd[..., [ZL, ZR]]
        touch = pen > 0.0
        Fz = np.where(touch, np.maximum(p.k_t * pen + p.c_t * pend, 0.0), 0.0)
        Fz_c = p.k_t * np.maximum(pen, 0.0)                  # conservative (spring) part
        load = Fz / self.Fz_nom
        gamma = (q[..., DEL] - q[..., PSI])[..., None]       # wheel steer relative to path
        yd_c = qd @ self.J_cy.T
        alpha = gamma + yd_c / p.v
        fx, fy, mz = fiala_forces(Fz, alpha, p.s, 0.5 * p.C_alpha * load,
                                  0.5 * p.C_s * load, p.mu0, p.mu1, p.contact_half_length)
        F_long = -(self.f_rr * Fz + fx)                      # along the wheel heading
        F_lat = -fy                                          # + to the wheel's left
        cg, sg = np.cos(gamma), np.sin(gamma)
        Fx = F_long * cg + F_lat * sg
        Fy = -F_long * sg + F_lat * cg
        if self.slope:
            # road normal n ~ (-dz_r/ds, 1) in (travel, up): with the vertical component Fz,
            # the normal force's travel component is -Fz dz_r/ds exactly (no small-slope
            # approximation); dz_r/ds u_c/|u_c| = zrd u_c/|u_c|^2
            g = -Fz * zrd
            Fx_s, Fy_s = g * self.slope_dir[:, 0], g * self.slope_dir[:, 1]
            Fx = Fx + Fx_s
            Fy = Fy + Fy_s
        else:
            Fx_s = Fy_s = np.zeros_like(Fz)
        return {"Fz": Fz, "Fz_c": Fz_c, "pen": pen, "pend": pend, "zr": zr, "zrd": zrd,
                "alpha": alpha, "Fx": Fx, "Fy": Fy, "Fx_slope": Fx_s, "Fy_slope": Fy_s,
                "Mz": mz, "F_lat": F_lat, "F_long": F_long}

    def steer_input(self, t: np.ndarray | float) -> tuple[np.ndarray, np.ndarray]:
        """Tie-rod actuator displacement u(t) (m) and rate (m/s): constant ``u_end``, or a
        half-cosine ramp from ``u_start`` over ``t_ramp`` seconds."""
        t = np.asarray(t, dtype=float)
        if self.t_ramp <= 0.0:
            return np.full(t.shape, self.u_end), np.zeros(t.shape)
        x = np.clip(t / self.t_ramp, 0.0, 1.0)
        du = self.u_end - self.u_start
        u = self.u_start + du * 0.5 * (1.0 - np.cos(np.pi * x))
        ud = np.where(t < self.t_ramp, du * 0.5 * np.pi / self.t_ramp * np.sin(np.pi * x), 0.0)
        return u, ud

    def generalized_forces(self, t: np.ndarray, q: np.ndarray, qd: np.ndarray,
                           u: np.ndarray | float, ud: np.ndarray | float = 0.0
                           ) -> tuple[np.ndarray, dict[str, np.ndarray], np.ndarray]:
        """Q(q, qd, t) (..., 9), tyre dict, and the non-potential power (...,) in W.

        The power is dE/dt of E = kinetic + all potentials (linear springs, constant forces,
        tyre springs, with the road's explicit time dependence): dampers, tyre horizontal
        forces (road-slope force included) and aligning moments, tyre damping, the road doing
        work on the tyre spring and the tie-rod actuator (rate ud) doing work on the tie rod.
        """
        ty = self.tyres(t, q, qd)
        u = np.asarray(u, dtype=float)[..., None]
        ud = np.asarray(ud, dtype=float)[..., None]
        Q_lin = self.f_const + u * self.f_u + ud * self.f_ud - q @ self.K.T - qd @ self.C.T
        Q_t = ty["Fx"] @ self.J_cx + ty["Fy"] @ self.J_cy
        Mz = ty["Mz"].sum(axis=-1)
        Q_t[..., PSI] += Mz
        Q_t[..., DEL] -= Mz
        Q = Q_lin + Q_t
        Q[..., 0] += self.cor * qd[..., 1]      # Coriolis -2 m omega x v_rel (no work)
        Q[..., 1] -= self.cor * qd[..., 0]
        Q[..., ZL] += ty["Fz"][..., 0]
        Q[..., ZR] += ty["Fz"][..., 1]
        zwd = qd[..., [ZL, ZR]]
        p = self.p
        F_act = p.k_tr * (u[..., 0] - p.r_s * q[..., DEL]) + p.c_tr * p.r_s * qd[..., DEL]
        power = (-np.einsum("...i,ij,...j->...", qd, self.C, qd)
                 + np.einsum("...i,...i->...", qd, Q_t)
                 + ((ty["Fz"] - ty["Fz_c"]) * zwd + ty["Fz_c"] * ty["zrd"]).sum(axis=-1)
                 + ud[..., 0] * F_act)
        return Q, ty, power

    def energy(self, t: np.ndarray, q: np.ndarray, qd: np.ndarray,
               u: np.ndarray | float) -> np.ndarray:
        """Total mechanical energy in the moving frame (J), arrays (..., 9) -> (...)."""
        p = self.p
        u = np.asarray(u, dtype=float)
        zr, _ = self.road(t)
        pen = np.maximum(zr - q[..., [ZL, ZR]], 0.0)
        kin = 0.5 * np.einsum("...i,i,...i->...", qd, self.mass, qd)
        pot = (0.5 * np.einsum("...i,ij,...j->...", q, self.K, q)
               - q @ self.f_const - u * (q @ self.f_u) + 0.5 * p.k_tr * u**2
               + 0.5 * p.k_t * (pen**2).sum(axis=-1))
        return kin + pot

    def rhs(self, t: float, y: np.ndarray) -> np.ndarray:
        """State derivative for solve_ivp (vectorised: y of shape (19,) or (19, k))."""
        yt = y.T
        q, qd = yt[..., :N_DOF], yt[..., N_DOF:2 * N_DOF]
        tt = np.full(yt.shape[:-1], t)
        u, ud = self.steer_input(tt)
        Q, _, power = self.generalized_forces(tt, q, qd, u, ud)
        out = np.concatenate([qd, Q / self.mass, power[..., None]], axis=-1)
        return out.T

    def rhs_fast(self, t: float, y: np.ndarray) -> np.ndarray:
        """Same derivative as :meth:`rhs` for one state (19,), with plain-float tyre sums."""
        (v, k_t, c_t, s_slip, C_a, C_s, mu0, mu1, a_c, f_rr, amp, w, T_r, sine, m_u,
         x_a) = self._c
        qd = y[N_DOF:2 * N_DOF]
        yl = y.tolist()
        if self.t_ramp > 0.0 and t < self.t_ramp:
            x = math.pi * t / self.t_ramp
            du = self.u_end - self.u_start
            u = self.u_start + du * 0.5 * (1.0 - math.cos(x))
            ud = du * 0.5 * math.pi / self.t_ramp * math.sin(x)
        else:
            u, ud = self.u_end, 0.0
        acc = self.A_lin @ y[:2 * N_DOF] + self.b_lin + u * self.b_u + ud * self.b_ud
        power = -float(qd @ (self.C @ qd))
        if ud != 0.0:
            p = self.p
            power += ud * (p.k_tr * (u - p.r_s * yl[DEL]) + p.c_tr * p.r_s * yl[N_DOF + DEL])
        zr0 = zrd0 = 0.0
        if sine:                               # road under the left wheel (right flat)
            if t < T_r:
                env = 0.5 * (1.0 - math.cos(math.pi * t / T_r))
                envd = 0.5 * math.pi / T_r * math.sin(math.pi * t / T_r)
            else:
                env, envd = 1.0, 0.0
            ph = w * (t + self.road_shift + x_a / v)
            sn, cs = math.sin(ph), math.cos(ph)
            zr0 = amp * env * sn
            zrd0 = amp * (envd * sn + env * w * cs)
        gamma = yl[DEL] - yl[PSI]
        cg, sg = math.cos(gamma), math.sin(gamma)
        yd_c = (self.J_cy @ qd).tolist()
        Fxs, Fys = [0.0, 0.0], [0.0, 0.0]
        mz_sum = 0.0
        slope, sdir = self.slope, self._sdir
        for i, zr, zrd in ((0, zr0, zrd0), (1, 0.0, 0.0)):
            zw, zwd = yl[ZL + i], yl[N_DOF + ZL + i]
            pen = zr - zw
            if pen > 0.0:
                Fz = max(k_t * pen + c_t * (zrd - zwd), 0.0)
                Fz_c = k_t * pen
            else:
                Fz = Fz_c = 0.0
            load = Fz / self.Fz_nom
            alpha = gamma + yd_c[i] / v
            fx, fy, mz = fiala_scalar(Fz, alpha, s_slip, C_a * load, C_s * load, mu0, mu1,
                                      a_c)
            F_long = -(f_rr * Fz + fx)
            F_lat = -fy
            Fxs[i] = F_long * cg + F_lat * sg
            Fys[i] = -F_long * sg + F_lat * cg
            if slope:                          # road-slope force, see tyres()
                Fxs[i] += -Fz * zrd * sdir[i][0]
                Fys[i] += -Fz * zrd * sdir[i][1]
            mz_sum += mz
            acc[ZL + i] += Fz / m_u
            power += (Fz - Fz_c) * zwd + Fz_c * zrd
        Q_t = np.array(Fxs) @ self.J_cx + np.array(Fys) @ self.J_cy
        Q_t[PSI] += mz_sum
        Q_t[DEL] -= mz_sum
        acc += Q_t / self.mass
        acc[0] += self.cor * yl[N_DOF + 1] / self.m_tot     # Coriolis (does no work)
        acc[1] -= self.cor * yl[N_DOF] / self.m_tot
        power += float(qd @ Q_t)
        return np.concatenate([qd, acc, [power]])

    def bearing_forces(self, q: np.ndarray, qd: np.ndarray
                       ) -> tuple[np.ndarray, np.ndarray]:
        """Forces of the arm on the chassis at each bearing, x and y: arrays (..., 8) in N."""
        p = self.p
        Fbx = -p.K_b * (q @ self.J_bx.T) - p.c_b * (qd @ self.J_bx.T)
        Fby = -p.K_b * (q @ self.J_by.T - self.e_by) - p.c_b * (qd @ self.J_by.T)
        return Fbx, Fby


def build_model(p: object) -> TrolleyModel:
    """Assemble the constant matrices of the trolley model from AptTrolleyParams."""
    m_tot = p.W_tot / G
    m_s = m_tot - 2.0 * p.m_u
    mass = np.array([m_tot, m_tot, m_s, p.I_xx, p.I_yy, p.I_zz, p.m_u, p.m_u, p.I_k])
    K = np.zeros((N_DOF, N_DOF))
    C = np.zeros((N_DOF, N_DOF))
    f = np.zeros(N_DOF)
    y_w = np.array([0.5 * p.track, -0.5 * p.track])

    # suspensions (wheel rate, preload m_s g / 2) and optional bar between the arms
    J_susp = np.zeros((2, N_DOF))
    for i in range(2):
        J = -jz((p.x_a, y_w[i], 0.0))
        J[ZL + i] += 1.0
        J_susp[i] = J
        K += p.k_s * np.outer(J, J)
        C += p.c_s * np.outer(J, J)
        f += -0.5 * m_s * G * J
    J_bar = J_susp[0] - J_susp[1]
    K += p.bar_stiffness * np.outer(J_bar, J_bar)

    # bearings: 4 rails x 2 heights; x and y springs
    r_b, J_bx, J_by, e_by = [], [], [], []
    for sx in (1.0, -1.0):
        for sy in (1.0, -1.0):
            for h in (p.h_b_low, p.h_b_high):
                r = (sx * p.rail_x, sy * p.rail_y, h)
                r_b.append(r)
                J_bx.append(jx(r))
                J_by.append(jy(r))
                e_by.append(p.rail_misalignment if (sx > 0 and sy > 0) else 0.0)
    J_bx, J_by, e_by = np.array(J_bx), np.array(J_by), np.array(e_by)
    K += p.K_b * (J_bx.T @ J_bx + J_by.T @ J_by)
    C += p.c_b * (J_bx.T @ J_bx + J_by.T @ J_by)
    f += p.K_b * (J_by.T @ e_by)

    # tie rod and kingpin damping
    J_tr = np.zeros(N_DOF)
    J_tr[DEL] = p.r_s
    K += p.k_tr * np.outer(J_tr, J_tr)
    C += p.c_tr * np.outer(J_tr, J_tr)
    C[DEL, DEL] += p.c_k
    f_u = p.k_tr * J_tr

    # gravity, centrifugal (towards -y), aerodynamic drag (towards -x)
    f[Z] -= m_s * G
    f[ZL] -= p.m_u * G
    f[ZR] -= p.m_u * G
    a_c = p.v**2 / p.R
    f += -m_s * a_c * jy((0.0, 0.0, 0.0))
    for i in range(2):
        f += -p.m_u * a_c * jy((p.x_a, y_w[i], -p.h_g + p.r_w))
    f += -0.5 * p.rho * p.S * p.C_x * p.v**2 * jx((0.0, 0.0, 0.0))

    # tyre contact points
    J_cx = np.array([jx((p.x_a, y_w[i], -p.h_g)) for i in range(2)])
    J_cy = np.array([jy((p.x_a, y_w[i], -p.h_g)) for i in range(2)])
    J_cy[:, DEL] += p.t_m

    return TrolleyModel(p=p, mass=mass, K=K, C=C, f_const=f, f_u=f_u, J_susp=J_susp,
                        J_bx=J_bx, J_by=J_by, e_by=e_by, r_b=np.array(r_b), J_cx=J_cx,
                        J_cy=J_cy, y_w=y_w, m_s=m_s, m_tot=m_tot, Fz_nom=0.5 * p.W_tot,
                        f_rr=p.f0 + p.K * p.v**2)
