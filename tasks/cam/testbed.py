"""Virtual LARM test-bed: a hidden 'true' cam-follower system and the instruments that
read it. ``hidden_truth`` draws the true lumped parameters; ``measure`` runs every virtual
experiment on them and returns only :class:`Measurements` (readings with noise). The
identification procedure never sees the truth object."""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from tasks.cam.measurements import DesignData, Measurements, Record
from tasks.cam.record_model import record_window, simulate_record

# nominal values: Table II, plus our documented choices for what it does not give
NOMINAL = {"m_f": 0.325, "m_r": 0.040, "m_s": 0.018, "k_s": 235.0, "spring_preload": 22.0,
           "c_rfs": 10.0, "k_c": 1.0e7, "c_c": 200.0, "mu_guide": 0.05, "k_T": 5.0e4,
           "J_c": 3.76e-3, "c_T": 0.5}


@dataclass(frozen=True)
class Truth:
    """Hidden lumped parameters (SI); only the test-bed reads them."""

    values: dict[str, float]


def hidden_truth(seed: int, spread: float) -> Truth:
    """Truth = nominal * (1 + spread * u), u ~ U(-1, 1) per parameter, from ``seed``."""
    rng = np.random.default_rng(seed)
    u = rng.uniform(-1.0, 1.0, size=len(NOMINAL))
    return Truth({k: v * (1.0 + spread * ui) for (k, v), ui in zip(NOMINAL.items(), u,
                                                                   strict=True)})


def _decay(m: float, k: float, c: float, x0: float, t: np.ndarray) -> np.ndarray:
    """Free decay of a 1-dof k, c, m from rest at x0 (closed form, under- or overdamped)."""
    wn = math.sqrt(k / m)
    z = c / (2.0 * math.sqrt(k * m))
    if z < 1.0:
        wd = wn * math.sqrt(1.0 - z * z)
        return x0 * np.exp(-z * wn * t) * (np.cos(wd * t) + z * wn / wd * np.sin(wd * t))
    s = wn * math.sqrt(z * z - 1.0)
    return x0 * np.exp(-z * wn * t) * (np.cosh(s * t) + z * wn / s * np.sinh(s * t))


RecordFn = Callable[[float], tuple[np.ndarray, np.ndarray, int, str]]


@dataclass(frozen=True)
class Experiment:
    """How the virtual test bed is measured: ``noise`` (1) the relative noise of each
    instrument (std / signal scale), ``seed`` of the noise, the record speeds (rpm, as the
    paper gives them; no hold-out record if None), ``sample_rate`` (Hz) of the
    accelerometer and ``rtol`` (1) of the simulated records."""

    noise: float
    seed: int
    test_speed_rpm: float
    validation_speed_rpm: float
    sample_rate: float
    rtol: float
    holdout_speed_rpm: float | None = None


def measure(truth: Truth, design: DesignData, ex: Experiment, record: RecordFn | None = None
            ) -> Measurements:
    """Run every virtual experiment ``ex`` on the hidden system; the scale reads to 0.1 g.

    ``truth`` gives the lumped parameters that the bench experiments (scale, statics,
    decays, sweep) read. ``record(speed_rpm) -> (t, a, dwell samples, status)`` makes the
    follower accelerometer records (default: the fig. 7 model with the truth values; the
    model-gap experiment passes the fig. 2 model). The hold-out record (if a speed is
    given) is drawn after the others, so their noise does not depend on it."""
    v = truth.values
    noise = ex.noise
    rng = np.random.default_rng(10_000 + ex.seed)
    m = v["m_f"] + v["m_r"] + v["m_s"]

    def noisy(x: np.ndarray, scale: float) -> np.ndarray:
        return x + noise * scale * rng.standard_normal(np.shape(x))

    # step 3a: weighing (0.1 g resolution)
    masses = [v[k] + 1e-4 * rng.standard_normal() for k in ("m_f", "m_r", "m_s")]
    # step 3b: static load-deflection of the spring and torsion of the camshaft
    loads = np.linspace(0.0, 20.0, 11)
    defl = noisy(loads / v["k_s"], 20.0 / v["k_s"])
    preload = v["spring_preload"] * (1.0 + noise * rng.standard_normal())
    torques = np.linspace(0.0, 5.0, 11)
    twists = noisy(torques / v["k_T"], 5.0 / v["k_T"])
    # step 3c: free decays (log decrement) and harmonic sweep (half power)
    wn_T = math.sqrt(v["k_T"] / v["J_c"])
    t_tor = np.arange(0.0, 60.0 * 2.0 * math.pi / wn_T, 2.0 * math.pi / wn_T / 40.0)
    x_tor = noisy(_decay(v["J_c"], v["k_T"], v["c_T"], 1e-3, t_tor), 1e-3)
    w_sw = wn_T * np.linspace(0.9, 1.1, 201)
    H = 1.0 / np.sqrt((v["k_T"] - v["J_c"] * w_sw ** 2) ** 2 + (v["c_T"] * w_sw) ** 2)
    amp = H * (1.0 + noise * rng.standard_normal(w_sw.size))
    wn_s = math.sqrt(v["k_s"] / m)
    t_sp = np.arange(0.0, 8.0 * 2.0 * math.pi / wn_s, 2.0 * math.pi / wn_s / 200.0)
    x_sp = noisy(_decay(m, v["k_s"], v["c_rfs"], 5e-3, t_sp), 5e-3)
    # viscometer (eq. 10): ~ 6 Engler oil, stopwatch 0.1 s
    t_water = 51.0 + 0.1 * rng.standard_normal()
    t_oil = 6.0 * 51.0 + 0.1 * rng.standard_normal()
    # step 6: accelerometer records on the test-bed
    if record is None:
        def record(rpm: float) -> tuple[np.ndarray, np.ndarray, int, str]:
            return simulate_record(v, design, rpm, ex.sample_rate, ex.rtol)
    recs = []
    speeds = [ex.test_speed_rpm, ex.validation_speed_rpm]
    if ex.holdout_speed_rpm is not None:
        speeds.append(ex.holdout_speed_rpm)
    for rpm in speeds:
        t, a, n_dw, status = record(rpm)
        if status == "failed" or t.size < 10:
            raise ValueError(f"test-bed record at {rpm:g} rpm: run {status}")
        rms = float(np.sqrt(np.mean(a ** 2)))
        th0, _ = record_window(design)
        recs.append(Record(rpm, th0, t, noisy(a, rms), n_dw))
    return Measurements(
        design=design, m_f_reading=masses[0], m_r_reading=masses[1], m_s_reading=masses[2],
        spring_loads=loads, spring_deflections=defl, preload_reading=preload,
        shaft_torques=torques, shaft_twists=twists, torsion_decay_t=t_tor,
        torsion_decay_x=x_tor, torsion_sweep_w=w_sw, torsion_sweep_amp=amp,
        spring_decay_t=t_sp, spring_decay_x=x_sp, t_oil=t_oil, t_water=t_water,
        test=recs[0], validation=recs[1], holdout=recs[2] if len(recs) > 2 else None)
