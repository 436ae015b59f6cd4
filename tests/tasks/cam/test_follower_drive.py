"""cam_follower with the open-loop DC gearmotor drive: the constant-speed default is
unchanged, continuous motion at 176 rpm and stall at 60 rpm, the low speed limit (~100 rpm,
calibrated) by root find, monotone criterion, energy balance, the quasi-static stall limit
in closed form, the flywheel limit, bad input."""

import math

import numpy as np
import pytest

from tasks.cam.follower import (
    CamFollowerParams,
    continuous_motion,
    find_low_limit,
    motion_margin,
    omega_of,
    run,
    run_speed,
)
from tasks.params import ParamError

DC = dict(drive="dc_motor")
UNDAMPED = dict(c_rfs=0.0, c_c=0.0, c_T=0.0, mu_guide=0.0)

# Scalars of run() computed by the code before the DC drive existed (commit 8868109), the
# constant-speed path must reproduce them (they were bit-identical when this was written).
BEFORE = {
    "default_176": ({}, {
        "period": 0.3409090909090909, "camshaft_speed": 18.430676901060117,
        "peak_follower_acc": 62.08230107443964, "max_follower_acc": 44.991937070944196,
        "min_follower_acc": -62.08230107443964, "max_kinematic_acc": 12.648411388400019,
        "min_kinematic_acc": -29.40862396851821, "min_contact_force": 7.723393626052948,
        "max_contact_force": 39.9445889872022, "max_guide_friction": 0.745854416837508,
        "max_pressure_angle": 0.36192222154757964,
        "max_follower_lift": 0.009998297202572087, "contact_lost": False,
        "n_contact_losses": 0, "flight_time": 0.0, "max_gap": 0.0, "max_impact_speed": 0.0,
        "energy_balance_error": -1.1841393094289252e-06}),
    "rigid_120": ({"compliant_camshaft": False, "speed_rpm": 120.0}, {
        "period": 0.5, "camshaft_speed": 12.56637061435917,
        "peak_follower_acc": 30.271863316677795, "max_follower_acc": 22.421726996412847,
        "min_follower_acc": -30.271863316677795, "max_kinematic_acc": 5.878930173674557,
        "min_kinematic_acc": -13.672878447377599, "min_contact_force": 18.893220079918354,
        "max_contact_force": 33.053746126621206, "max_guide_friction": 0.6255762035162089,
        "max_pressure_angle": 0.3619799035105569,
        "max_follower_lift": 0.009997699873453676, "contact_lost": False,
        "n_contact_losses": 0, "flight_time": 0.0, "max_gap": 0.0, "max_impact_speed": 0.0,
        "energy_balance_error": 2.816987987571987e-08}),
}
DRIVE_COLUMNS = {"continuous_motion", "min_shaft_speed_ratio", "max_shaft_speed_ratio",
                 "min_motor_speed_ratio", "motion_margin", "actual_period",
                 "motor_stall_torque", "max_motor_torque", "max_load_torque",
                 "min_load_torque", "stall_time", "stall_cam_angle"}


@pytest.mark.parametrize("case", sorted(BEFORE))
def test_constant_speed_drive_unchanged(case):
    kw, before = BEFORE[case]
    s = run(CamFollowerParams(**kw)).scalars
    assert math.isnan(s["first_loss_time"]) and math.isnan(s["first_loss_cam_angle"])
    assert set(s) == set(before) | {"first_loss_time", "first_loss_cam_angle"}
    for k, v in before.items():
        # rel 5e-5: another CPU's rounding through the adaptive DOP853 steps (rtol 1e-7)
        # moves these peaks and minima: measured 9.2e-6 (min_contact_force, 176 rpm) between
        # two x86-64 machines of this workplace on 2026-12-14 (the nightly baselines pin the
        # exact values per machine); energy_balance_error is a residual: abs
        assert s[k] == pytest.approx(v, rel=5e-5, abs=1e-6 if k == "energy_balance_error"
                                     else 1e-12), k
    assert not DRIVE_COLUMNS & set(s)


