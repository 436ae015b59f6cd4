"""Fig. 2 model (5 dof with gap): it reduces to the fig. 7 2-dof model when the gap is
closed and the extra elements are rigid; every run closes its energy balance; its
equivalent parameters are what the definitions say."""

import math

import numpy as np
import pytest

from tasks.cam.contact_run import Integration
from tasks.cam.five_dof import (
    FIVE_DOF_NOMINAL,
    FiveDofSystem,
    equivalents,
    physics5_of,
    simulate5,
)
from tasks.cam.follower_model import FollowerPhysics, simulate
from tasks.cam.profiles import CircularArcCam

CAM = CircularArcCam(0.040, 0.010, 0.015, 0.100, 0.010)


def _rigid(k: float) -> dict[str, float]:
    """Fig. 2 values with the gap closed and seat, stem and ground of stiffness k (damping
    ratio ~0.1 of their own modes so their ringing dies out), contact k_r = 1e7, c_r = 200."""
    v = dict(FIVE_DOF_NOMINAL)
    v.update(gap=0.0, k_sf=k, k_f=k, k_g=k, k_r=1.0e7, c_r=200.0,
             c_sf=0.2 * math.sqrt(k * v["m_s"]), c_f=0.2 * math.sqrt(k * v["m_r"]),
             c_g=0.2 * math.sqrt(k * v["m_c"]))
    return v


def _two_dof(v: dict[str, float]) -> FollowerPhysics:
    return FollowerPhysics(
        mass=v["m_s"] + v["m_f"] + v["m_r"], k_s=v["k_s"], preload=v["spring_preload"],
        c_rfs=v["c_s"], k_c=v["k_r"], c_c=v["c_r"], mu_guide=v["mu_guide"], v_reg=1e-3,
        gravity=9.81, k_T=v["k_T"], c_T=v["c_T"], J_c=v["J_c"], compliant_shaft=True, cam=CAM)


def _window(rpm: float) -> tuple[float, float, float]:
    Om = rpm * 2.0 * math.pi / 60.0
    th0 = math.pi - CAM.rise_angle - 0.05
    return Om, th0, (0.05 + 0.6 * CAM.rise_angle) / Om   # dwell end, first flank, nose


def test_limit_gap_closed_rigid_elements_is_the_two_dof_model():
    """g_f = 0, k_sf = k_f = k_g = k -> inf: y_f and the contact force of (F2-6)-(F2-9)
    tend to those of eq. 17 with m = m_s + m_f + m_r, c_rfs = c_s, k_c = k_r, c_c = c_r,
    the difference falling like 1/k (static deflections and internal ringing ~ F/k)."""
    Om, th0, T = _window(150.0)
    ref = simulate(_two_dof(_rigid(1e8)), Om, T, theta0=th0,
                   how=Integration(sample_rate=20000.0, rtol=1e-9))
    errs = []
    for k in (1e8, 1e9):
        run = simulate5(physics5_of(_rigid(k), CAM), Om, T, theta0=th0,
                        how=Integration(sample_rate=20000.0, rtol=1e-9))
        n = min(run.t.size, ref.t.size)
        errs.append((np.abs(run.y[:n] - ref.y[:n]).max(),
                     np.abs(run.contact_force[:n] - ref.contact_force[:n]).max()))
    (dy1, dp1), (dy2, dp2) = errs
    assert dy2 < 2e-7 and dy2 < 0.2 * dy1            # lift 10 mm: relative 2e-5
    assert dp2 < 0.3 * dp1 and dp2 < 0.05 * ref.contact_force.max()


@pytest.mark.parametrize("rpm", [176.0, 260.0])
def test_energy_balance_with_contact_loss_and_pin_gap(rpm):
    """Kinetic + elastic + gravity energy change + dissipation = motor work (the integrated
    states), with contact losses and impacts at 260 rpm."""
    v = dict(FIVE_DOF_NOMINAL)
    Om, th0, _ = _window(rpm)
    run = simulate5(physics5_of(v, CAM), Om, (2.0 * CAM.rise_angle + 0.3) / Om, theta0=th0,
                    how=Integration(sample_rate=10000.0, rtol=1e-9))
    assert run.status == "ok"
    assert abs(run.energy_error) < 1e-6 * run.energy_scale
    if rpm > 250.0:
        assert run.loss_times and run.impact_times


def test_static_start_is_an_equilibrium():
    ph = physics5_of(FIVE_DOF_NOMINAL, CAM)
    sy = FiveDofSystem(ph, 10.0)
    z = sy.static_start(0.5)
    d = sy.rhs(0.05, z, True)
    assert max(abs(d[k]) for k in (1, 3, 5, 7)) < 1e-6     # m/s^2
    assert z[4] - z[2] > 0.5 * ph.gap                      # pin closed in compression


def test_equivalents_follow_their_definitions():
    ph = physics5_of(FIVE_DOF_NOMINAL, CAM)
    eq = equivalents(ph)
    assert eq["k_c_series"] == pytest.approx(1.0 / (1 / ph.k_f + 1 / ph.k_r + 1 / ph.k_g))
    m = ph.m_s + ph.m_f + ph.m_r
    assert eq["contact_mode_hz"] == pytest.approx(
        math.sqrt((ph.k_s + eq["k_c_modal"]) / m) / (2 * math.pi))
    # the cam mass on its ground spring lowers the contact mode below the series value
    assert eq["k_c_modal"] < eq["k_c_series"]
    # cam mass -> 0 and ground rigid: the modal value tends to the stem-contact series
    v = dict(FIVE_DOF_NOMINAL, k_g=1e12, m_c=1e-3)
    eq0 = equivalents(physics5_of(v, CAM))
    k_sr = 1.0 / (1 / ph.k_f + 1 / ph.k_r)
    assert eq0["k_c_modal"] == pytest.approx(k_sr, rel=0.05)


def test_nominal_values_are_the_task_defaults():
    """The fig. 2 truth of cam_identify uses the cam_follower five_dof_gap defaults."""
    from tasks.cam.follower import CamFollowerParams

    p = CamFollowerParams()
    alias = {"c_s": "c_rfs", "gap": "pin_gap"}
    for k, v in FIVE_DOF_NOMINAL.items():
        assert getattr(p, alias.get(k, k)) == v, k


def test_five_dof_rejects_dc_drive_and_rigid_shaft():
    from pydantic import ValidationError

    from tasks.cam.follower import CamFollowerParams

    with pytest.raises(ValidationError, match="five_dof_gap"):
        CamFollowerParams(model="five_dof_gap", drive="dc_motor")
    with pytest.raises(ValidationError, match="compliant_camshaft"):
        CamFollowerParams(model="five_dof_gap", compliant_camshaft=False)
