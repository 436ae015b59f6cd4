"""Parameters of the 4R service-robot design task (paper sec. 3-4, Tables I-II).

Values the paper does not publish are chosen and calibrated against the Table I initial
guess / Table II initial column; see conf/task/robot_design.yaml for the reasoning.
"""

from __future__ import annotations

from typing import Annotated, Literal

import numpy as np
from pydantic import Field, model_validator

from tasks.params import P, Params
from tasks.robot.objectives import Model


def _vec(n: int, **bounds: float) -> object:
    """Tuple type of n floats, each within ``bounds`` (pydantic Field ge/gt/le/lt)."""
    item = Annotated[float, Field(**bounds)]
    return tuple[(item,) * n]  # type: ignore[misc]


LEN4 = _vec(4, gt=0.0, le=2.0)
AREA4 = _vec(4, gt=0.0, le=0.05)
MASS4 = _vec(4, ge=0.0, le=50.0)
STIFF4 = _vec(4, gt=1.0, le=1e9)
ANGLE4 = _vec(4, ge=-360.0, le=360.0)
MOVE3 = _vec(3, ge=-3.0, le=3.0)
WEIGHT7 = _vec(7, ge=0.0, le=1e3)


class RobotParams(Params):
    """SIDEMAR two-module 4R arm: design evaluation, scalarised optimum or Pareto front."""

    mode: Literal["evaluate", "scalarized", "pareto", "paper_check"] = P(
        "scalarized", "", "evaluate the start design only, solve the paper's scalarised "
        "problem (SLSQP), compute the Pareto front (pymoo NSGA-II), or check the paper's "
        "Tables I-II against its eq. 15 and a beam model (tasks/robot/consistency.py)")
    # design: start point (Table I initial guess) and bounds (eqs. 3, 4, 7)
    L_init: LEN4 = P((0.221, 0.202, 0.221, 0.202), "m",
                   "link lengths L1..L4 of the start design, each in (0, 2] "
                   "(Table I, initial guess)")
    A_init: AREA4 = P((50.27e-4, 12.57e-4, 50.27e-4, 12.57e-4), "m^2",
                    "cross-section areas A1..A4 of the start design, each in (0, 0.05] "
                    "(Table I, initial guess)")
    L_min: float = P(0.05, "m", "lower link-length bound (eq. 4; chosen: two joint housings "
                     "of ~25 mm each per link)", gt=0.0, le=2.0)
    L_max: float = P(0.665, "m", "upper link-length bound (eq. 3; chosen: no link longer than "
                     "the human reach R_human)", gt=0.0, le=2.0)
    A_min: float = P(5.027e-5, "m^2", "minimum cross-section area (eq. 7; chosen: 8 mm solid "
                     "rod, the thinnest whole-mm rod whose bending stress under the sec. 4 "
                     "force |F| = 17.3 N at 0.3 m stays below half the 6061-T6 yield)",
                     gt=0.0, le=0.05)
    A_max: float = P(60.0e-4, "m^2", "maximum cross-section area (manufacturing, chosen: "
                     "87 mm rod, above the Table I start)", gt=0.0, le=0.05)
    # material and components (eq. 6, 20-21)
    wall: float = P(0.0, "m", "link section: 0 = solid round rods (Table I start areas are "
                    "80/40 mm rods), > 0 = round tubes of this wall thickness",
                    ge=0.0, le=0.02)
    E: float = P(69.0e9, "Pa", "Young's modulus of the links (aluminium 6061-T6, chosen)",
                 gt=1e8, le=5e11)
    rho: float = P(2700.0, "kg/m^3", "link density (aluminium 6061-T6, chosen)",
                   gt=10.0, le=20000.0)
    m_motor: MASS4 = P((1.5, 1.5, 0.6, 0.6), "kg", "actuator masses, joints 1..4, each in [0, 50] "
                    "(calibrated: M_T(Table I start) = 11.97 kg, Table II)")
    m_components: float = P(0.4, "kg", "other components: gripper, electronics, bearings "
                            "(calibrated with m_motor)", ge=0.0, le=50.0)
    k_motor: STIFF4 = P((2.0e4, 2.0e4, 2.0e4, 2.0e4), "N m/rad", "actuator torsional stiffness, "
                      "each in (1, 1e9] (harmonic-drive class, chosen: dS of order Table II "
                      "start)")
    # workspace (eq. 13) and wrench (sec. 4)
    q_min_deg: ANGLE4 = P((-90.0, 54.0, 54.0, 54.0), "deg", "lower joint limits, each in "
                          "[-360, 360] (calibrated: R_robot(start) = 599.1 mm, Table II)")
    q_max_deg: ANGLE4 = P((90.0, 150.0, 150.0, 150.0), "deg", "upper joint limits, each in "
                          "[-360, 360] (chosen)")
    n_workspace: int = P(5, "1", "grid points per joint for the workspace scan of f3-f5",
                         ge=2, le=15)
    wrench: float = P(10.0, "N", "each component of the force on H (sec. 4: 10 N)",
                      gt=0.0, le=1e4)
    # normalisation values of the objectives
    R_human: float = P(0.665, "m", "maximum reach of the human arm (eq. 2): shoulder-grip "
                       "length, British men 19-65, 50th percentile (Pheasant, Bodyspace)",
                       gt=0.05, le=3.0)
    M_desired: float = P(3.65, "kg", "desired robot mass (eq. 5): mass of a human arm, 0.050 "
                         "of body mass (Dempster/Winter segment fractions) x 73 kg (ICRP "
                         "reference man)", gt=0.0, le=500.0)
    dS_design: float = P(0.5e-3, "m", "design compliant displacement, each axis (eq. 8, "
                         "unpublished; "
                         "chosen)", gt=0.0, le=1.0)
    t_straight: float = P(1.3e-2, "s", "straight-line reference time (sec. 4: 1.3e-2 s)",
                          gt=0.0, le=100.0)
    HIC_design: float = P(100.0, "1", "design HIC of eq. 16 (sec. 3.5: 'HIC ... must be less "
                        "than 100' at 2 m/s; chosen = that limit)",
                          gt=0.0, le=1e6)
    # trajectory (eqs. 11-14)
    q_ref_deg: ANGLE4 = P((0.0, 90.0, 90.0, 90.0), "deg", "reference posture of the task move, "
                          "inside the joint box (chosen: its middle)")
    dx_task: MOVE3 = P((0.0, 0.2, 0.0), "m", "Cartesian task move of H, each "
                       "component in [-3, 3] (chosen: 0.2 m sideways)")
    w_max: float = P(2.034, "rad/s", "joint velocity limit (eq. 14; calibrated: t_path(start) "
                     "= 0.91 s, Table II)", gt=0.0, le=100.0)
    a_max: float = P(12.0, "rad/s^2", "joint acceleration limit (eq. 14, chosen)",
                     gt=0.0, le=1e4)
    j_max: float = P(150.0, "rad/s^3", "joint jerk limit (eq. 14, chosen)", gt=0.0, le=1e6)
    poly_degree: Literal[3, 5, 7] = P(5, "1", "degree of the rest-to-rest polynomial (eq. 12)")
    # safety (eqs. 15-17, 22)
    m_oper: float = P(4.4, "kg", "impacted operator mass: head effective mass (ISO/TS 15066, "
                      "chosen)", gt=0.0, le=200.0)
    omega_std: float = P(1.266, "rad/s", "standard motor speed, v_ee = omega_std R_robot "
                         "(calibrated: HIC(start) = 7246, Table II)", gt=0.0, le=100.0)
    kcov_model: Literal["bending", "axial"] = P("bending", "", "reading of eq. 22: beam "
                                                "(bending) springs only, or with the axial")
    HIC_max: float = P(100.0, "1", "HIC limit of the safety constraint (sec. 3.5)",
                       gt=0.0, le=1e6)
    v_max: float = P(2.0, "m/s", "end-effector speed limit of the safety constraint "
                     "(sec. 3.5)", gt=0.0, le=100.0)
    kappa_floor: float = P(1e-9, "1", "floor of the normalised det of K^-1 (eq. 10)",
                           gt=0.0, le=1.0)
    eps_abs: float = P(3e-3, "1", "smoothing of |.| in f1, f2", gt=0.0, le=0.1)
    # scalarised problem
    scalarization: Literal["weighted_sum", "min_max"] = P(
        "weighted_sum", "", "sum of w_i f_i/f_i(start), or max of w_i f_i/f_i(start)")
    weights: WEIGHT7 = P((1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0), "1", "objective weights w1..w7, "
                         "each in [0, 1000], not all 0 (paper: unpublished; equal weights "
                         "a priori)")
    solver: Literal["SLSQP", "trust-constr"] = P(
        "SLSQP", "", "scipy gradient-based constrained solver of the scalarised problem")
    n_starts: int = P(1, "1", "solver starts: 1 = the Table I start only (paper); more add "
                      "seeded uniform starts within the bounds, best KKT point kept",
                      ge=1, le=100)
    restarts: int = P(3, "1", "warm restarts of the solver when it stops short of a KKT "
                      "point", ge=0, le=20)
    max_iter: int = P(600, "1", "solver iteration limit over all restarts (paper: < 100 "
                      "iterations; ours creeps along the kinks of the max-type f3-f6)",
                      ge=1, le=10000)
    ftol: float = P(1e-14, "1", "SLSQP tolerance on the scalarised objective (trust-constr: "
                    "xtol, with gtol = sqrt(ftol))", gt=0.0, le=1.0)
    kkt_tol: float = P(1e-3, "1", "relative KKT residual accepted at the optimum",
                       gt=0.0, le=1.0)
    # Pareto front
    seed: int = P(1, "1", "RNG seed of NSGA-II and of the extra starts", ge=0, le=2**31 - 1)
    pop_size: int = P(40, "1", "NSGA-II population", ge=4, le=2000)
    n_gen: int = P(30, "1", "NSGA-II generations", ge=1, le=10000)

    @model_validator(mode="after")
    def _check(self) -> RobotParams:
        if not self.L_min < self.L_max:
            raise ValueError(f"L_min ({self.L_min}) must be below L_max ({self.L_max})")
        if not self.A_min < self.A_max:
            raise ValueError(f"A_min ({self.A_min}) must be below A_max ({self.A_max})")
        if any(lo >= hi for lo, hi in zip(self.q_min_deg, self.q_max_deg, strict=True)):
            raise ValueError("q_min_deg must be below q_max_deg for every joint")
        if any(not lo <= q <= hi for lo, q, hi in
               zip(self.q_min_deg, self.q_ref_deg, self.q_max_deg, strict=True)):
            raise ValueError("q_ref_deg must lie within [q_min_deg, q_max_deg]")
        if self.mode not in ("evaluate", "paper_check") and not (
                all(self.L_min <= v <= self.L_max for v in self.L_init)
                and all(self.A_min <= v <= self.A_max for v in self.A_init)):
            raise ValueError("L_init/A_init must lie within [L_min, L_max]/[A_min, A_max] "
                             "when optimising")
        if sum(self.weights) <= 0.0:
            raise ValueError("weights must not all be zero")
        if not any(self.dx_task):
            raise ValueError("dx_task must be a nonzero move")
        return self

    def x_init(self) -> np.ndarray:
        """Start design x = (L [m], A [m^2])."""
        return np.r_[self.L_init, self.A_init]

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """Box bounds of x (eqs. 3, 4, 7)."""
        return (np.r_[np.full(4, self.L_min), np.full(4, self.A_min)],
                np.r_[np.full(4, self.L_max), np.full(4, self.A_max)])

    def model(self) -> Model:
        """The numeric problem constants."""
        d = np.radians
        return Model(
            E=np.full(4, self.E), rho=np.full(4, self.rho), m_motor=np.array(self.m_motor),
            m_components=self.m_components, k_motor=np.array(self.k_motor),
            q_min=d(np.array(self.q_min_deg)), q_max=d(np.array(self.q_max_deg)),
            n_workspace=self.n_workspace, wrench=np.full(3, self.wrench),
            R_human=self.R_human, M_desired=self.M_desired,
            dS_design=np.full(3, self.dS_design), t_straight=self.t_straight,
            HIC_design=self.HIC_design, q_ref=d(np.array(self.q_ref_deg)),
            dx_task=np.array(self.dx_task), w_max=np.full(4, self.w_max),
            a_max=np.full(4, self.a_max), j_max=np.full(4, self.j_max),
            degree=self.poly_degree, m_oper=self.m_oper, omega_std=self.omega_std,
            HIC_max=self.HIC_max, v_max=self.v_max, kappa_floor=self.kappa_floor,
            eps_abs=self.eps_abs, kcov_model=self.kcov_model, wall=self.wall)
