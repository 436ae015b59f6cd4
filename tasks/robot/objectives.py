"""Objective functions f1..f7 and constraints of the 4R design problem, with gradients.

Design vector x = (L_1..L_4 [m], A_1..A_4 [m^2]). All objectives are dimensionless and
minimised:
  f1 = |1 - R_robot/R_human|                      (eq. 2)
  f2 = |1 - M_T/M_d|                              (eq. 5)
  f3..f5 = dS_max,axis / dS_d,axis                (eq. 8, see note)
  f6 = t_path / t_straight                        (eq. 11, see note)
  f7 = HIC / HIC_sd                               (eq. 16, see note)
Note: the paper prints f_i = 1 - ratio for i = 3..7, which decreases as the design gets
worse (more compliant, slower, more harmful); minimising it literally would reward bad
designs. We minimise the ratio itself, i.e. maximise the paper's 1 - ratio. The absolute
values of f1, f2 are smoothed, |u| ~ sqrt(u^2 + eps^2) - eps, so the gradient-based solver
and the KKT check see C^1 functions (error at most eps).

Constraints, feasible when >= 0 (scipy convention):
  g_hic = 1 - HIC/HIC_max          (HIC < 100, sec. 3.5)
  g_v   = 1 - v_ee/v_max           (end-effector standard speed <= 2 m/s, sec. 3.5)
  g_det = log10(kappa_min/kappa_floor), kappa = det C / (tr C / 3)^3 the normalised
          determinant of the compliance C = K^-1 over the workspace (eq. 10: K regular)
  g_joint = smallest distance (rad) of the task move's end postures from the joint box
          (eq. 13; the polynomial is monotone, so the ends decide)
Bounds (eqs. 3, 4, 7) are passed to the optimiser as box bounds.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from tasks.robot import hic as hicm
from tasks.robot.kinematics import compliance, compliance_grad, forward, joint_grid, springs
from tasks.robot.reach import max_reach
from tasks.robot.trajectory import joint_travel, min_time, peak_factors

OBJ_NAMES = ("f1_reach", "f2_mass", "f3_dx", "f4_dy", "f5_dz", "f6_time", "f7_hic")
CON_NAMES = ("g_hic", "g_speed", "g_det", "g_joint")
N_CON = len(CON_NAMES)
TIE_RTOL = 1e-5


@dataclass(frozen=True)
class Model:
    """Numeric constants of the design problem (SI), built from the task Params."""

    E: np.ndarray                 # Pa, Young's modulus of each link
    rho: np.ndarray               # kg/m^3, link densities
    m_motor: np.ndarray           # kg, actuator masses
    m_components: float           # kg, other components (eq. 6 third sum)
    k_motor: np.ndarray           # N m/rad, actuator torsional stiffness
    q_min: np.ndarray             # rad
    q_max: np.ndarray             # rad
    n_workspace: int              # grid points per joint for the workspace
    wrench: np.ndarray            # N, force on H (sec. 4: 10 N per component)
    R_human: float                # m
    M_desired: float              # kg
    dS_design: np.ndarray         # m, design compliant displacements (x, y, z)
    t_straight: float             # s
    HIC_design: float             # 1
    q_ref: np.ndarray             # rad, reference posture of the task move
    dx_task: np.ndarray           # m, Cartesian task move
    w_max: np.ndarray             # rad/s
    a_max: np.ndarray             # rad/s^2
    j_max: np.ndarray             # rad/s^3
    degree: int                   # polynomial degree of eq. 12
    m_oper: float                 # kg
    omega_std: float              # rad/s, standard motor speed for v_ee = omega_std R
    HIC_max: float
    v_max: float                  # m/s
    kappa_floor: float
    eps_abs: float
    kcov_model: str = "bending"  # eq. 22 reading, see hic.k_cover
    wall: float = 0.0            # m, tube wall of the links (0: solid rods)
    workspace: np.ndarray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "workspace",
                           joint_grid(self.q_min, self.q_max, self.n_workspace))


@dataclass
class Evaluation:
    """Values (and, if requested, gradients w.r.t. x) of objectives and constraints."""

    f: np.ndarray                  # (7,)
    g: np.ndarray                  # (3,)
    df: np.ndarray | None          # (7, 8)
    dg: np.ndarray | None          # (4, 8)
    info: dict[str, float]         # physical values: reach, mass, displacements, ...
    # objectives that are a max of smooth pieces (f3..f6) and sit on a tie: gradients of
    # every piece within TIE_RTOL of the max, (k, 8); used for the Clarke KKT check
    df_pieces: dict[int, np.ndarray] = field(default_factory=dict)


def _sabs(u: float, eps: float) -> tuple[float, float]:
    r = np.sqrt(u * u + eps * eps)
    return float(r - eps), float(u / r)


@dataclass
class _Parts:
    """Gradients, tie pieces and physical values filled objective by objective."""

    df: np.ndarray = field(default_factory=lambda: np.zeros((7, 8)))
    dg: np.ndarray = field(default_factory=lambda: np.zeros((N_CON, 8)))
    info: dict[str, float] = field(default_factory=dict)
    pieces: dict[int, np.ndarray] = field(default_factory=dict)


def evaluate(x: np.ndarray, m: Model, grad: bool = True) -> Evaluation:
    """All objectives and constraints at design x = (L [m], A [m^2])."""
    x = np.asarray(x, dtype=float)
    L, A = x[:4], x[4:]
    p = _Parts()
    f1, R, dR = _reach(L, m, p)
    f2, M, dM = _mass(L, A, m, p)
    f35, g_det = _compliance(L, A, m, p, grad)
    f6, g_joint = _path_time(L, m, p)
    f7, g_hic, g_v = _hic(L, A, m, p, (R, dR), (M, dM))
    f = np.r_[f1, f2, f35, f6, f7]
    g = np.array([g_hic, g_v, g_det, g_joint])
    return Evaluation(f=f, g=g, df=p.df if grad else None, dg=p.dg if grad else None,
                      info=p.info, df_pieces=p.pieces if grad else {})


def _reach(L: np.ndarray, m: Model, p: _Parts) -> tuple[float, float, np.ndarray]:
    """f1, the reach R (m) and dR/dL (eqs. 1-2)."""
    R, dR, _ = max_reach(L, m.q_min, m.q_max)
    f1, s1 = _sabs(1.0 - R / m.R_human, m.eps_abs)
    p.df[0, :4] = -s1 * dR / m.R_human
    p.info["reach"] = R
    return f1, R, dR


def _mass(L: np.ndarray, A: np.ndarray, m: Model, p: _Parts
          ) -> tuple[float, float, np.ndarray]:
    """f2, the total mass M (kg) and dM/dx (eqs. 5-6)."""
    M = float(np.sum(m.rho * A * L) + np.sum(m.m_motor) + m.m_components)
    dM = np.r_[m.rho * A, m.rho * L]
    f2, s2 = _sabs(1.0 - M / m.M_desired, m.eps_abs)
    p.df[1] = -s2 * dM / m.M_desired
    p.info["mass"] = M
    p.info["mass_links"] = float(np.sum(m.rho * A * L))
    return f2, M, dM


def _compliance(L: np.ndarray, A: np.ndarray, m: Model, p: _Parts, grad: bool
                ) -> tuple[np.ndarray, float]:
    """f3-f5, the compliant displacements over the workspace (eqs. 8-9, 18-21), and g_det,
    the normalised determinant of C (= 1/det K) over the workspace (eq. 10)."""
    sp = springs(L, A, m.E, m.k_motor, m.wall)
    C = compliance(forward(m.workspace, L), sp)
    dS = C @ m.wrench
    k_star = np.argmax(np.abs(dS), axis=0)
    dS_max = np.abs(dS[k_star, [0, 1, 2]])
    for ax in range(3):
        p.info[f"dS_{'xyz'[ax]}"] = float(dS_max[ax])
    detC = np.linalg.det(C)
    trC = np.trace(C, axis1=1, axis2=2)
    kappa = detC / (trC / 3.0) ** 3
    k_min = int(np.argmin(kappa))
    g_det = float(np.log10(kappa[k_min] / m.kappa_floor))
    p.info["kappa_min"] = float(kappa[k_min])
    p.info["det_K_min"] = float(1.0 / np.max(detC))
    if grad:
        idx = np.unique(np.r_[k_star, k_min])
        dC = compliance_grad(forward(m.workspace[idx], L), sp)  # (n, 8, 3, 3)
        pos = {int(k): j for j, k in enumerate(idx)}
        for ax in range(3):
            j = pos[int(k_star[ax])]
            sgn = np.sign(dS[k_star[ax], ax])
            p.df[2 + ax] = sgn * (dC[j] @ m.wrench)[:, ax] / m.dS_design[ax]
        for ax in range(3):
            a = np.abs(dS[:, ax])
            ties = np.flatnonzero(a >= a.max() * (1.0 - TIE_RTOL))
            if ties.size > 1:
                dCt = compliance_grad(forward(m.workspace[ties], L), sp)
                sg = np.sign(dS[ties, ax])
                p.pieces[2 + ax] = (sg[:, None] * (dCt @ m.wrench)[:, :, ax]) / m.dS_design[ax]
        j = pos[k_min]
        Ci = np.linalg.inv(C[k_min])
        dlogdet = np.einsum("ij,xji->x", Ci, dC[j])
        dtr = np.trace(dC[j], axis1=1, axis2=2)
        p.dg[2] = (dlogdet - 3.0 * dtr / trC[k_min]) / np.log(10.0)
    return dS_max / m.dS_design, g_det


def _path_time(L: np.ndarray, m: Model, p: _Parts) -> tuple[float, float]:
    """f6, the path time of the task move (eqs. 11-14), and g_joint, its smallest distance
    (rad) from the joint box (eq. 13)."""
    ref = forward(m.q_ref[None, :], L)
    dq, ddq = joint_travel(ref, m.dx_task)
    t_path, dT, i_lim, what = min_time(dq, m.w_max, m.a_max, m.j_max, m.degree)
    f6 = t_path / m.t_straight
    p.df[5, :4] = dT @ ddq / m.t_straight
    tie_grads = time_pieces(dq, m, t_path)
    if len(tie_grads) > 1:
        p.pieces[5] = np.array([np.r_[gq @ ddq, np.zeros(4)] for gq in tie_grads]) \
            / m.t_straight
    p.info["t_path"] = t_path
    # eq. 13: the move runs from q_ref - dq/2 to q_ref + dq/2 (monotone polynomial)
    half = np.array([-0.5, 0.5])
    ends = m.q_ref[None, :] + np.outer(half, dq)
    margins = np.r_[ends - m.q_min, m.q_max - ends]  # (4, 4): rows lo(-), lo(+), hi(-), hi(+)
    r_min, i_min = np.unravel_index(int(np.argmin(margins)), margins.shape)
    g_joint = float(margins[r_min, i_min])
    sgn = half[r_min % 2] * (1.0 if r_min < 2 else -1.0)
    p.dg[3, :4] = sgn * ddq[i_min, :]
    p.info["q_path_margin"] = g_joint
    p.info["t_path_joint"] = float(i_lim + 1)
    p.info["t_path_limit"] = float(("velocity", "acceleration", "jerk").index(what))
    return f6, g_joint


def _hic(L: np.ndarray, A: np.ndarray, m: Model, p: _Parts,
         reach: tuple[float, np.ndarray], mass: tuple[float, np.ndarray]
         ) -> tuple[float, float, float]:
    """f7, the HIC (eqs. 15-16, 22) at the standard end-effector speed v = omega_std R, and
    the constraints g_hic (HIC < HIC_max) and g_speed (v <= v_max)."""
    (R, dR), (M, dM) = reach, mass
    kc, dkc_dL4, dkc_dA4 = hicm.k_cover(L[3], A[3], m.E[3], m.kcov_model, m.wall)
    v = m.omega_std * R
    H = hicm.hic(kc, M, m.m_oper, v)
    a_k, a_m, a_v = hicm.hic_log_partials(M, m.m_oper)
    dlnH = a_m * dM
    dlnH[:4] += a_v * dR / R
    dlnH[3] += a_k * dkc_dL4 / kc
    dlnH[7] += a_k * dkc_dA4 / kc
    f7 = H / m.HIC_design
    p.df[6] = f7 * dlnH
    p.info["k_cov"] = kc
    p.info["v_ee"] = v
    p.info["hic"] = H
    p.dg[0] = -H / m.HIC_max * dlnH
    p.dg[1, :4] = -m.omega_std * dR / m.v_max
    p.info["hic_at_vmax"] = hicm.hic(kc, M, m.m_oper, m.v_max)
    return f7, 1.0 - H / m.HIC_max, 1.0 - v / m.v_max


def time_pieces(dq: np.ndarray, m: Model, t_path: float) -> list[np.ndarray]:
    """Gradients d T_piece / d(dq) of every (joint, limit) duration tied with t_path."""
    cv, ca, cj = peak_factors(m.degree)
    d = np.abs(dq)
    out = []
    for i in range(4):
        if d[i] == 0.0:
            continue
        for k, t in enumerate((cv * d[i] / m.w_max[i], np.sqrt(ca * d[i] / m.a_max[i]),
                               np.cbrt(cj * d[i] / m.j_max[i]))):
            if t >= t_path * (1.0 - TIE_RTOL):
                gq = np.zeros(4)
                gq[i] = (cv / m.w_max[i], 0.5 * t / d[i], t / (3.0 * d[i]))[k] * np.sign(dq[i])
                out.append(gq)
    return out
