"""Cam geometry and indexing laws: continuity, derivatives, closed forms."""

import math

import numpy as np
import pytest

from tasks.cam.profiles import (
    CircularArcCam,
    IndexingLaw,
    cycloidal,
    geometry_problem,
    indexing_law_scalar,
    modified_sine,
)

CAM = CircularArcCam(0.040, 0.010, 0.015, 0.100, 0.010)


def test_lift_extremes_and_symmetry():
    th = np.linspace(0, 2 * np.pi, 20001)
    s, s1, s2 = CAM.lift_array(th)
    assert s.max() == pytest.approx(0.010, rel=1e-12)          # lift h at the nose tip
    assert s[np.argmin(np.abs(th - np.pi))] == pytest.approx(0.010, rel=1e-9)
    assert np.all(s >= -1e-15)
    assert np.allclose(s, s[::-1], atol=1e-14)                  # symmetric rise/return
    assert np.allclose(s1, -s1[::-1], atol=1e-14)
    # nose tip curvature: r'' = -d - d^2/(r_n + r_r) with d = r_b + h - r_n
    d = 0.040 + 0.010 - 0.015
    assert CAM.lift_at(np.pi)[2] == pytest.approx(-d - d * d / 0.025, rel=1e-12)


def test_pitch_curve_tangent_at_junctions_curvature_jumps():
    psi_bf, psi_fn = CAM.junction_angles
    for psi in (psi_bf, psi_fn):
        th = np.pi + psi + np.array([-1e-9, 1e-9])
        s, s1, s2 = CAM.lift_array(th)
        assert abs(s[1] - s[0]) < 1e-10                          # = s1 * 2e-9
        assert abs(s1[1] - s1[0]) < 1e-8                        # tangent arcs
        assert abs(s2[1] - s2[0]) > 1e-3                        # circular-arc cam trait


def test_derivatives_match_finite_differences():
    th = np.linspace(0.01, 2 * np.pi - 0.01, 4001)
    s, s1, s2 = CAM.lift_array(th)
    h = 1e-6
    sp = CAM.lift_array(th + h)
    sm = CAM.lift_array(th - h)
    away = np.min(np.abs(np.mod(th, 2 * np.pi)[:, None] - np.pi
                         - np.array([[-CAM.junction_angles[0], -CAM.junction_angles[1],
                                      CAM.junction_angles[1], CAM.junction_angles[0]]])),
                  axis=1) > 1e-4
    assert np.allclose(((sp[0] - sm[0]) / (2 * h))[away], s1[away], atol=1e-8)
    assert np.allclose(((sp[1] - sm[1]) / (2 * h))[away], s2[away], atol=1e-6)


def test_scalar_equals_vector():
    th = np.linspace(-1.0, 7.0, 333)
    vec = np.array(CAM.lift_array(th))
    sca = np.array([CAM.lift_at(x) for x in th]).T
    assert np.allclose(vec, sca, rtol=1e-13, atol=1e-16)


def test_bad_geometry_is_named():
    assert "flank_radius" in geometry_problem(0.04, 0.01, 0.015, 0.03, 0.01)
    assert "nose_radius" in geometry_problem(0.04, 0.01, 0.06, 0.1, 0.01)
    with pytest.raises(ValueError, match="flank"):
        CircularArcCam(0.04, 0.01, 0.015, 0.03, 0.01)


@pytest.mark.parametrize("law,peak", [(modified_sine, 4 * math.pi ** 2 / (4 + math.pi)),
                                      (cycloidal, 2 * math.pi)])
def test_laws(law, peak):
    x = np.linspace(0, 1, 80001)
    y, y1, y2 = law(x)
    assert y[0] == pytest.approx(0, abs=1e-15) and y[-1] == pytest.approx(1, abs=1e-14)
    assert y1[0] == pytest.approx(0, abs=1e-14) and y1[-1] == pytest.approx(0, abs=1e-13)
    assert np.max(np.abs(y2)) == pytest.approx(peak, rel=1e-6)
    dx = x[1] - x[0]
    assert np.allclose(np.gradient(y, dx)[1:-1], y1[1:-1], atol=1e-6)
    assert np.allclose(np.gradient(y1, dx)[1:-1], y2[1:-1], atol=1e-5)
    assert np.max(np.abs(np.diff(y2))) < 1e-3                   # continuous acceleration


def test_indexing_law_dwell_and_scalar():
    law = IndexingLaw(2 * math.pi / 3, math.pi / 4)
    a = np.linspace(-7.0, 14.0, 501)
    b, b1, b2 = law(a)
    sca = np.array([indexing_law_scalar(law, x) for x in a]).T
    assert np.allclose(np.array([b, b1, b2]), sca, atol=1e-13)
    assert law(2 * math.pi)[0] == pytest.approx(math.pi / 4)     # one index per revolution
    assert law(4.0)[1] == 0.0 and law(4.0)[0] == pytest.approx(math.pi / 4)