def test_continuous_at_176_rpm():
    res = run(CamFollowerParams(**DC))
    s = res.scalars
    assert res.status == "ok" and s["continuous_motion"]
    assert 0.5 < s["min_shaft_speed_ratio"] < 0.95 < s["max_shaft_speed_ratio"] < 1.05
    assert s["motion_margin"] > 0.5
    # the rise slows the shaft, so the mean speed is below the set (no-load) speed
    assert s["period"] < s["actual_period"] < 1.1 * s["period"]
    assert not s["contact_lost"] and s["max_follower_lift"] == pytest.approx(0.010, abs=2e-5)
    # the motor torque is b (Omega_set - omega) <= its stall torque b Omega_set
    assert s["max_motor_torque"] <= s["motor_stall_torque"]
    assert s["min_load_torque"] < 0.0 < s["max_load_torque"]   # rise brakes, return drives
    assert abs(s["energy_balance_error"]) < 1e-5
    assert math.isnan(s["stall_time"]) and math.isnan(s["stall_cam_angle"])
    w = res.series["cam/speed"].values
    assert w.shape[1] == 2 and np.all(w[:, 0] > 0.0)


def test_stall_at_60_rpm():
    p = CamFollowerParams(speed_rpm=60.0, **DC)
    res = run(p)
    s = res.scalars
    assert res.status == "ok" and not s["continuous_motion"]
    assert s["motion_margin"] < 0.0 and math.isnan(s["actual_period"])
    # it stalls on the rise (between its start pi - psi and the nose at pi), where the
    # load torque exceeds the torque the motor can give at zero speed
    psi = p.cam().rise_angle
    assert math.pi - psi < s["stall_cam_angle"] < math.pi
    assert s["max_load_torque"] > s["motor_stall_torque"]
    assert s["max_follower_lift"] < p.lift
    assert s["stall_time"] > 0.0 and s["min_shaft_speed_ratio"] < 1e-2
    # a stall long before the planned end (3 revolutions) is reported the same way
    s3 = run(CamFollowerParams(speed_rpm=60.0, n_revs=3, **DC)).scalars
    assert not s3["continuous_motion"] and s3["stall_time"] == pytest.approx(s["stall_time"])
    assert s3["motion_margin"] < s["motion_margin"] < 0.0


def test_low_limit_near_100_rpm_by_root_find():
    """Paper sec. 6.2: the actuator cannot keep the cam turning below ~100 rpm (the motor
    gain b is calibrated to it, so this checks calibration and search together)."""
    p = CamFollowerParams(find_low_limit=True, low_lo_rpm=60.0, low_hi_rpm=140.0,
                          low_xtol_rpm=0.2, **DC)
    low, n_sim, note = find_low_limit(p)
    assert "brentq" in note and n_sim >= 5
    assert 97.0 < low < 103.0
    below, above = run_speed(p, low - 1.0, True), run_speed(p, low + 1.0, True)
    assert not continuous_motion(below) and motion_margin(below, low - 1.0) < 0.0
    assert continuous_motion(above) and motion_margin(above, low + 1.0) > 0.0


def test_criterion_monotone_in_speed():
    p = CamFollowerParams(**DC)
    speeds = (70.0, 95.0, 105.0, 130.0, 176.0)
    g = [motion_margin(run_speed(p, r, True), r) for r in speeds]
    assert np.all(np.diff(g) > 0.0)
    assert g[0] < 0.0 and g[1] < 0.0 and g[2] > 0.0


@pytest.mark.parametrize("compliant", [True, False])
def test_energy_balance_motor_driven(compliant):
    """Motor work = stored energy change + dissipation (+ switch losses), undamped and
    damped, with contact loss at 260 rpm."""
    for kw, rpm in ((UNDAMPED, 120.0), ({}, 120.0), ({}, 260.0)):
        p = CamFollowerParams(compliant_camshaft=compliant, **DC, **kw)
        sim = run_speed(p, rpm, True)
        assert continuous_motion(sim)
        assert abs(sim.energy_error / sim.energy_scale) < 1e-5
        if rpm > 200.0:
            assert sim.loss_times and sim.impact_times


