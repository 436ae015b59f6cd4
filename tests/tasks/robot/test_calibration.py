"""The calibrated values of conf/task/robot_design.yaml reproduce Table II's initial column."""

from pathlib import Path

import numpy as np
import pytest
from scipy.optimize import brentq

from tasks.params import ParamError
from tasks.robot.objectives import evaluate
from tasks.robot.params import RobotParams
from tasks.robot.reach import max_reach

CONF = Path(__file__).resolve().parents[3] / "conf" / "task" / "robot_design.yaml"
P0 = RobotParams()
E0 = evaluate(P0.x_init(), P0.model(), grad=False)


def test_joint_stop_calibrated_to_reach() -> None:
    """Bisection of the joint 2-4 lower stop for R_robot(start) = 599.1 mm gives ~54 deg."""
    L = P0.x_init()[:4]

    def r(phi: float) -> float:
        lo = np.radians([-90.0, phi, phi, phi])
        return max_reach(L, lo, np.radians(P0.q_max_deg))[0] - 0.5991

    phi = brentq(r, 40.0, 70.0, xtol=1e-6)
    assert phi == pytest.approx(53.94, abs=0.01)
    assert P0.q_min_deg[1:] == (54.0, 54.0, 54.0)
    assert E0.info["reach"] == pytest.approx(0.5991, rel=1e-3)


def test_mass_time_hic_calibrated() -> None:
    assert E0.info["mass"] == pytest.approx(11.97, abs=0.005)
    assert E0.info["t_path"] == pytest.approx(0.91, rel=1e-3)
    assert E0.info["hic"] == pytest.approx(7246.0, rel=1e-3)
    # t_path is velocity limited at the start, so w_max scales it exactly
    assert E0.info["t_path_limit"] == 0.0
    e = evaluate(P0.x_init(), P0.model_copy(update={"w_max": 1.05 * P0.w_max}).model(),
                 grad=False)
    assert e.info["t_path"] == pytest.approx(E0.info["t_path"] / 1.05, rel=1e-12)
    # HIC ~ v^2.5 and v = omega_std R: re-deriving omega_std from the target is a fixed point
    omega = P0.omega_std * (7246.0 / E0.info["hic"]) ** 0.4
    assert omega == pytest.approx(P0.omega_std, rel=1e-3)


def test_displacements_of_table_ii_order() -> None:
    paper = {"dS_x": 0.189e-3, "dS_y": 0.398e-3, "dS_z": 0.190e-3}
    for k, v in paper.items():
        assert 0.5 < E0.info[k] / v < 2.0, k


def test_bad_input_messages() -> None:
    with pytest.raises(ParamError, match="L_init"):
        RobotParams.from_mapping({"L_init": [0.2, -0.1, 0.2, 0.2]})
    with pytest.raises(ParamError, match="L_min"):
        RobotParams.from_mapping({"L_min": 0.7})
    with pytest.raises(ParamError, match="q_ref_deg"):
        RobotParams.from_mapping({"q_ref_deg": [0.0, 10.0, 90.0, 90.0]})
    with pytest.raises(ParamError, match="weights"):
        RobotParams.from_mapping({"weights": [0, 0, 0, 0, 0, 0, 0]})
    with pytest.raises(ParamError, match="omega_std"):
        RobotParams.from_mapping({"omega_std": -1.0})
    with pytest.raises(ParamError, match="L_init/A_init"):
        RobotParams.from_mapping({"L_init": [0.04, 0.2, 0.2, 0.2]})
    # evaluating a design outside the bounds is allowed
    RobotParams.from_mapping({"mode": "evaluate", "L_init": [0.04, 0.2, 0.2, 0.2]})
