"""apt_static: closed forms (eqs. 1-15), Cardano vs numerical root, limits, paper statements."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from scipy.optimize import brentq

from tasks.apt import static as st
from tasks.params import ParamError
from tasks.registry import get
from tests.confread import task_overrides

ROOT = Path(__file__).resolve().parents[3]
DEF = st.AptStaticParams()
G = st.G


def _case(**kw) -> dict:
    return st.run(st.AptStaticParams(**kw)).scalars


def _cubic(p: st.AptStaticParams, alpha: float) -> tuple[float, float, float]:
    A, B = st.cubic_coefficients(p.n_trolleys * p.W_tot, p.f0, p.K, p.n_trolleys, p.C_alpha,
                                 alpha, p.rho, p.S, p.C_x, p.C_s, p.s)
    return float(A), float(B), p.eta_t * p.P_mot


def test_registry_and_yaml_defaults():
    assert get("apt_static").params is st.AptStaticParams
    conf = task_overrides("apt_static")  # only what differs from the code's defaults
    assert set(conf) <= set(st.AptStaticParams.model_fields)
    for k, v in conf.items():
        assert v != getattr(DEF, k), k


def test_power_terms_closed_form():
    s = _case(v=10.0, alpha_deg=2.0, s=0.01)
    a = np.deg2rad(2.0)
    assert s["p_roll"] == pytest.approx(120e3 * 10 * (0.010 + 6.5e-6 * 100), rel=1e-15)  # eq. 4
    assert s["p_air"] == pytest.approx(0.5 * 1.225 * 3.0 * 0.9 * 1000, rel=1e-15)        # eq. 5
    assert s["p_alpha"] == pytest.approx(800e3 * a * a * 10, rel=1e-14)                  # eq. 6
    assert s["p_slip"] == pytest.approx(1.5e6 * 0.01 * 10, rel=1e-15)                    # eq. 7
    assert s["p_tot"] == pytest.approx(s["p_roll"] + s["p_air"] + s["p_alpha"] + s["p_slip"])
    m = 120e3 / G
    assert s["centrifugal_force"] == pytest.approx(m * 100 / 10.0)                       # eq. 3
    assert s["side_force"] == pytest.approx(800e3 * a)                                   # eq. 2
    assert s["arm_axial_force"] == pytest.approx(s["side_force"] + s["centrifugal_force"])


ALPHAS = np.deg2rad(np.linspace(0.0, 10.0, 41))


@pytest.mark.parametrize("form", [st.vmax_cardano, st.vmax_cardano_stable])
def test_vmax_satisfies_energy_balance(form):
    # eq. 10 residual, relative to eta_t P_mot, over the sideslip range and perturbed params
    rng = np.random.default_rng(5)
    for _ in range(20):
        p = st.AptStaticParams(C_alpha=rng.uniform(3e5, 2e6), f0=rng.uniform(0.005, 0.02),
                               K=rng.uniform(0, 2e-5), S=rng.uniform(1, 6),
                               P_mot=rng.uniform(5e4, 8e5), eta_t=rng.uniform(0.7, 1.0))
        for a in ALPHAS:
            A, B, Pav = _cubic(p, a)
            v = float(form(A, B, p.eta_t, p.P_mot))
            assert abs(A * v + B * v**3 - Pav) / Pav < 1e-12


def test_cardano_agrees_with_brentq():
    for a in ALPHAS:
        A, B, Pav = _cubic(DEF, a)
        v_num = brentq(lambda v, A=A, B=B, Pav=Pav: A * v + B * v**3 - Pav, 0.0, 200.0,
                       xtol=1e-14, rtol=1e-15)
        assert float(st.vmax_cardano(A, B, DEF.eta_t, DEF.P_mot)) == pytest.approx(v_num,
                                                                                    rel=1e-12)
        assert float(st.vmax_cardano_stable(A, B, DEF.eta_t, DEF.P_mot)) == pytest.approx(
            v_num, rel=1e-13)


@pytest.mark.parametrize("s_slip", [0.0, 0.005])
def test_round_trip_alpha_max_of_vmax(s_slip):
    # eq. 9 (minus sign) inverts eqs. 10-15: alpha_max(v_max(alpha)) = alpha
    for a_deg in np.linspace(0.25, 10.0, 40):
        r = _case(alpha_deg=a_deg, s=s_slip)
        back = _case(v=r["v_max"], alpha_deg=0.0, s=s_slip)
        assert back["alpha_max_deg"] == pytest.approx(a_deg, rel=1e-10)
        assert back["power_margin"] == pytest.approx(
            4 * DEF.C_alpha * np.deg2rad(a_deg) ** 2 * r["v_max"], rel=1e-9)


def test_plus_sign_of_printed_eq9_would_break_round_trip():
    # documents why the paper's printed '+' must be read as a minus: with '+' the inverse fails
    r = _case(alpha_deg=3.0)
    back = _case(v=r["v_max"], alpha_deg=0.0)
    p_res = st.AptStaticParams().eta_t * 220e3 - back["power_margin"]
    alpha_plus = np.sqrt((0.9 * 220e3 + p_res) / (4 * 800e3 * r["v_max"]))
    assert abs(np.rad2deg(alpha_plus) - 3.0) > 0.5
    assert back["alpha_max_deg"] == pytest.approx(3.0, rel=1e-10)


def test_limit_alpha_to_zero_and_large():
    A0, B0, Pav = _cubic(DEF, 0.0)
    v0 = brentq(lambda v: A0 * v + B0 * v**3 - Pav, 0, 200, xtol=1e-14)
    vs = [_case(alpha_deg=a)["v_max"] for a in (1e-4, 1e-3, 1e-2)]
    assert vs[0] == pytest.approx(v0, rel=1e-9)
    assert np.all(np.diff([_case(alpha_deg=a)["v_max"] for a in np.linspace(0, 10, 21)]) < 0)
    # large sideslip: cubic term negligible, v_max -> eta P / A
    p = st.AptStaticParams(alpha_deg=20.0, alpha_cap_deg=20.0)
    r = st.run(p).scalars
    assert r["v_max"] * r["cubic_A"] / Pav == pytest.approx(1.0, abs=1e-4)


def test_limit_speed_to_zero():
    # alpha_max ~ sqrt(eta P /(n C v)) as v -> 0, unbounded at v = 0
    lim = np.sqrt(0.9 * 220e3 / (4 * 800e3))
    for v in (1e-6, 1e-8):
        assert _case(v=v, alpha_deg=0.0)["alpha_max"] * np.sqrt(v) == pytest.approx(lim, rel=1e-6)
    r = st.run(st.AptStaticParams(v=0.0, alpha_deg=0.0))
    assert r.status == "ok" and np.isinf(r.scalars["alpha_max"])
    assert r.scalars["p_tot"] == 0.0 and r.scalars["centrifugal_force"] == 0.0
    a = [_case(v=v, alpha_deg=0.0)["alpha_max"] for v in np.linspace(0.5, 20, 40)]
    assert np.all(np.diff(a) < 0)


def test_infeasible_speed_is_a_result():
    r = st.run(st.AptStaticParams(v=30.0, alpha_deg=0.0))
    assert r.status == "infeasible" and "cannot" in r.message
    assert np.isnan(r.scalars["alpha_max"]) and np.isnan(r.scalars["arm_axial_force_full_power"])


def test_paper_statements():
    d = _case(v=13.0, alpha_deg=3.0)
    assert d["v_max"] == pytest.approx(13.0, abs=0.5)          # 3 deg at about 13 m/s
    assert d["lateral_acceleration"] > 1.5 * G                 # > 1.5 g on a 20 m facility
    assert 100e3 <= DEF.P_mot <= 1e6                           # "some hundreds of kW"
    assert d["p_alpha_all_over_motor"] < 1.0                   # eq. 6 fits in the motor
    # the sideslip force stays within what a road trailer's structure takes (0.5 g)
    assert d["side_force_over_weight"] < 0.5 < _case(alpha_deg=6.0)["side_force_over_weight"]
    for v in np.linspace(0.5, 20.0, 40):                       # fig. 5: rolling > aero
        assert _case(v=v, alpha_deg=0.0)["p_roll_over_air"] > 2.0
    assert _case(v=13.0, alpha_deg=0.0, s=0.02)["p_slip_all_over_motor"] > 5.0  # eq. 7
    assert _case(v=5.0, alpha_deg=0.0, s=0.02)["p_slip_all_over_motor"] > 2.0
    # fig. 8 text: the full-power side force falls with speed
    f = [_case(v=v, alpha_deg=0.0)["side_force_full_power"] for v in np.linspace(3, 20, 18)]
    assert np.all(np.diff(f) < 0)


def test_batch_equals_single():
    ps = [st.AptStaticParams(v=v, alpha_deg=a) for v in (0.0, 4.0, 13.0, 25.0)
          for a in (0.0, 3.0, 6.0)]
    batch = st.run_batch(ps)
    for p, rb in zip(ps, batch, strict=True):
        r1 = st.run(p)
        assert r1.status == rb.status
        for k, v in r1.scalars.items():
            np.testing.assert_allclose(rb.scalars[k], v, rtol=1e-15, err_msg=k)


def test_bad_input_messages():
    with pytest.raises(ParamError, match="alpha_cap_deg"):
        st.AptStaticParams.from_mapping({"alpha_deg": 12.0})
    with pytest.raises(ParamError, match="v = -1.0"):
        st.AptStaticParams.from_mapping({"v": -1.0})
    with pytest.raises(ParamError, match="did you mean 'C_alpha'"):
        st.AptStaticParams.from_mapping({"C_alfa": 1.0})
