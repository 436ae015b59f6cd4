"""Virtual test-bed whose 'real' system is the richer fig. 2 model (5 dof with a gap), for
the model-gap identification: the 8-step procedure fits the simpler 2-dof model of
fig. 7 (fig. 1 layout) to records of a system it cannot represent exactly.

Bench experiments (scale, spring and camshaft statics, torsional decay and sweep, the
follower's free decay on its spring) read the fig. 2 system through its element values:
the scale weighs m_s, m_f and m_r (m_c is weighed too, but the 2-dof model has nowhere to
put it: that is part of the gap); the spring's static rate is k_s; the camshaft static
torsion and the torsional decay see k_T, J_c, c_T; the follower-on-spring free decay is the
chain's lowest mode, which the 1-dof closed form of m_s + m_f + m_r on k_s with c_s gives
to within k_s / k_sf ~ 5e-6 (seat, stem and pin are >= 2e5 times stiffer than the spring,
and the roller stays on its pin since the decay's accelerations stay below g). The
follower accelerometer records come from the fig. 2 model (tasks.cam.five_dof)."""

from __future__ import annotations

import math

import numpy as np

from tasks.cam.contact_run import Integration
from tasks.cam.five_dof import FIVE_DOF_NOMINAL, equivalents, physics5_of, simulate5
from tasks.cam.measurements import DesignData, Measurements
from tasks.cam.profiles import CircularArcCam
from tasks.cam.record_model import PRE_TRIGGER, record_window
from tasks.cam.testbed import Experiment, Truth, measure


def cam_of(design: DesignData) -> CircularArcCam:
    """The cam of the drawing."""
    return CircularArcCam(design.base_radius, design.lift, design.nose_radius,
                          design.flank_radius, design.roller_radius)


def hidden_truth5(seed: int, spread: float) -> dict[str, float]:
    """Fig. 2 truth = FIVE_DOF_NOMINAL * (1 + spread * u), u ~ U(-1, 1), from ``seed``."""
    rng = np.random.default_rng(20_000 + seed)
    u = rng.uniform(-1.0, 1.0, size=len(FIVE_DOF_NOMINAL))
    return {k: v * (1.0 + spread * ui)
            for (k, v), ui in zip(FIVE_DOF_NOMINAL.items(), u, strict=True)}


def element_view(v5: dict[str, float], design: DesignData) -> dict[str, float]:
    """The fig. 7 parameter names with the values the bench experiments read on the fig. 2
    system, and the element-wise (series) equivalents of the rest:
    k_c = 1/(1/k_f + 1/k_r + 1/k_g), c_rfs = c_s, c_c = modal equivalent."""
    eq = equivalents(physics5_of(v5, cam_of(design), design.gravity))
    return {"m_f": v5["m_f"], "m_r": v5["m_r"], "m_s": v5["m_s"], "k_s": v5["k_s"],
            "spring_preload": v5["spring_preload"], "c_rfs": v5["c_s"],
            "k_c": eq["k_c_series"], "c_c": eq["c_c_modal"], "mu_guide": v5["mu_guide"],
            "k_T": v5["k_T"], "J_c": v5["J_c"], "c_T": v5["c_T"]}


def record5(v5: dict[str, float], design: DesignData, speed_rpm: float, sample_rate: float,
            rtol: float) -> tuple[np.ndarray, np.ndarray, int, str]:
    """Follower (y_f) acceleration of the fig. 2 model over the record window."""
    th0, span = record_window(design)
    Om = speed_rpm * 2.0 * math.pi / 60.0
    run = simulate5(physics5_of(v5, cam_of(design), design.gravity), Om, span / Om,
                    theta0=th0, how=Integration(sample_rate=sample_rate, rtol=rtol))
    return run.t, run.a, int(PRE_TRIGGER / Om * sample_rate), run.status


def measure5(v5: dict[str, float], design: DesignData, ex: Experiment) -> Measurements:
    """Every virtual experiment on the fig. 2 system (see module doc)."""
    return measure(Truth(element_view(v5, design)), design, ex,
                   record=lambda rpm: record5(v5, design, rpm, ex.sample_rate, ex.rtol))
