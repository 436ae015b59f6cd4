"""apt_trolley: tyre model, equilibrium, balances, cross-check with apt_static, road cases."""

from __future__ import annotations

from functools import cache
from pathlib import Path

import numpy as np
import pytest
import yaml

from tasks.apt import static as st
from tasks.apt.fiala import fiala_forces, fiala_scalar
from tasks.apt.trolley import AptTrolleyParams, build_model, equilibrium, run
from tasks.params import ParamError
from tasks.registry import get
from tests.confread import task_overrides

ROOT = Path(__file__).resolve().parents[3]
SHORT = {"t_settle": 3.0, "n_periods": 2}         # shorter window for the sine-road tests


@cache
def _run(**kw):
    r = run(AptTrolleyParams(**kw))
    assert r.status == "ok", r.message
    return r


def _flat(**kw):
    return _run(t_settle=0.2, n_periods=1, **kw).scalars


def test_registry_and_yaml_defaults():
    assert get("apt_trolley").params is AptTrolleyParams
    conf = task_overrides("apt_trolley")  # only what differs from the code's defaults
    d = AptTrolleyParams()
    assert set(conf) <= set(AptTrolleyParams.model_fields)
    for k, v in conf.items():
        assert v != getattr(d, k), k


def test_study_cases_validate():
    base = task_overrides("apt_trolley")
    for name, cls in (("apt_trolley_paper", AptTrolleyParams),
                      ("apt_static_paper", st.AptStaticParams)):
        study = yaml.safe_load((ROOT / f"conf/study/{name}.yaml").read_text())
        task_base = base if cls is AptTrolleyParams else task_overrides("apt_static")
        labels = set()
        for c in study["cases"]:
            c = dict(c)
            labels.add(c.pop("label"))
            cls.from_mapping({**task_base, **study.get("params", {}), **c})
        assert {row["case"] for row in study["paper"]} <= labels


# ---------------------------------------------------------------- tyre model

def test_fiala_scalar_equals_vector_and_limits():
    rng = np.random.default_rng(1)
    Fz = rng.uniform(0, 9e4, 200)
    al = rng.uniform(-0.5, 0.5, 200)
    ka = rng.uniform(0, 0.3, 200)
    fx, fy, mz = fiala_forces(Fz, al, ka, 4e5 * Fz / 6e4, 7.5e5 * Fz / 6e4, 0.9, 0.75, 0.12)
    for i in range(200):
        s = fiala_scalar(Fz[i], al[i], ka[i], 4e5 * Fz[i] / 6e4, 7.5e5 * Fz[i] / 6e4, 0.9,
                         0.75, 0.12)
        np.testing.assert_allclose(s, (fx[i], fy[i], mz[i]), rtol=1e-13, atol=1e-9)
    # friction circle is never exceeded; sliding -> |Fy| = mu Fz, Mz = 0
    mu = 0.9 - 0.15 * np.minimum(np.hypot(ka, np.tan(al)), 1)
    assert np.all(np.hypot(fx, fy) <= mu * Fz * (1 + 1e-12))
    _, fy_s, mz_s = fiala_forces(np.array([6e4]), np.array([0.6]), 0.0, 4e5, 7.5e5, 0.9, 0.75,
                                 0.12)
    assert fy_s[0] == pytest.approx((0.9 - 0.15 * np.tan(0.6)) * 6e4) and mz_s[0] == 0.0


def test_fiala_small_slip_slopes():
    C, a, h = 4e5, 0.12, 1e-7
    fx, fy, mz = fiala_forces(np.array([6e4]), np.array([h]), 0.0, C, 7.5e5, 0.9, 0.75, a)
    assert fy[0] / h == pytest.approx(C, rel=1e-5)            # cornering stiffness
    assert mz[0] / fy[0] == pytest.approx(a / 3, rel=1e-5)     # pneumatic trail a/3
    fx, _, _ = fiala_forces(np.array([6e4]), np.array([0.0]), 1e-6, C, 7.5e5, 0.9, 0.75, a)
    assert fx[0] / 1e-6 == pytest.approx(7.5e5, rel=1e-9)     # slip stiffness
    # combined slip: a braking force lowers the side force at the same slip angle
    for al, drop in ((0.05, 0.0), (0.2, 0.1)):
        _, fy0, _ = fiala_forces(np.array([6e4]), np.array([al]), 0.0, C, 7.5e5, 0.9, 0.75, a)
        _, fy1, _ = fiala_forces(np.array([6e4]), np.array([al]), 0.05, C, 7.5e5, 0.9, 0.75, a)
        assert fy1[0] < (1.0 - drop) * fy0[0]


