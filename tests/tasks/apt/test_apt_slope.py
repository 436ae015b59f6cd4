"""apt_trolley: the road-slope component of the tyre contact force (profile_slope_force).

Geometry of the force (exact road normal, direction of travel), no change on the flat road,
the old model kept bit for bit behind the flag, and the energy it carries: on the sine road
the drive now supplies what the dampers dissipate in the vertical motion; the drive-torque
fluctuation of the four-arm shaft against a closed-form estimate of the slope moment.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from tasks.apt import shaft as sh
from tasks.apt.trolley import AptTrolleyParams, build_model, equilibrium

SINE = {"profile": "sine_left", "sideslip_deg": 0.0}
SETTLED = {"t_settle": 12.0, "n_periods": 2}


def _same(a: dict, b: dict) -> bool:
    return a.keys() == b.keys() and all(
        (x == y) or (isinstance(x, float) and math.isnan(x) and math.isnan(y))
        for x, y in zip(a.values(), b.values(), strict=True))


# ---------------------------------------------------------------- geometry of the force

@pytest.mark.parametrize("x_a", [0.0, 0.3])
def test_slope_force_lies_along_the_road_normal(x_a):
    # the contact force (F_slope, Fz) must be normal to the road's tangent along the
    # contact point's path: direction u_c = omega (R - y_w, x_a), rise dz_r/ds found here by
    # finite differences of the road height along that path (independent of the zrd formula)
    p = AptTrolleyParams(**SINE, x_a=x_a)
    m = build_model(p)
    q0, _, _ = equilibrium(m)
    rng = np.random.default_rng(7)
    n = 40
    t = rng.uniform(0.2, 3.0, n)                     # fade-in included: a ramp along the track
    q = q0 + 2e-3 * rng.standard_normal((n, 9))
    qd = 0.1 * rng.standard_normal((n, 9))
    ty = m.tyres(t, q, qd)
    omega = p.v / p.R
    u_c = omega * np.c_[p.R - m.y_w, np.full(2, x_a)]          # (2 wheels, x y)
    speed = np.hypot(u_c[:, 0], u_c[:, 1])
    h = 1e-6
    dzds = (m.road(t + h)[0] - m.road(t - h)[0]) / (2 * h) / speed
    Fs = np.stack([ty["Fx_slope"], ty["Fy_slope"]], axis=-1)    # (n, 2, 2)
    tang = u_c / speed[:, None]
    along = (Fs * tang).sum(-1)
    across = Fs[..., 0] * tang[:, 1] - Fs[..., 1] * tang[:, 0]
    scale = ty["Fz"].max()
    assert np.max(np.abs(across)) < 1e-12 * scale                # in the travel direction
    np.testing.assert_allclose(along + ty["Fz"] * dzds, 0.0, atol=1e-6 * scale)  # normal
    assert np.all(ty["Fx_slope"][:, 1] == 0.0)                   # right track is flat
    assert np.max(np.abs(ty["Fx_slope"][:, 0])) > 0.05 * scale   # slope up to 0.14
    # the drive pays exactly the power the road puts into the vertical tyre force
    np.testing.assert_allclose(sh.slope_power(m, t, q, qd), (ty["Fz"] * ty["zrd"]).sum(-1),
                               rtol=1e-12, atol=1e-9 * scale)
    # the old tyre forces are unchanged: total minus slope part = the flag-off forces
    m0 = build_model(AptTrolleyParams(**SINE, x_a=x_a, profile_slope_force=False))
    ty0 = m0.tyres(t, q, qd)
    assert np.all(ty0["Fx_slope"] == 0.0)
    np.testing.assert_allclose(ty["Fx"] - ty["Fx_slope"], ty0["Fx"], rtol=1e-14, atol=1e-9)
    np.testing.assert_allclose(ty["Fy"] - ty["Fy_slope"], ty0["Fy"], rtol=1e-14, atol=1e-9)


# ---------------------------------------------------------------- flat road, old model

@pytest.mark.parametrize("kw", [{"t_settle": 0.2, "n_periods": 1},
                                {"sideslip_deg": 2.0, "steer_ramp_time": 1.0,
                                 "t_settle": 1.2, "n_periods": 1}])
def test_flat_road_results_do_not_depend_on_the_flag(kw, trolley_sim):
    # on the flat road the slope force is evaluated but zero: results identical bit for bit
    a, b = trolley_sim(**kw)[0], trolley_sim(**kw, profile_slope_force=False)[0]
    assert _same(a.scalars, b.scalars)
    assert a.scalars["trolley_slope_power_mean"] == 0.0
    for k in ("wheel/load", "arm/force", "shaft/torque", "bearings/moment"):
        np.testing.assert_array_equal(a.series[k].values, b.series[k].values)


# Computed with the task-version-2 code (commit ffdfa11, before the slope force existed):
# run(AptTrolleyParams(profile="sine_left", sideslip_deg=0.0, t_settle=3.0, n_periods=2))
VERSION_2 = {
    "Fz_left_amp": 3865.5828614766797,
    "Fz_right_amp": 718.4337571618707,
    "pitch_amp": 1.519389071081793e-06,
    "arm_tangential_force_mean": 1218.5457331560851,
    "bearing_force_max": 3439.5816663386126,
    "shaft_torque_drive_mean": 48723.38398632459,
    "shaft_torque_drive_ptp": 424.86803968957247,
    "shaft_torque_bending_max": 8509.05174952202,
    "shaft_force_max": 615.5995457804252,
    "trolley_resistance_power_mean": 3384.8263307830675,
    "profile_vertical_power_mean": 566.222286527402,
    "energy_residual_rel": 5.159076136219285e-07,
}


def test_flag_off_reproduces_version_2(trolley_sim):
    kw = {**SINE, "t_settle": 3.0, "n_periods": 2}
    old = trolley_sim(**kw, profile_slope_force=False)[0].scalars
    for k, v in VERSION_2.items():
        # another CPU's rounding through the adaptive Radau steps (rtol 1e-8) moves these by
        # up to 2.1e-6 relative (Fz_left_amp, measured between two x86-64 machines of this
        # workplace on 2026-12-14); the nightly baselines pin the exact values per machine
        if "residual" in k:  # an integration error, not a result: it must stay small
            assert abs(old[k]) < 2e-6 and abs(v) < 2e-6, k
            continue
        assert old[k] == pytest.approx(v, rel=5e-5), k
    assert old["trolley_slope_power_mean"] == 0.0
    # and the slope force does change them (the drive fluctuation by far the most)
    new = trolley_sim(**kw)[0].scalars
    assert new["shaft_torque_drive_ptp"] > 100.0 * old["shaft_torque_drive_ptp"]
    assert new["Fz_left_amp"] == pytest.approx(old["Fz_left_amp"], rel=1e-4)


# ---------------------------------------------------------------- energy

@pytest.mark.parametrize("bar", [0.0, 5e7])
def test_drive_supplies_the_vertical_damper_dissipation(bar, trolley_sim):
    # Over a steady period the trolley's energy returns: what the road feeds into the
    # vertical motion (Fz zrd) leaves through the dampers (suspension, tyre, bearings, tie
    # rod, kingpins: measured at the dampers) and the tyres' slip on the chassis' motion
    # relative to its arm. The slope forces make the drive pay the road's share, so
    # drive / 4 = resistance + damper dissipation + relative tyre power.
    s = trolley_sim(**SINE, **SETTLED, **({"bar_stiffness": bar} if bar else {}))[0].scalars
    drive = s["shaft_drive_power_mean"] / sh.N_ARMS
    res, damp, rel = (s["trolley_resistance_power_mean"], s["trolley_damper_power_mean"],
                      s["trolley_tyre_relative_power_mean"])
    assert damp > 0.1 * res                                  # 570 W / 400 W: not small
    # energy conservation of the trolley over a period; what is left is the transient
    # (bearing pitch ringing, 0.1 of its start after 12 s): measured 1.7e-5 and 2.4e-5
    assert damp + rel == pytest.approx(s["profile_vertical_power_mean"], rel=2e-4)
    # and of the facility: measured 1e-5 of the drive power
    assert drive == pytest.approx(res + damp + rel, rel=5e-5)
    # the relative tyre power is the slip dissipation of the chassis' small motions: tiny
    # with independent arms (0.1 W, 3e-5 of the drive), 16 W with the bar rolling the chassis
    assert rel >= 0.0
    if bar == 0.0:
        assert rel < 1e-4 * drive
        assert drive == pytest.approx(res + damp, rel=2e-4)


def test_extra_mean_drive_torque_is_the_vertical_power(trolley_sim):
    # switching the slope force on raises the mean motor torque by 4 P_vert / omega (8.2 kN m)
    new = trolley_sim(**SINE, **SETTLED)[0].scalars
    old = trolley_sim(**SINE, **SETTLED, profile_slope_force=False)[0].scalars
    p = AptTrolleyParams()
    extra = new["shaft_torque_drive_mean"] - old["shaft_torque_drive_mean"]
    expect = sh.N_ARMS * new["profile_vertical_power_mean"] * p.R / p.v
    assert extra == pytest.approx(expect, rel=5e-4)             # measured 6e-5
    assert 7.5e3 < extra < 9.0e3
    # the old model's drive lacks the damper dissipation of the vertical motion
    assert old["shaft_drive_power_mean"] / 4 < old["trolley_resistance_power_mean"] * (1 + 1e-4)
    assert old["trolley_damper_power_mean"] > 500.0


# ---------------------------------------------------------------- drive torque (fig. 14)

def test_drive_torque_fluctuation_is_the_slope_moment(trolley_sim):
    # Closed form: the slope force on the left wheel, -Fz zrd / (omega (R - y_L)), has the
    # moment (R - y_L) times it about the shaft, so one arm's drive moment oscillates by
    # Fz A w / omega (w = 2 pi v / wavelength) at the profile frequency, 75 kN m; the arm
    # force by that over R - y_L. Four arms add with the phases k w Delta of the quarter-turn
    # shift (|sum| = 0.52 for 25.13 wavelengths round the circle).
    res, o = trolley_sim(**SINE, **SETTLED)
    s = res.scalars
    p = AptTrolleyParams(**SINE)
    omega, w = p.v / p.R, 2 * math.pi * p.v / p.wavelength
    a1 = s["Fz_left_mean"] * p.amplitude * w / omega
    M0 = o.shaft.M0[:, 2]
    n = M0.size // SETTLED["n_periods"]
    c1 = np.fft.fft(-M0[:n])[1] / n                   # first harmonic of one arm, one period
    assert 2.0 * abs(c1) == pytest.approx(a1, rel=0.02)
    tang = o.arm_tangential[o.t >= p.t_settle]
    assert 0.5 * np.ptp(tang) == pytest.approx(a1 / (p.R - 0.5 * p.track), rel=0.03)
    phase = w * sh.quarter_turn_time(p)
    S1 = abs(sum(np.exp(1j * k * phase) for k in range(sh.N_ARMS)))
    assert abs(S1 - 0.52) < 0.01
    # the composed motor-torque fluctuation: measured 79.4 kN m peak to peak
    assert s["shaft_torque_drive_ptp"] == pytest.approx(2.0 * S1 * a1, rel=0.03)


@pytest.mark.slow
def test_composition_error_decays_with_the_pitch_mode(trolley_sim):
    # The four-trolley direct check differs from the time-shift composition only by the
    # transient the road fade-in leaves: the chassis pitch on its bearings (9.7 Hz, damping
    # ratio 0.3 %), driven by the slope force 1.1 m below the CG. From 12 to 24 s of
    # settling the difference must fall like that mode's envelope, exp(-sigma 12 s).
    p0 = AptTrolleyParams(**SINE)
    m = build_model(p0)
    q0, u, _ = equilibrium(m)
    zero = np.zeros(9)

    def Q(q, qd):
        return m.generalized_forces(0.0, q, qd, u)[0]

    h = 1e-7
    K, C = np.zeros((9, 9)), np.zeros((9, 9))
    for j in range(9):
        e = np.zeros(9)
        e[j] = h
        K[:, j] = -(Q(q0 + e, zero) - Q(q0 - e, zero)) / (2 * h)
        C[:, j] = -(Q(q0, e) - Q(q0, -e)) / (2 * h)
    Minv = np.diag(1.0 / m.mass)
    A = np.block([[np.zeros((9, 9)), np.eye(9)], [-Minv @ K, -Minv @ C]])
    sigma = -np.max(np.linalg.eigvals(A).real)      # slowest decaying mode
    assert 0.15 < sigma < 0.25

    errs = []
    for ts in (12.0, 24.0):
        kw = {**SINE, "t_settle": ts, "n_periods": 2}
        p = AptTrolleyParams(**kw)
        d = sh.quarter_turn_time(p)
        runs = [trolley_sim(road_shift=k * d, **kw)[1] for k in range(sh.N_ARMS)]

        def loads(k, t, runs=runs):
            y = runs[k].state(t).T
            return sh.arm_loads(m, y[:, :9], y[:, 9:18])

        t = runs[0].shaft.t
        _, M = sh.compose(loads, t, p.t_settle, p.v / p.R)
        errs.append(np.max(np.abs(M - runs[0].shaft.M)))
    ratio = errs[1] / errs[0]
    assert 0.5 * math.exp(-sigma * 12.0) < ratio < 1.5 * math.exp(-sigma * 12.0)
