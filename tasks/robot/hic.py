"""Head Injury Criterion of a blunt impact (paper eqs. 15-16, 22).

Eq. 15 (single rigid link at uniform speed v hitting a head through a compliant cover):
HIC = 2 (2/pi)^(3/2) (K_cov/M_oper)^(3/4) (M_T/(M_T + M_oper))^(7/4) v^(5/2),
with K_cov in N/m, masses in kg, v in m/s (HIC in the usual s^(-3/2)-free crash-test units).
Eq. 22: K_cov = max of the diagonal of the last link's lumped *beam* stiffness matrix
without the actuator. In the lumped model (fig. 3, eq. 21) the beam springs are the bending
ones; in the link frame the beam matrix is diag(3EI/L^3, 3EI/L^3) for the two transverse
directions (cantilever tip stiffness), I = A^2/(4 pi) for the solid round section, so
K_cov = 3 E I / L^3 ("bending", default; tubes via the wall field). The alternative
reading that also counts the axial spring E A / L (which then always dominates) is kept as "axial".
"""

from __future__ import annotations

import numpy as np

from tasks.robot.kinematics import second_moment

C_HIC = 2.0 * (2.0 / np.pi) ** 1.5


def k_cover(L4: float, A4: float, E4: float, model: str = "bending", wall: float = 0.0
            ) -> tuple[float, float, float]:
    """K_cov (N/m) of eq. 22 and its derivatives dK/dL4 (N/m^2), dK/dA4 (N/m^3).

    ``wall`` (m): 0 for a solid last link, else its tube wall (kinematics.second_moment).
    """
    k_ax = E4 * A4 / L4
    I, dI = second_moment(np.array([A4]), wall)
    k_b = float(3.0 * E4 * I[0] / L4**3)
    if model == "axial" and k_ax >= k_b:
        return k_ax, -k_ax / L4, k_ax / A4
    return k_b, -3.0 * k_b / L4, float(k_b * dI[0] / I[0])


def hic(k_cov: float, m_robot: float, m_oper: float, v: float) -> float:
    """HIC of eq. 15 (dimensionless crash-test units) for SI inputs."""
    return float(C_HIC * (k_cov / m_oper) ** 0.75
                 * (m_robot / (m_robot + m_oper)) ** 1.75 * v**2.5)


def hic_log_partials(m_robot: float, m_oper: float) -> tuple[float, float, float]:
    """d ln HIC / d ln K_cov, d ln HIC / d M_T (1/kg), d ln HIC / d ln v."""
    return 0.75, 1.75 * m_oper / (m_robot * (m_robot + m_oper)), 2.5