def test_fast_rhs_equals_vectorised_rhs():
    p = AptTrolleyParams(profile="sine_left", sideslip_deg=2.0, s=0.01, bar_stiffness=1e6)
    m = build_model(p)
    q, u, _ = equilibrium(m)
    m.u_start, m.u_end, m.t_ramp = 0.0, u, 2.0          # covers the tie-rod ramp too
    rng = np.random.default_rng(2)
    for _ in range(20):
        y = np.concatenate([q + 2e-3 * rng.standard_normal(9), 0.2 * rng.standard_normal(9),
                            [0.0]])
        t = rng.uniform(0, 4)
        a, b = m.rhs(t, y), m.rhs_fast(t, y)
        np.testing.assert_allclose(b, a, rtol=1e-11, atol=1e-9 * np.abs(a).max())


# ---------------------------------------------------------------- static equilibrium

def test_static_loads():
    s = _flat(sideslip_deg=0.0, v=0.2, R=100.0)
    assert s["Fz_sum_static"] == pytest.approx(120e3, rel=1e-12)
    assert s["Fz_left_static"] == pytest.approx(60e3, rel=1e-5)
    assert s["Fz_right_static"] == pytest.approx(60e3, rel=1e-5)
    for a in (3.0, 6.0):                       # tyres carry all the weight, bearings none
        assert _flat(sideslip_deg=a)["Fz_sum_static"] == pytest.approx(120e3, rel=1e-12)


def test_matches_static_model_at_small_sideslip():
    v = 10 / 3.6
    for a in (0.0, 0.25):
        s = _flat(sideslip_deg=a)
        ps = st.run(st.AptStaticParams(v=v, alpha_deg=a)).scalars
        assert s["arm_axial_force_static"] == pytest.approx(ps["arm_axial_force"], rel=5e-3)
        assert s["trolley_power_static"] == pytest.approx(ps["p_tot"], rel=2e-3)
    s0 = _flat(sideslip_deg=0.0)
    ps0 = st.run(st.AptStaticParams(v=v, alpha_deg=0.0)).scalars
    assert s0["trolley_power_static"] == pytest.approx(ps0["p_roll"] + ps0["p_air"], rel=1e-9)
    # at 3 deg the Fiala side force is below the linear eq. 2 (saturation), but close
    s3 = _flat(sideslip_deg=3.0)
    ps3 = st.run(st.AptStaticParams(v=v, alpha_deg=3.0)).scalars
    assert 0.8 < s3["arm_axial_force_static"] / ps3["arm_axial_force"] < 1.0


def test_steering_balance_and_round_trip():
    s = _flat(sideslip_deg=3.0)
    p = AptTrolleyParams()
    # tie rod carries the aligning moments plus the mechanical-trail moment of the side forces
    lat = s["Fy_left_static"] + s["Fy_right_static"]
    assert s["tie_rod_force_static"] * p.r_s == pytest.approx(
        s["aligning_moment_static"] + p.t_m * lat, rel=2e-3)
    # the tie-rod travel found for 3 deg, imposed, gives 3 deg back
    back = _flat(steer_mode="tie_rod", tie_rod_disp=s["tie_rod_travel_static"])
    assert back["sideslip_static_deg"] == pytest.approx(3.0, abs=1e-7)
    # fig. 13: steer angle vs tie-rod travel is monotone, slope ~ 1/r_s minus compliance
    us = [0.0025, 0.005, 0.01, 0.02, 0.03]
    d = [_flat(steer_mode="tie_rod", tie_rod_disp=u)["steer_angle_deg"] for u in us]
    assert np.all(np.diff(d) > 0)
    slope = np.deg2rad(d[0]) / us[0]
    assert 0.9 / p.r_s < slope < 1.0 / p.r_s


def test_tie_rod_force_grows_with_sideslip():
    f = [_flat(sideslip_deg=a)["tie_rod_force_static"] for a in (0.5, 1.0, 2.0, 4.0, 6.0)]
    assert np.all(np.diff(f) > 0)


def test_bearing_stiffness_and_misfit():
    # without misfit the arm force does not depend on the bearing stiffness (balance);
    # with a 0.2 mm rail misfit a too stiff bearing set loads itself (fig. 12)
    arm = [_flat(K_b=k)["arm_axial_force_static"] for k in (1e6, 1e8, 1e9)]
    np.testing.assert_allclose(arm, arm[0], rtol=1e-9)
    fmax = [_flat(K_b=k, rail_misalignment=2e-4)["bearing_force_max_static"]
            for k in (1e7, 1e8, 1e9)]
    assert np.all(np.diff(fmax) > 0) and fmax[-1] > 4 * fmax[0]


