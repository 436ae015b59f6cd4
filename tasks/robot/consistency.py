"""Checks of the paper's Tables I-II against its own equations (eq. 15 HIC, beam stiffness).

The paper's printed values are collected here (SI units) for two uses only: the consistency
checks below (which take the paper's numbers as their inputs by design) and the guard test
that no target or bound of our optimisation equals a Table I/II optimum value.

Eq. 15, HIC = 2 (2/pi)^(3/2) (K_cov/M_oper)^(3/4) (M_T/(M_T + M_oper))^(7/4) v^(5/2), gives
the HIC of the optimum from the HIC of the start as a product of three factors,
  HIC_opt / HIC_start = (K'/K)^(3/4) * [M'(M + Mo) / (M (M' + Mo))]^(7/4) * (v'/v)^(5/2),
with K the cover stiffness of eq. 22 (last link), M the total mass and v the end-effector
speed. The paper publishes neither M_oper nor the speed law, so the check reports the ratio
for our readings and its infimum over every reading: the mass factor decreases with Mo
(M' < M) towards (M'/M)^(7/4); the speed factor is 1 if the standard speed is the same for
both designs and (R'/R)^(5/2) if it comes from the same motor speeds (v = omega R); K_cov is
the bending stiffness 3EI/L^3 of geometrically similar sections (I ~ A^2: solid rods, as the
Table I start areas are those of 80 and 40 mm rods) or the axial E A/L.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from tasks.robot.hic import k_cover
from tasks.robot.kinematics import second_moment

# Table I (m, m^2) and Table II (m, kg, m, m, m, s, 1), as printed
TABLE_I_START = {"L": (0.221, 0.202, 0.221, 0.202),
                 "A": (50.27e-4, 12.57e-4, 50.27e-4, 12.57e-4)}
TABLE_I_OPT = {"L": (0.500, 0.100, 0.220, 0.227), "A": (0.71e-4, 0.24e-4, 0.14e-4, 8.42e-4)}
TABLE_II_START = {"reach": 0.5991, "mass": 11.97, "dS_x": 0.189e-3, "dS_y": 0.398e-3,
                  "dS_z": 0.190e-3, "t_path": 0.91, "hic": 7246.0}
TABLE_II_OPT = {"reach": 0.7392, "mass": 5.48, "dS_x": 0.093e-3, "dS_y": 0.368e-3,
                "dS_z": 0.094e-3, "t_path": 0.40, "hic": 12.67}


def paper_optimum_values() -> tuple[float, ...]:
    """Every number of the paper's optimum (Table I optimum row, Table II optimum column)."""
    return (*TABLE_I_OPT["L"], *TABLE_I_OPT["A"], *TABLE_II_OPT.values())


@dataclass(frozen=True)
class HicScaling:
    """Factors of eq. 15 between two designs and the resulting HIC of the second (1)."""

    k_factor: float     # (K'/K)^(3/4)
    m_factor: float     # [M'(M+Mo)/(M(M'+Mo))]^(7/4)
    v_factor: float     # (v'/v)^(5/2)
    hic: float          # HIC_start * product of the factors


def eq15_scaled(hic_start: float, k_ratio: float, m_start: float, m_opt: float,
                m_oper: float, v_ratio: float) -> HicScaling:
    """HIC of a second design from the first by eq. 15 (k_ratio = K'/K, v_ratio = v'/v).

    m_oper = inf gives the limit of a very heavy operator, (M'/M)^(7/4).
    """
    if not (hic_start > 0 and k_ratio > 0 and m_start > 0 and m_opt > 0 and m_oper > 0
            and v_ratio > 0):
        raise ValueError("eq15_scaled: every argument must be positive")
    g = m_opt / m_start if np.isinf(m_oper) else \
        m_opt * (m_start + m_oper) / (m_start * (m_opt + m_oper))
    kf, mf, vf = k_ratio**0.75, g**1.75, v_ratio**2.5
    return HicScaling(kf, mf, vf, hic_start * kf * mf * vf)


def paper_k_ratio(kcov_model: str, E: float = 69e9, wall: float = 0.0) -> float:
    """K_cov(Table I optimum) / K_cov(Table I start) of eq. 22 (E cancels for one material)."""
    k1 = k_cover(TABLE_I_START["L"][3], TABLE_I_START["A"][3], E, kcov_model, wall)[0]
    k2 = k_cover(TABLE_I_OPT["L"][3], TABLE_I_OPT["A"][3], E, kcov_model, wall)[0]
    return k2 / k1


def paper_hic_scaled(m_oper: float, kcov_model: str = "bending",
                     speed_law: str = "motor_speed") -> HicScaling:
    """Eq. 15 HIC of the paper's optimum scaled from its own start (HIC 7246, Table II).

    Reach and mass are the paper's own Table II values; K_cov from the Table I last link.
    speed_law: "motor_speed" (v = omega R, same motor speeds) or "fixed" (same v).
    """
    if speed_law not in ("motor_speed", "fixed"):
        raise ValueError(f"speed_law = {speed_law!r}; allowed 'motor_speed', 'fixed'")
    v_ratio = TABLE_II_OPT["reach"] / TABLE_II_START["reach"] \
        if speed_law == "motor_speed" else 1.0
    return eq15_scaled(TABLE_II_START["hic"], paper_k_ratio(kcov_model),
                       TABLE_II_START["mass"], TABLE_II_OPT["mass"], m_oper, v_ratio)


def paper_hic_scaled_min() -> HicScaling:
    """Infimum over the unpublished readings of eq. 15 (M_oper, speed law, K_cov reading)."""
    cands = [paper_hic_scaled(np.inf, km, sl)
             for km in ("bending", "axial") for sl in ("motor_speed", "fixed")]
    return min(cands, key=lambda h: h.hic)


def cantilever_deflection(F: float, L: np.ndarray, A: np.ndarray, E: float,
                          wall: float = 0.0) -> np.ndarray:
    """Tip deflection F L^3 / (3 E I) (m) of each link alone, clamped, under a tip force F (N).

    In the series spring model (eqs. 18-21) the other springs only add compliance, and link
    i's bending spring 3EI/L_i alone moves H by F r^2 L_i/(3EI) for a force component F
    along z_i x (H - o_i), r = |z_i x (H - o_i)|: in every posture with r >= L_i (e.g. the
    links after i not folded back) H moves at least this much.
    """
    I, _ = second_moment(np.asarray(A, dtype=float), wall)
    return F * np.asarray(L, dtype=float) ** 3 / (3.0 * E * I)
