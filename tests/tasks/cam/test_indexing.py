"""cam_indexing: energy balance, backlash events, stiff limit, tolerance convergence."""

import math
from pathlib import Path

import numpy as np
import pytest

from tasks.cam.indexing import CamIndexingParams, run
from tasks.cam.indexing_model import post, simulate_indexing
from tasks.params import ParamError

ROOT = Path(__file__).resolve().parents[3]
FAST = dict(motor_speed_rpm=3000.0, n_cycles=1)   # one 2.48 s index cycle


def sim_of(**kw):
    p = CamIndexingParams(**{**FAST, **kw})
    ph = p.physics()
    T = 2 * math.pi / (ph.tau * ph.omega_sync)
    return ph, simulate_indexing(ph, p.n_cycles * T, p.sample_rate, p.rtol)


@pytest.mark.parametrize("motor", ["induction", "ideal_speed"])
def test_energy_balance_without_damping(motor):
    ph, r = sim_of(c1=0.0, c2=0.0, T_friction=0.0, motor=motor, g2_deg=0.1)
    assert r.status == "ok" and len(r.impacts) > 2
    assert abs(r.energy_error / r.energy_scale) < 1e-6


def test_energy_balance_with_damping():
    ph, r = sim_of()
    assert abs(r.energy_error / r.energy_scale) < 1e-6


def test_backlash_modes_are_events_not_step_accidents():
    ph, r = sim_of()
    d = post(ph, r)
    m1 = r.modes[0]
    half = 0.5 * ph.g1
    assert np.all(np.abs(d["x1"][m1 == 0]) <= half + 1e-9)       # free inside the gap
    assert np.all(m1[np.abs(d["x1"]) > half + 1e-9] != 0)         # in contact outside
    assert np.all(d["M1"][m1 == 0] == 0.0)
    assert any(w == 1 for _, w, _ in r.impacts)                   # flanks change sides
    _, r0 = sim_of(g1_deg=0.0)
    assert r0.impacts == []                                       # no backlash, no impacts


def test_stiff_members_follow_the_law():
    """k1, k2 -> inf (ideal motor, no backlash): phi -> beta(alpha), at least like 1/k."""
    errs = []
    for f in (1.0, 16.0):
        ph, r = sim_of(k1=6.5e5 * f, k2=3.5e7 * f, c1=2000.0 * 4, c2=70000.0 * 4,
                       g1_deg=0.0, motor="ideal_speed", T_friction=0.0)
        d = post(ph, r)
        errs.append(np.abs(r.z[4] - d["beta"]).max())
    # quasi-static deflection ~ 1/k, residual ringing falls faster still
    assert errs[1] < 1.5 * errs[0] / 16
    assert errs[1] < 1e-3 * math.pi / 4                   # < 0.1 % of the 45 deg index


def test_converges_as_tolerance_tightens():
    vals = [run(CamIndexingParams(**FAST, rtol=rt)).scalars["peak_platform_acc"]
            for rt in (1e-6, 1e-8, 1e-10)]
    assert abs(vals[1] - vals[2]) < abs(vals[0] - vals[2]) + 1e-12
    assert abs(vals[1] - vals[2]) < 1e-3 * vals[2]


def test_run_outputs_and_speed_trend():
    slow = run(CamIndexingParams(motor_speed_rpm=1500.0))
    fast = run(CamIndexingParams(**FAST))
    assert slow.status == fast.status == "ok"
    s, f = slow.scalars, fast.scalars
    assert s["cycle_time"] == pytest.approx(2 * math.pi * 124 / (1500 * 2 * math.pi / 60))
    # kinematic peak beta'' w^2 = 4 pi^2/(4+pi) * (pi/4)/(2 pi/3)^2 * w_cam^2
    w = 1500 * 2 * math.pi / 60 / 124
    assert s["peak_kinematic_acc"] == pytest.approx(
        4 * math.pi ** 2 / (4 + math.pi) * (math.pi / 4) / (2 * math.pi / 3) ** 2 * w ** 2,
        rel=1e-3)
    assert s["peak_platform_acc"] >= 0.9 * s["peak_kinematic_acc"]
    assert f["peak_platform_acc"] > 2 * s["peak_platform_acc"]
    assert s["backlash_impacts"] >= 1
    assert s["min_motor_speed"] < 1500 * 2 * math.pi / 60 < s["max_motor_speed"]


def test_bad_input_named():
    with pytest.raises(ParamError, match="g1_deg"):
        CamIndexingParams.from_mapping({"g1_deg": -1.0})
    with pytest.raises(ParamError, match="slip_break_rpm"):
        CamIndexingParams.from_mapping({"slip_break_rpm": 2000.0})