def test_flat_road_is_stationary():
    r = _run(t_settle=1.0, n_periods=2)
    s = r.scalars
    assert s["Fz_left_amp"] < 1e-6 and s["Fz_right_amp"] < 1e-6
    assert s["tie_rod_force_amp"] < 1e-6 and s["arm_axial_force_amp"] < 1e-6
    assert np.isnan(s["Fz_amp_ratio_right_left"])      # no oscillation, no ratio
    assert r.series["wheel/load"].values.shape[1] == 2


# ---------------------------------------------------------------- sine road (figs. 15-17)

def test_independent_arms_decouple_and_stiff_bar_couples():
    ind = _run(profile="sine_left", sideslip_deg=0.0, **SHORT).scalars
    bar = _run(profile="sine_left", sideslip_deg=0.0, bar_stiffness=5e7, **SHORT).scalars
    assert ind["Fz_left_amp"] > 0.04 * 60e3             # non-negligible (fig. 15)
    assert ind["z_left_amp"] == pytest.approx(0.05, rel=0.1)  # wheel follows the road
    assert ind["Fz_amp_ratio_right_left"] < 0.3          # fig. 16
    assert bar["Fz_amp_ratio_right_left"] > 0.6          # fig. 17
    assert bar["Fz_right_amp"] > 5 * ind["Fz_right_amp"]
    for s in (ind, bar):
        assert s["force_balance_residual"] < 1e-6
        assert s["energy_residual_rel"] < 5 * AptTrolleyParams().rtol
        assert s["Fz_left_mean"] == pytest.approx(60e3, rel=0.01)


def test_convergence_with_tolerance():
    amps, eres = [], []
    for rt in (1e-5, 1e-7, 1e-9):
        s = _run(profile="sine_left", sideslip_deg=0.0, rtol=rt, **SHORT).scalars
        amps.append(s["Fz_left_amp"])
        eres.append(s["energy_residual_rel"])
    assert abs(amps[1] - amps[2]) < abs(amps[0] - amps[2])
    assert abs(amps[1] - amps[2]) / amps[2] < 1e-5
    assert eres[0] > eres[1] > eres[2] and eres[2] < 1e-8


def test_wheel_lift_off_is_handled():
    s = _run(profile="sine_left", sideslip_deg=0.0, amplitude=0.15, bar_stiffness=5e7,
             v=15 / 3.6, t_settle=2.0, n_periods=2).scalars
    assert s["wheel_lift_off"] is True and s["Fz_left_min"] == 0.0
    assert s["energy_residual_rel"] < 1e-4


def test_bad_input_messages():
    with pytest.raises(ParamError, match="h_b_low"):
        AptTrolleyParams.from_mapping({"h_b_low": 0.5, "h_b_high": 0.4})
    with pytest.raises(ParamError, match="t_settle"):
        AptTrolleyParams.from_mapping({"v": 0.2, "n_periods": 50})
    with pytest.raises(ParamError, match="v = 0.0"):
        AptTrolleyParams.from_mapping({"v": 0.0})
    with pytest.raises(ParamError, match="profile"):
        AptTrolleyParams.from_mapping({"profile": "bumpy"})


def test_output_names_do_not_clash_with_params():
    r = _flat()
    assert not set(r) & set(AptTrolleyParams.model_fields)
    rs = st.run(st.AptStaticParams()).scalars
    assert not set(rs) & set(st.AptStaticParams.model_fields)


def test_study_numbers_are_yaml_numbers():
    # PyYAML reads 5.0e7 as a string; every value of our studies must be a real number
    for f in sorted((ROOT / "conf/study").glob("apt_*.yaml")):
        study = yaml.safe_load(f.read_text())
        rows = [*(study.get("cases") or []), study.get("params") or {}]
        rows += [{k: v for k, v in (study.get("grid") or {}).items()}]
        for row in rows:
            for k, v in row.items():
                vals = v if isinstance(v, list) else (list(v.values()) if isinstance(v, dict)
                                                      else [v])
                for x in vals:
                    if isinstance(x, str) and k != "label":
                        assert x in ("flat", "sine_left", "sideslip", "tie_rod"), (f.name, k, x)


def test_decoupling_improves_with_speed_above_heave_mode():
    # independent arms decouple by the chassis' inertia: the 0.52 Hz heave mode is passed
    # at about 4.7 km/h on the 2.5 m wavelength; above it the ratio falls with speed
    r = [_run(profile="sine_left", sideslip_deg=0.0, v=kmh / 3.6, **SHORT).scalars[
        "Fz_amp_ratio_right_left"] for kmh in (7.0, 10.0, 15.0)]
    assert r[0] > r[1] > r[2]
    assert r[2] < 0.15


