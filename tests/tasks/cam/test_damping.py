"""Damping estimators of eq. 2-7, 9-11 against closed-form responses."""

import math

import numpy as np
import pytest

from tasks.cam import damping as d
from tasks.cam.testbed import _decay


@pytest.mark.parametrize("zeta", [0.01, 0.05])
def test_log_decrement_small_damping_eq5(zeta):
    m, k = 0.4, 1.0e4
    c = 2 * zeta * math.sqrt(k * m)
    wn = math.sqrt(k / m)
    t = np.arange(0, 30 * 2 * math.pi / wn, 2 * math.pi / wn / 100)
    x = _decay(m, k, c, 1e-3, t)
    lam, wd, n = d.log_decrement_fit(t, x, 1e-9)
    assert n > 10
    assert lam == pytest.approx(2 * math.pi * zeta / math.sqrt(1 - zeta ** 2), rel=1e-3)
    # eq. 5 is first order in zeta: error ~ zeta^2 / 2
    assert d.log_decrement_c(lam, m, wn) == pytest.approx(c, rel=zeta ** 2 + 1e-3)


def test_log_decrement_exact_heavy_damping_with_noise():
    m, k, zeta = 0.4, 250.0, 0.5
    c = 2 * zeta * math.sqrt(k * m)
    wn = math.sqrt(k / m)
    t = np.arange(0, 8 * 2 * math.pi / wn, 2 * math.pi / wn / 200)
    x = _decay(m, k, c, 5e-3, t)
    c_ex, z_ex, wn_ex = d.log_decrement_exact(*d.log_decrement_fit(t, x, 1e-9)[:1], m,
                                              d.log_decrement_fit(t, x, 1e-9)[1])
    assert z_ex == pytest.approx(zeta, rel=1e-3) and c_ex == pytest.approx(c, rel=2e-3)
    # eq. 5 overestimates heavy damping by 1/sqrt(1 - zeta^2)
    lam = d.log_decrement_fit(t, x, 1e-9)[0]
    assert d.log_decrement_c(lam, m, wn) == pytest.approx(c / math.sqrt(1 - zeta ** 2),
                                                          rel=1e-3)
    rng = np.random.default_rng(3)
    xn = x + 5e-5 * rng.standard_normal(x.size)
    lam_n, wd_n, _ = d.log_decrement_fit(t, xn, 5e-5)
    assert d.log_decrement_exact(lam_n, m, wd_n)[1] == pytest.approx(zeta, rel=0.06)


def test_half_power_eq6_eq7():
    m, k, zeta = 3.76e-3, 5e4, 0.02
    c = 2 * zeta * math.sqrt(k * m)
    wn = math.sqrt(k / m)
    w = wn * np.linspace(0.9, 1.1, 401)
    amp = 1 / np.sqrt((k - m * w ** 2) ** 2 + (c * w) ** 2)
    w1, wpk, w2 = d.half_power_points(w, amp)
    assert wpk == pytest.approx(wn * math.sqrt(1 - 2 * zeta ** 2), rel=1e-5)
    assert d.half_power_viscous(w1, w2, wpk, k, m) == pytest.approx(c, rel=0.01)
    assert d.half_power_hysteretic(w1, w2, wpk) == pytest.approx(2 * zeta, rel=0.01)
    with pytest.raises(ValueError, match="half-power"):
        d.half_power_points(w[:150], amp[:150])              # peak outside the sweep


def test_empirical_formulas_scale_as_written():
    base = d.squeeze_film_damping(0.04, 0.01, 0.01, 0.015, 6e-6)
    assert d.squeeze_film_damping(0.04, 0.01, 0.01, 0.015, 12e-6) == pytest.approx(
        base / 2 ** 1.5)
    assert d.squeeze_film_damping(0.08, 0.02, 0.01, 0.015, 6e-6) == pytest.approx(4 * base)
    # eq. 3: c = 0.31 P^-1/3 m wn / pi; at P = 1 MPa it is 0.31 sqrt(k m) / pi
    assert d.empirical_joint_damping(1.0, 0.4, 1e7) == pytest.approx(
        0.31 * math.sqrt(1e7 * 0.4) / math.pi)
    assert d.empirical_joint_damping(8.0, 0.4, 1e7) == pytest.approx(
        d.empirical_joint_damping(1.0, 0.4, 1e7) / 2)
    # eq. 9-10: an oil of 6 Engler degrees at 870 kg/m^3 -> ~0.037 Pa s (ISO VG 32-46)
    engler = d.engler_degree(306.0, 51.0)
    assert engler == pytest.approx(6.0)
    assert d.ubbelohde_viscosity(870.0, engler) == pytest.approx(870 * (43.8 - 1.05) * 1e-6)


def test_calibration_error_eq11():
    rd = np.array([1.0, 2.0, 3.0])
    rs = np.array([1.5, 2.0, 2.0])
    assert d.calibration_error(rd, rs) == pytest.approx((0.25 + 1.0) / 3)
    assert d.calibration_error(rd, rs, np.array([1.0, 0.0, 2.0])) == pytest.approx(2.25)
