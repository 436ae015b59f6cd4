"""cam_follower: energy balance, rigid-contact limit, tolerance convergence, contact loss,
onset speed, steady state, config and bad input."""

import math
from pathlib import Path

import numpy as np
import pytest

from tasks.cam.contact_run import Integration
from tasks.cam.follower import (
    CamFollowerParams,
    contact_margin,
    find_onset,
    omega_of,
    run,
    run_speed,
)
from tasks.cam.follower_model import simulate
from tasks.params import ParamError

ROOT = Path(__file__).resolve().parents[3]
UNDAMPED = dict(c_rfs=0.0, c_c=0.0, c_T=0.0, mu_guide=0.0)


def lift_event(p: CamFollowerParams, rpm: float, **kw):
    """Simulate only the rise and return (plus margins) at rpm."""
    return run_speed(p, rpm, active_only=True) if not kw else simulate(
        p.physics(), omega_of(rpm), (2 * p.cam().rise_angle + 1.1) / omega_of(rpm),
        theta0=math.pi - p.cam().rise_angle - 0.1,
        how=Integration(sample_rate=p.sample_rate, **kw))


@pytest.mark.parametrize("compliant", [True, False])
def test_energy_balance_without_damping(compliant):
    p = CamFollowerParams(compliant_camshaft=compliant, **UNDAMPED)
    sim = lift_event(p, 120.0)
    assert sim.status == "ok" and not sim.loss_times
    assert abs(sim.energy_error / sim.energy_scale) < 1e-5


def test_energy_balance_with_jumps_and_damping():
    # undamped contact (no switch losses) through repeated loss and re-contact
    p = CamFollowerParams(**UNDAMPED)
    sim = lift_event(p, 260.0)
    assert len(sim.loss_times) >= 1 and len(sim.impact_times) >= 1
    assert abs(sim.energy_error / sim.energy_scale) < 1e-5
    # damped, with friction: motor work = energy change + dissipation + switch losses
    sim = lift_event(CamFollowerParams(), 260.0)
    assert len(sim.loss_times) >= 1
    assert abs(sim.energy_error / sim.energy_scale) < 1e-5


def test_stiff_contact_follows_profile():
    """k_c -> inf: the follower motion tends to the cam lift like 1/k_c."""
    gaps, vel = [], []
    for k_c in (1e6, 1e7, 1e8):
        p = CamFollowerParams(k_c=k_c, c_c=2 * 0.05 * math.sqrt(k_c * 0.383),
                              compliant_camshaft=False, sample_rate=50000.0)
        sim = lift_event(p, 120.0)
        assert not sim.loss_times
        gaps.append(np.abs(sim.y - sim.s).max())
        vel.append(np.abs(sim.v - sim.s1 * omega_of(120.0)).max())
        # static deflection under the largest force bounds the gap
        assert gaps[-1] < 1.5 * sim.contact_force.max() / k_c
    assert gaps[1] / gaps[0] == pytest.approx(0.1, rel=0.3)
    assert gaps[2] / gaps[1] == pytest.approx(0.1, rel=0.3)
    assert gaps[2] < 1e-6 and vel[2] < vel[0] / 5


def test_rigid_contact_force_limit():
    """Mean contact force over the lift equals the rigid-follower force balance."""
    p = CamFollowerParams(k_c=1e8, c_c=2 * 0.05 * math.sqrt(1e8 * 0.383),
                          compliant_camshaft=False, mu_guide=0.0)
    Om = omega_of(150.0)
    sim = lift_event(p, 150.0)
    rigid = (p.mass * sim.s2 * Om ** 2 + p.spring_preload + p.k_s * sim.s
             + p.c_rfs * sim.s1 * Om + p.mass * p.gravity)
    assert sim.contact_force.mean() == pytest.approx(rigid.mean(), rel=2e-3)


def test_converges_as_tolerance_tightens():
    """Sample-wise errors against an rtol = 1e-10 run fall as rtol tightens."""
    p = CamFollowerParams()
    ref = lift_event(p, 190.0, rtol=1e-10)
    err_a, err_y = [], []
    for rtol in (1e-5, 1e-7, 1e-9):
        sim = lift_event(p, 190.0, rtol=rtol)
        assert sim.t.size == ref.t.size
        err_a.append(np.abs(sim.a - ref.a).max())
        err_y.append(np.abs(sim.y - ref.y).max())
    assert err_a[1] < err_a[0] / 10 and err_a[2] < err_a[1] / 5
    assert err_y[1] < err_y[0] / 10 and err_y[2] < err_y[1] / 5
    assert err_a[2] < 1e-5 * np.abs(ref.a).max()


def test_contact_loss_and_recontact_are_events():
    p = CamFollowerParams()
    sim = lift_event(p, 250.0)
    assert sim.loss_times and sim.impact_times
    assert sim.in_contact[-1]                                 # the follower comes back
    fl = ~sim.in_contact
    assert np.all(sim.contact_force[fl] == 0.0)
    assert np.all(sim.y[fl] - sim.s[fl] > -1e-6)              # in flight: gap open
    assert np.all(sim.contact_force[~fl] >= -1e-3)            # in contact: compressive
    low = lift_event(p, 150.0)
    assert not low.loss_times and low.contact_force.min() > 5.0


def test_onset_near_200_rpm_by_root_find():
    """Paper sec. 6.2: continuous contact ~100-200 rpm, jump above ~200 rpm."""
    p = CamFollowerParams(onset_lo_rpm=150.0)
    onset, n_sim, note = find_onset(p)
    assert "brentq" in note and n_sim >= 4
    assert 195.0 < onset < 215.0
    assert contact_margin(run_speed(p, onset - 3.0, True), onset - 3.0, p.k_c) > 0.0
    assert contact_margin(run_speed(p, onset + 3.0, True), onset + 3.0, p.k_c) < 0.0


def test_run_outputs_at_176_rpm():
    res = run(CamFollowerParams())
    s = res.scalars
    assert res.status == "ok"
    assert s["period"] == pytest.approx(0.34, abs=0.002)      # paper: 0.34 s per rev
    assert not s["contact_lost"] and s["min_contact_force"] > 0
    assert s["max_follower_lift"] == pytest.approx(0.010, abs=2e-5)
    assert abs(s["energy_balance_error"]) < 1e-5
    assert res.series["follower/acceleration"].values.shape[1] == 2
    for name, unit in res.units.items():
        assert name == name.lower() and unit is not None


def test_one_revolution_is_steady():
    a = run(CamFollowerParams(speed_rpm=240.0, n_revs=1)).scalars
    b = run(CamFollowerParams(speed_rpm=240.0, n_revs=2)).scalars
    for k in ("peak_follower_acc", "max_contact_force", "max_gap"):
        assert b[k] == pytest.approx(a[k], rel=0.02), k


def test_bad_input_named():
    with pytest.raises(ParamError, match="speed_rpm"):
        CamFollowerParams.from_mapping({"speed_rpm": -5.0})
    with pytest.raises(ParamError, match="flank_radius"):
        CamFollowerParams.from_mapping({"flank_radius": 0.02})
    with pytest.raises(ParamError, match="onset_lo_rpm"):
        CamFollowerParams.from_mapping({"onset_lo_rpm": 300.0, "onset_hi_rpm": 200.0})
