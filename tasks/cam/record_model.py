"""The model of a test-bed accelerometer record, shared by the virtual test-bed (which
runs it with the hidden values) and the identification procedure (which runs it with its
estimates): follower model of fig. 7 from a parameter dict, record window and sampling."""

from __future__ import annotations

import math

import numpy as np

from tasks.cam.contact_run import Integration
from tasks.cam.follower_model import FollowerPhysics, simulate
from tasks.cam.measurements import DesignData
from tasks.cam.profiles import CircularArcCam

PRE_TRIGGER = 0.3     # rad of base-circle dwell recorded before the rise
POST_RETURN = 0.3     # rad recorded after the return


def physics_of(values: dict[str, float], design: DesignData) -> FollowerPhysics:
    """Follower model (compliant camshaft) from a full parameter dict."""
    cam = CircularArcCam(design.base_radius, design.lift, design.nose_radius,
                         design.flank_radius, design.roller_radius)
    return FollowerPhysics(
        mass=values["m_f"] + values["m_r"] + values["m_s"], k_s=values["k_s"],
        preload=values["spring_preload"], c_rfs=values["c_rfs"], k_c=values["k_c"],
        c_c=values["c_c"], mu_guide=values["mu_guide"], v_reg=1e-3, gravity=design.gravity,
        k_T=values["k_T"], c_T=values["c_T"], J_c=values["J_c"], compliant_shaft=True,
        cam=cam)


def record_window(design: DesignData) -> tuple[float, float]:
    """Trigger angle and record length (rad of cam rotation) of an accelerometer record."""
    cam = CircularArcCam(design.base_radius, design.lift, design.nose_radius,
                         design.flank_radius, design.roller_radius)
    psi = cam.rise_angle
    return math.pi - psi - PRE_TRIGGER, 2.0 * psi + PRE_TRIGGER + POST_RETURN


def simulate_record(values: dict[str, float], design: DesignData, speed_rpm: float,
                    sample_rate: float, rtol: float) -> tuple[np.ndarray, np.ndarray, int, str]:
    """Follower acceleration over the record window (t from trigger, a, dwell samples,
    status)."""
    th0, span = record_window(design)
    Om = speed_rpm * 2.0 * math.pi / 60.0
    sim = simulate(physics_of(values, design), Om, span / Om, theta0=th0,
                   how=Integration(sample_rate=sample_rate, rtol=rtol))
    n_dwell = int(PRE_TRIGGER / Om * sample_rate)
    return sim.t, sim.a, n_dwell, sim.status
