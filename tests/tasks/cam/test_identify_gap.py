"""Identification across a model gap: the 8-step procedure fits the fig. 7 (2-dof) model
to virtual records of the fig. 2 model (5 dof, Table II cam mass m_c = 0.374 kg, roller-pin
gap, 1 % noise) and is scored against the richer model's equivalent parameters and by its
prediction at a hold-out speed (195 rpm; fit at 176 rpm, validation at 150 rpm).

Measured (seed 1, spread 0, 1 % noise, k_c tuned): k_c identified 7.75e6 N/m, i.e. -25 %
from the element-wise series stiffness 1/(1/k_f + 1/k_r + 1/k_g) = 1.04e7 N/m and -2 % from
the modal equivalent 7.91e6 N/m (the 2-dof contact mode at the 5-dof's 723 Hz); the
calibration error stays at Delta_rms ~ 2.1 m/s^2 > epsilon = 0.2 m/s^2, so the paper's
step-8 rule rejects the 2-dof model (go back to step 1); the hold-out rms error is 14 %
of the signal rms (39 % before tuning)."""

import pytest

from tasks.cam.identify import CamIdentifyParams, run


@pytest.fixture(scope="module")
def gap_case():
    res = run(CamIdentifyParams(truth_model="five_dof_gap", spread=0.0, n_tuned=1,
                                sample_rate=5000.0))
    return res.scalars


def test_identified_stiffness_is_the_modal_not_the_series_equivalent(gap_case):
    r = gap_case
    k_ser, k_mod = r["k_c_series_equiv"], r["k_c_modal_equiv"]
    # stated bound, computed from the two definitions: the fit lands within a quarter of
    # the distance between them from the modal equivalent
    bound = 0.25 * abs(k_ser / k_mod - 1.0)
    assert abs(r["k_c_gap_error_modal"]) <= bound
    # the model-gap error against the element-wise (static) equivalent: about -25 %
    assert -0.35 < r["k_c_gap_error_series"] < -0.15
    assert r["k_c_true"] == pytest.approx(k_ser)


def test_procedure_rejects_the_two_dof_model_and_predicts_the_holdout(gap_case):
    r = gap_case
    assert not r["accepted"] and r["delta_final"] > 2.0 * r["epsilon_eff"]
    assert r["delta_final"] < 0.5 * r["delta_initial"]          # tuning still helps
    assert r["holdout_rel_error"] < 0.25                          # stated level
    assert r["holdout_rel_error"] < 0.5 * r["holdout_rel_error_initial"]
    assert r["holdout_delta_rms"] > 3.0 * r["holdout_noise_rms"]  # a model error, not noise
