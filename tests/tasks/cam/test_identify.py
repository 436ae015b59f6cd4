"""cam_identify: the procedure sees measurements only; damping estimators agree with the
damping used; 1 % noise recovers the tuned parameters within 5 %; too many tuned
parameters are reported as not identifiable."""

import inspect
import math
from dataclasses import fields
from pathlib import Path

import numpy as np
import pytest

import tasks.cam.procedure as procedure
from tasks.cam.identify import DESIGN, CamIdentifyParams, run
from tasks.cam.measurements import Measurements
from tasks.cam.procedure import (
    TUNABLE,
    Settings,
    compute_non_measurable,
    identify,
    local_identifiability,
    measure_parameters,
)
from tasks.cam.testbed import Experiment, hidden_truth, measure

ROOT = Path(__file__).resolve().parents[3]


@pytest.fixture(scope="module")
def bench():
    truth = hidden_truth(seed=3, spread=0.2)
    ms = measure(truth, DESIGN, Experiment(noise=0.01, seed=3, test_speed_rpm=176.0,
                 validation_speed_rpm=150.0, sample_rate=10000.0, rtol=1e-8))
    return truth, ms


def test_procedure_cannot_read_the_truth():
    src = inspect.getsource(procedure)
    assert "hidden_truth" not in src and "Truth" not in src and ".values[" not in src
    assert "testbed" not in src          # not even imported: no path to the hidden values
    sig = inspect.signature(identify)
    assert list(sig.parameters) == ["ms", "st"]
    for f in fields(Measurements):
        assert "true" not in f.name and "truth" not in f.name


def test_damping_estimates_agree_with_damping_used(bench):
    truth, ms = bench
    tv = truth.values
    vals, est = measure_parameters(ms)
    assert est["c_T_logdec"] == pytest.approx(tv["c_T"], rel=0.03)        # eq. 4-5
    assert est["c_T_half_power"] == pytest.approx(tv["c_T"], rel=0.05)    # eq. 7
    zeta_T = tv["c_T"] / (2 * math.sqrt(tv["k_T"] * tv["J_c"]))
    assert est["loss_factor_half_power"] == pytest.approx(2 * zeta_T, rel=0.05)  # eq. 6
    assert vals["c_rfs"] == pytest.approx(tv["c_rfs"], rel=0.1)           # exact log dec.
    assert est["c_rfs_eq5"] > vals["c_rfs"]           # eq. 5 is biased at zeta ~ 0.5
    for k in ("k_s", "k_T", "J_c", "spring_preload"):
        assert vals[k] == pytest.approx(tv[k], rel=0.03), k
    m_true = tv["m_f"] + tv["m_r"] + tv["m_s"]
    assert vals["m_f"] + vals["m_r"] + vals["m_s"] == pytest.approx(m_true, abs=5e-4)
    comp, est2 = compute_non_measurable(ms, vals, Settings())
    assert est2["engler_degree"] == pytest.approx(6.0, rel=0.01)
    assert 50.0 < comp["c_c"] < 500.0              # eq. 2 gives the right order for c_c


def test_stop_rule_at_step_7(bench):
    _, ms = bench
    lax = identify(ms, Settings(n_tuned=0, epsilon=100.0))
    assert lax.accepted and not lax.tuned
    strict = identify(ms, Settings(n_tuned=0, epsilon=0.01))
    assert not strict.accepted and not strict.tuned
    assert strict.delta_initial > strict.epsilon_eff >= 1.2 * strict.noise_rms


def test_identifiability_report(bench):
    """Local identifiability at the optimum (the test may use the truth; the procedure
    evaluates the same Jacobian at its least-squares solution)."""
    truth, ms = bench
    start = dict(truth.values)
    few = local_identifiability(ms, Settings(), start, TUNABLE[:2])
    assert few.identifiable and few.condition_number < 1e3
    many = local_identifiability(ms, Settings(), start, TUNABLE[:5])
    assert not many.identifiable
    assert {"c_rfs", "k_s"} & set(many.non_identifiable)
    assert many.condition_number > 10 * few.condition_number


def test_one_percent_noise_recovers_tuned_within_5_percent():
    res = run(CamIdentifyParams(seed=1, noise_level=0.01, n_tuned=2))
    s = res.scalars
    assert res.status == "ok" and s["accepted"] and s["tuned"] and s["identifiable"]
    for k in ("k_c", "c_c"):
        assert abs(s[f"{k}_rel_error"]) < 0.05, k
    assert s["delta_final"] < 0.2 * s["delta_initial"]
    assert s["delta_final"] == pytest.approx(s["noise_rms"], rel=0.2)   # down to the noise
    assert s["delta_validation"] < 2 * s["noise_rms"] + 0.1
    h = res.series["identification/delta_rms"]
    assert h.axis == "iteration" and h.values[-1] <= h.values[0]


def test_noise_is_seeded_and_deterministic(bench):
    truth, ms = bench
    ms2 = measure(truth, DESIGN, Experiment(noise=0.01, seed=3, test_speed_rpm=176.0,
                  validation_speed_rpm=150.0, sample_rate=10000.0, rtol=1e-8))
    assert np.array_equal(ms.test.accel, ms2.test.accel)
    assert hidden_truth(3, 0.2) == truth and hidden_truth(4, 0.2) != truth


def test_bad_input_named():
    from tasks.params import ParamError

    with pytest.raises(ParamError, match="noise_level"):
        CamIdentifyParams.from_mapping({"noise_level": -0.1})
    with pytest.raises(ParamError, match="n_tuned"):
        CamIdentifyParams.from_mapping({"n_tuned": 9})