def _linear_response(p: AptTrolleyParams, omega: float) -> tuple[float, float]:
    """Steady-state left/right tyre-load amplitudes of the model linearised at equilibrium,
    solved in the frequency domain (-w^2 M + i w C + K) X = (B_k + i w B_c) A."""
    m = build_model(p)
    q0, u, _ = equilibrium(m)
    zero = np.zeros(9)

    def Q(q, qd, zr, zrd):
        m.road = lambda t: (np.array([zr, 0.0]), np.array([zrd, 0.0]))  # frozen road input
        return m.generalized_forces(0.0, q, qd, u)[0]

    h = 1e-7
    K = np.zeros((9, 9))
    C = np.zeros((9, 9))
    for j in range(9):
        e = np.zeros(9)
        e[j] = h
        K[:, j] = -(Q(q0 + e, zero, 0, 0) - Q(q0 - e, zero, 0, 0)) / (2 * h)
        C[:, j] = -(Q(q0, e, 0, 0) - Q(q0, -e, 0, 0)) / (2 * h)
    Bk = (Q(q0, zero, h, 0) - Q(q0, zero, -h, 0)) / (2 * h)
    Bc = (Q(q0, zero, 0, h) - Q(q0, zero, 0, -h)) / (2 * h)
    A = p.amplitude
    X = np.linalg.solve(-omega**2 * np.diag(m.mass) + 1j * omega * C + K,
                        (Bk + 1j * omega * Bc) * A)
    Fl = (p.k_t + 1j * omega * p.c_t) * (A - X[6])
    Fr = (p.k_t + 1j * omega * p.c_t) * (-X[7])
    return abs(Fl), abs(Fr)


@pytest.mark.parametrize("bar", [0.0, 5e7])
def test_sine_response_matches_linear_frequency_response(bar):
    # 50 mm keeps the tyres in contact: the time-domain steady state must agree with the
    # frequency-domain solution of the linearised model (independent numerical route)
    kw = {"profile": "sine_left", "sideslip_deg": 0.0, "bar_stiffness": bar,
          "t_settle": 15.0, "n_periods": 2, "sample_dt": 0.001}
    p = AptTrolleyParams(**kw)
    s = _run(**kw).scalars
    fl, fr = _linear_response(p, 2 * np.pi * p.v / p.wavelength)
    assert s["Fz_left_amp"] == pytest.approx(fl, rel=1e-4)
    assert s["Fz_right_amp"] == pytest.approx(fr, rel=2e-4)


def test_steer_ramp_settles_into_the_static_equilibrium():
    # fig. 11 as a time history: start unsteered, ramp the tie rod over 1 s, settle
    r = _run(sideslip_deg=3.0, steer_ramp_time=1.0, t_settle=4.0, n_periods=1)
    s, ref = r.scalars, _flat(sideslip_deg=3.0)
    f = r.series["steering/tie_rod_force"].values
    assert abs(f[0]) < 1e-6 * ref["tie_rod_force_static"]
    assert s["tie_rod_force_mean"] == pytest.approx(ref["tie_rod_force_static"], rel=1e-5)
    assert s["settle_error_rotation"] < 1e-8 and s["settle_error_translation"] < 1e-8
    assert s["energy_residual_rel"] < 5 * AptTrolleyParams().rtol
    assert s["force_balance_residual"] < 1e-6
    with pytest.raises(ParamError, match="steer_ramp_time"):
        AptTrolleyParams.from_mapping({"steer_ramp_time": 5.0, "t_settle": 2.0})


def test_no_decoupling_near_the_heave_mode():
    # at 3 km/h the left-track input (0.33 Hz) is below the 0.52 Hz heave mode: the chassis
    # follows, the tyre-load sum stays near the weight, so the right wheel sees the same order
    s = _run(profile="sine_left", sideslip_deg=0.0, v=3 / 3.6, t_settle=6.0,
             n_periods=2).scalars
    assert s["Fz_amp_ratio_right_left"] > 1.0


def test_deterministic():
    p = AptTrolleyParams(profile="sine_left", sideslip_deg=1.0, t_settle=0.5, n_periods=1)
    a, b = run(p), run(p)
    assert a.scalars == b.scalars or all(
        (x == y) or (np.isnan(x) and np.isnan(y)) for x, y in
        zip(a.scalars.values(), b.scalars.values(), strict=True))
    np.testing.assert_array_equal(a.series["wheel/load"].values, b.series["wheel/load"].values)