def test_shaft_work_from_samples():
    """Rigid shaft: the sampled net torque work (T_m - P s') omega equals the change of
    the shaft kinetic energy (trapezoid rule on a 50 kHz grid)."""
    p = CamFollowerParams(compliant_camshaft=False, sample_rate=50000.0, **DC)
    sim = run_speed(p, 120.0, True)
    net = (sim.motor_torque - sim.contact_force * sim.s1) * sim.omega
    work = float(np.sum(0.5 * (net[1:] + net[:-1]) * np.diff(sim.t)))
    J = p.motor_inertia + p.J_c
    dke = 0.5 * J * (sim.omega[-1] ** 2 - sim.omega[0] ** 2)
    peak = 0.5 * J * omega_of(120.0) ** 2 * (1 - sim.omega.min() ** 2 / omega_of(120.0) ** 2)
    assert work == pytest.approx(dke, abs=1e-4 * peak)


def _static_stall_rpm(p: CamFollowerParams) -> float:
    """Quasi-static limit: the set speed whose stall torque b Omega equals the largest
    static load torque (F0 + m g + k_s s) s' of the rise (no friction), in rpm."""
    th = np.linspace(0.0, 2.0 * math.pi, 200001)
    s, s1, _ = p.cam().lift_array(th)
    T = (p.spring_preload + p.mass * p.gravity + p.k_s * s) * s1
    return float(T.max() / p.motor_gain * 60.0 / (2.0 * math.pi))


QS = dict(compliant_camshaft=False, J_c=5e-5, motor_inertia=5e-5, motor_gain=0.1,
          mu_guide=0.0, **DC)


def test_quasi_static_stall_limit_closed_form():
    """Negligible inertia: motion is continuous just above b Omega = max static load torque
    and stalls just below it (closed form, 2 % either side)."""
    p = CamFollowerParams(**QS)
    w = _static_stall_rpm(p)
    assert 40.0 < w < 80.0
    assert not continuous_motion(run_speed(p, 0.98 * w, True))
    assert continuous_motion(run_speed(p, 1.02 * w, True))


@pytest.mark.slow
def test_quasi_static_limit_by_root_find():
    p = CamFollowerParams(find_low_limit=True, low_lo_rpm=20.0, low_hi_rpm=80.0,
                          low_xtol_rpm=0.05, **QS)
    low, _, _ = find_low_limit(p)
    assert low == pytest.approx(_static_stall_rpm(p), rel=3e-3)


def test_flywheel_limit_equals_constant_speed():
    """A huge motor inertia holds the speed: the DC drive reproduces the constant-speed
    rigid-shaft results."""
    kw = dict(compliant_camshaft=False, speed_rpm=150.0)
    ref = run(CamFollowerParams(**kw)).scalars
    s = run(CamFollowerParams(motor_inertia=50.0, **DC, **kw)).scalars
    assert s["continuous_motion"] and s["min_shaft_speed_ratio"] > 0.999
    for k in ("peak_follower_acc", "min_contact_force", "max_contact_force"):
        assert s[k] == pytest.approx(ref[k], rel=5e-3), k


def test_bad_drive_input_named():
    with pytest.raises(ParamError, match="drive"):
        CamFollowerParams.from_mapping({"drive": "stepper"})
    with pytest.raises(ParamError, match="motor_gain"):
        CamFollowerParams.from_mapping({"motor_gain": -1.0})
    with pytest.raises(ParamError, match="find_low_limit"):
        CamFollowerParams.from_mapping({"find_low_limit": True})
    with pytest.raises(ParamError, match="low_lo_rpm"):
        CamFollowerParams.from_mapping({"low_lo_rpm": 150.0, "low_hi_rpm": 100.0})
