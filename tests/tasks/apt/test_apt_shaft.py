"""apt_trolley: central-shaft torques of the four-trolley facility (paper fig. 14).

Balances (mean drive power = resistance power of four trolleys; instantaneous chassis
equations), closed forms (flat road; tracks with a whole number of wavelengths, where the
four arms' phases select harmonics), and the time-shift composition against four trolleys
simulated directly on a shifted road.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from tasks.apt import shaft as sh
from tasks.apt import static as st
from tasks.apt.trolley import AptTrolleyParams, build_model

SINE = {"profile": "sine_left", "sideslip_deg": 0.0}
SHORT = {"t_settle": 3.0, "n_periods": 2}
# the road-slope force drives the chassis pitch on its bearings (9.7 Hz, damping ratio 0.3 %,
# decay rate 0.19 /s): the road fade-in leaves it ringing, so balances need 6 s of settling
SETTLED = {"t_settle": 6.0, "n_periods": 2}


def _harmonics(x: np.ndarray, n_periods: int) -> dict[int, complex]:
    """Complex Fourier coefficients per profile harmonic n (window = n_periods periods)."""
    c = np.fft.fft(x) / x.size
    k = np.fft.fftfreq(x.size, 1.0 / x.size)              # cycles per window
    return {int(round(kk / n_periods)): cc for kk, cc in zip(k, c, strict=True)
            if round(kk) % n_periods == 0}


# ---------------------------------------------------------------- geometry helpers

def test_frame_rotation_round_trip_and_arm_directions():
    rng = np.random.default_rng(3)
    a = rng.standard_normal((50, 3))
    th = rng.uniform(-7, 7, 50)
    np.testing.assert_allclose(sh.ground_to_arm(sh.arm_to_ground(a, th), th), a, atol=1e-14)
    # arm at theta = 0 lies on ground +X: forward (x) is +Y (anticlockwise), y points to -X
    np.testing.assert_allclose(sh.arm_to_ground(np.eye(3), np.zeros(3)),
                               [[0, 1, 0], [-1, 0, 0], [0, 0, 1]], atol=1e-15)


def test_arm_moment_matches_the_bearing_moments_about_the_cg():
    # moment at the shaft = moment about the CG + (CG - P) x F, with the model's own
    # bearing moments (independent formulas in trolley._outputs)
    p = AptTrolleyParams()
    m = build_model(p)
    rng = np.random.default_rng(4)
    q, qd = 1e-4 * rng.standard_normal((20, 9)), 1e-3 * rng.standard_normal((20, 9))
    h = 0.7
    F, M = sh.arm_loads(m, q, qd, h_ref=h)
    Fbx, Fby = m.bearing_forces(q, qd)
    r = m.r_b
    Mx = -(Fby * r[:, 2]).sum(-1)
    My = (Fbx * r[:, 2]).sum(-1)
    Mz = (Fby * r[:, 0] - Fbx * r[:, 1]).sum(-1)
    np.testing.assert_allclose(F[:, :2], -np.c_[Fbx.sum(-1), Fby.sum(-1)], rtol=1e-13)
    assert np.all(F[:, 2] == 0.0)                      # rails carry no vertical force
    lever = np.array([0.0, -p.R, -h])                  # CG - P
    np.testing.assert_allclose(M, -np.c_[Mx, My, Mz] + np.cross(lever, F), rtol=1e-12,
                               atol=1e-9)


# ---------------------------------------------------------------- flat road

@pytest.mark.parametrize("alpha", [0.0, 3.0])
def test_flat_road_bending_cancels_and_drive_is_constant(alpha, trolley_sim):
    res, _ = trolley_sim(sideslip_deg=alpha, t_settle=0.2, n_periods=1)
    s, p = res.scalars, AptTrolleyParams(sideslip_deg=alpha)
    drive = s["shaft_torque_drive_mean"]
    assert drive > 0.0                                    # the motor drives
    for k in ("bending_x_mean", "bending_x_ptp", "bending_y_mean", "bending_y_ptp",
              "bending_max", "drive_ptp"):
        assert abs(s[f"shaft_torque_{k}"]) < 1e-12 * drive, k
    assert s["shaft_force_max"] < 1e-12 * abs(s["arm_axial_force_static"])
    # four equal shares of R x tangential force + bearing yaw moment (the model's scalars)
    share = p.R * s["arm_tangential_force_static"] + s["bearing_moment_yaw_static"]
    assert drive == pytest.approx(4.0 * share, rel=1e-12)
    assert s["shaft_power_balance_residual_rel"] < 1e-12


def test_flat_unsteered_drive_torque_is_eqs_4_and_5(trolley_sim):
    # no sideslip: the motor torque is rolling + air resistance of four trolleys times R / v
    v = 10 / 3.6
    res, _ = trolley_sim(sideslip_deg=0.0, t_settle=0.2, n_periods=1)
    ps = st.run(st.AptStaticParams(v=v, alpha_deg=0.0)).scalars
    p = AptTrolleyParams()
    # (to 1e-5: the unsprung centrifugal roll makes the two wheels' small slips unequal)
    assert res.scalars["shaft_torque_drive_mean"] == pytest.approx(
        4.0 * (ps["p_roll"] + ps["p_air"]) * p.R / v, rel=1e-5)


# ---------------------------------------------------------------- sine road balances

@pytest.mark.parametrize("kw", [SINE, {**SINE, "bar_stiffness": 5e7},
                                {"profile": "sine_left", "sideslip_deg": 3.0}])
def test_mean_drive_power_equals_road_power_of_four_trolleys(kw, trolley_sim):
    res, o = trolley_sim(**kw, **SETTLED)
    s = res.scalars
    p = AptTrolleyParams(**kw)
    omega = p.v / p.R
    assert s["shaft_drive_power_mean"] == pytest.approx(s["shaft_torque_drive_mean"] * omega,
                                                        rel=1e-14)
    # independent road side: tyre forces, aligning moments, drag and the road-slope forces
    # at contact points moving with the arm, per trolley (measured 3e-5 after 6 s)
    p_road = s["trolley_resistance_power_mean"] + s["trolley_slope_power_mean"]
    assert s["shaft_drive_power_mean"] == pytest.approx(4.0 * p_road, rel=2e-4)
    assert s["shaft_power_balance_residual_rel"] < 2e-4
    # the slope forces carry the power the sine road feeds into the vertical motion
    assert s["profile_vertical_power_mean"] > 0.0
    assert s["trolley_slope_power_mean"] == pytest.approx(s["profile_vertical_power_mean"],
                                                          rel=1e-12)


def test_balance_closes_as_the_transient_decays(trolley_sim):
    r = [trolley_sim(**SINE, t_settle=ts, n_periods=2)[0].scalars for ts in (3.0, 12.0)]
    assert r[1]["shaft_power_balance_residual_rel"] < 3e-5     # measured 9e-6
    assert r[1]["shaft_power_balance_residual_rel"] < 0.1 * r[0][
        "shaft_power_balance_residual_rel"]
    assert r[1]["shaft_periodicity_error"] < 0.1 * r[0]["shaft_periodicity_error"]


def test_instantaneous_drive_moment_identity(trolley_sim):
    # R sum(Fbx) + M_bz = (P_res + P_slope) / omega + R (m x'' - 2 m omega y') + I_zz psi'',
    # every sample
    kw = {"profile": "sine_left", "sideslip_deg": 3.0, "bar_stiffness": 5e7}
    p = AptTrolleyParams(**kw, **SHORT)
    _, o = trolley_sim(**kw, **SHORT)
    m = build_model(p)
    u, ud = o.u, np.zeros_like(o.u)
    err = sh.drive_moment_identity(m, o.t, o.q, o.qd, u, ud)
    scale = np.abs(o.shaft.M0[:, 2]).max()
    assert np.max(np.abs(err)) < 1e-9 * scale


# ---------------------------------------------------------------- four-arm composition

def test_composition_equals_four_trolleys_on_shifted_roads(trolley_sim):
    # direct: one simulation per arm, trolley k on the road advanced by k * quarter turn
    kw = {**SINE, "t_settle": 12.0, "n_periods": 2}
    p = AptTrolleyParams(**kw)
    res, o = trolley_sim(**kw)
    d = sh.quarter_turn_time(p)
    runs = [o] + [trolley_sim(road_shift=k * d, **kw)[1] for k in (1, 2, 3)]
    m = build_model(p)

    def loads(k, t):
        y = runs[k].state(t).T
        return sh.arm_loads(m, y[:, :9], y[:, 9:18])

    t = o.shaft.t
    _, M = sh.compose(loads, t, p.t_settle, p.v / p.R)
    Ms = o.shaft.M
    bend_ptp = np.ptp(Ms[:, 0])
    assert bend_ptp > 5e3                                     # a real oscillation
    # what is left is the bearing pitch ringing after the road fade-in (decay rate 0.19 /s,
    # test_apt_slope checks that decay): measured 9e-4 and 2.4e-4
    assert np.max(np.abs(M[:, :2] - Ms[:, :2])) < 2e-3 * bend_ptp
    assert np.max(np.abs(M[:, 2] - Ms[:, 2])) < 1e-3 * np.ptp(Ms[:, 2])
    # the shift direction matters: trolleys behind instead of ahead do not agree
    _, Mb = sh.compose(lambda k, tt: loads(k, tt - 2 * k * d), t, p.t_settle, p.v / p.R)
    assert np.max(np.abs(Mb[:, :2] - Ms[:, :2])) > 0.1 * bend_ptp


def test_closed_track_in_phase_arms_cancel_bending(trolley_sim):
    # 24 wavelengths round the circle: all four trolleys see the same road at once; the
    # bending of four identical in-phase arms cancels, the drive is four single shares
    R = 10.0
    kw = {**SINE, "t_settle": 6.0, "n_periods": 2, "wavelength": 2 * math.pi * R / 24}
    res, o = trolley_sim(**kw)
    s, M0, drive = res.scalars, o.shaft.M0, o.shaft.drive
    single_bend = np.hypot(M0[:, 0], M0[:, 1]).max()
    assert s["track_wavelengths"] == pytest.approx(24.0, rel=1e-14)
    # to round-off, except where a shifted time k * 6 T wraps to the period's far end
    bend = np.hypot(*res.series["shaft/torque"].values[:, :2].T)
    assert np.median(bend) < 1e-9 * single_bend
    assert s["shaft_torque_bending_max"] <= 2.0 * s["shaft_periodicity_error"]
    # the composition reads one steady period: compare there, within the periodicity error
    n = drive.size // 2
    assert np.ptp(M0[:n, 2]) > 500.0
    err = np.max(np.abs(drive[:n] + 4.0 * M0[:n, 2]))
    assert err <= 4.0 * s["shaft_periodicity_error"] + 1e-9 * abs(drive.mean())


def test_closed_track_25_wavelengths_selects_harmonics(trolley_sim):
    # N = 25: arm k sees the profile k quarter periods later (25/4 periods ahead), so the
    # drive torque keeps only harmonics 4j of the single-arm drive moment, and the bending
    # in the arm-0 frame, w = i M_t - M_r, only harmonics n = 3 mod 4 (in the ground frame
    # they turn at n Omega + omega: n = -1 gives |Omega - omega|)
    R, n_per = 10.0, 2
    kw = {**SINE, "t_settle": 6.0, "n_periods": n_per, "wavelength": 2 * math.pi * R / 25}
    res, o = trolley_sim(**kw)
    tr = res.series["shaft/torque_rotating"].values
    M0 = o.shaft.M0
    drive = _harmonics(tr[:, 2], n_per)
    w = _harmonics(1j * tr[:, 0] - tr[:, 1], n_per)
    single_d = _harmonics(-M0[:, 2], n_per)
    single_w = _harmonics(1j * M0[:, 0] - M0[:, 1], n_per)
    ref_d, ref_w = abs(single_d[1]), abs(single_w[-1])
    assert ref_d > 100.0 and ref_w > 1000.0
    for n in (1, 2, 3, 5):
        assert abs(drive[n]) < 1e-3 * ref_d, n
    assert drive[0].real == pytest.approx(4 * single_d[0].real, rel=1e-4)   # 1 vs 2 periods
    for n in (0, 1, 2, -2, -3, 4):
        assert abs(w[n]) < 1e-3 * ref_w, n
    assert abs(w[-1]) == pytest.approx(4 * ref_w, rel=1e-3)
    # the single arm's higher harmonics are tiny (near-linear response): the drive torque is
    # constant within the transient left in the steady period, the bending magnitude too
    s = res.scalars
    assert s["shaft_torque_drive_ptp"] < 2.0 * s["shaft_periodicity_error"] + 1e-6 * ref_d
    assert np.ptp(M0[:, 2]) > 500.0
    mag = np.hypot(tr[:, 0], tr[:, 1])
    # within the transient left in the window (the bearing pitch ringing, see SETTLED)
    assert np.ptp(mag) < 1e-3 * mag.mean() + 4.0 * s["shaft_periodicity_error"]


def test_shaft_series_and_units(trolley_sim):
    res, _ = trolley_sim(**SINE, **SHORT)
    ser = res.series["shaft/torque"]
    assert ser.unit == "N m" and ser.labels == ("bending_X", "bending_Y", "drive")
    assert ser.x[0] == pytest.approx(SHORT["t_settle"]) and ser.axis == "t"
    T = AptTrolleyParams(**SINE).wavelength / AptTrolleyParams().v
    assert ser.x[-1] + (ser.x[1] - ser.x[0]) == pytest.approx(3.0 + 2 * T, rel=1e-12)
    assert res.series["shaft/force"].unit == "N"
    for k in ("shaft_torque_drive_mean", "shaft_torque_bending_x_ptp"):
        assert res.units[k] == "N m"
    assert res.units["shaft_drive_power_mean"] == "W"
    # bending magnitude is frame-independent: ground and rotating series agree
    g, r = ser.values, res.series["shaft/torque_rotating"].values
    np.testing.assert_allclose(np.hypot(g[:, 0], g[:, 1]), np.hypot(r[:, 0], r[:, 1]),
                               rtol=1e-12, atol=1e-9)
