"""Task ``cam_identify``: the paper's 8-step lumped-parameter identification (section 5)
on virtual experiments. A hidden true LARM system (drawn from ``seed``) is read by virtual
instruments with relative noise ``noise_level``; the procedure (tasks.cam.procedure) gets
only those readings; afterwards this task scores the result against the hidden truth and
by the prediction error of the identified model at a hold-out speed.

``truth_model = "two_dof"``: the 'real' system is the same fig. 7 model that the procedure
fits (a self-consistency check of the fit, not evidence that the procedure identifies a
real transmission). ``truth_model = "five_dof_gap"``: the 'real' system is the fig. 2 model
(5 dof, cam mass, roller-pin gap; tasks.cam.five_dof), so the fitted 2-dof parameters are
compared with the richer model's equivalents (series and modal, see
:func:`tasks.cam.five_dof.equivalents`) and the hold-out error includes the model gap."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np

from tasks.cam import damping as dmp
from tasks.cam.five_dof import equivalents, physics5_of
from tasks.cam.measurements import DesignData, Measurements
from tasks.cam.outputs import CAM_IDENTIFY_OUTPUTS
from tasks.cam.procedure import TUNABLE, Report, Settings, identify
from tasks.cam.record_model import simulate_record
from tasks.cam.testbed import Experiment, hidden_truth, measure
from tasks.cam.testbed_gap import cam_of, element_view, hidden_truth5, measure5
from tasks.params import P, Params
from tasks.registry import TaskSpec
from tasks.result import CaseResult, RunContext, Series


class CamIdentifyParams(Params):
    """Virtual identification experiment of the LARM cam test-bed (fig. 6-8)."""

    truth_model: Literal["two_dof", "five_dof_gap"] = P(
        "two_dof", "", "model of the 'real' test-bed: two_dof = the fig. 7 model the "
        "procedure fits (self-consistency check only), five_dof_gap = the fig. 2 model "
        "(5 dof, cam mass, roller-pin gap): identification across a model gap")
    holdout_speed_rpm: float = P(195.0, "rpm", "hold-out record speed, used by neither the "
                                 "fit nor the validation: the identified model's prediction "
                                 "error there is reported (chosen: near the jump, where "
                                 "the models differ most)", ge=60.0, le=400.0)
    seed: int = P(1, "1", "seed of the hidden true parameters and of the noise", ge=0,
                  le=2**31 - 1)
    spread: float = P(0.2, "1", "hidden truth = Table II nominal * (1 + spread*U(-1,1))",
                      ge=0.0, le=0.6)
    noise_level: float = P(0.01, "1", "relative noise of every virtual instrument (std / "
                           "signal scale)", ge=0.0, le=0.3)
    n_tuned: int = P(2, "1", f"parameters tuned in step 8, first n of {TUNABLE}", ge=0,
                     le=len(TUNABLE))
    test_speed_rpm: float = P(176.0, "rpm", "identification record speed (paper fig. 8)",
                              ge=60.0, le=400.0)
    validation_speed_rpm: float = P(150.0, "rpm", "validation record speed (chosen)",
                                    ge=60.0, le=400.0)
    epsilon: float = P(0.2, "m/s^2", "acceptable rms calibration error (paper sec. 6.2: "
                       "0.2 m/s^2); raised to noise_margin * noise rms if that is larger",
                       gt=0.0, le=100.0)
    noise_margin: float = P(1.2, "1", "epsilon_eff = max(epsilon, noise_margin * accel. "
                            "noise rms estimated on the dwell)", ge=1.0, le=10.0)
    k_c_start: float = P(1.0e7, "N/m", "step-4 starting value of the contact stiffness "
                         "(literature; Table II value)", gt=1e3, le=1e11)
    film_thickness: float = P(6e-6, "m", "oil film thickness assumed in eq. 2 (chosen)",
                              gt=1e-8, le=1e-3)
    oil_pressure_MPa: float = P(300.0, "MPa", "mean contact pressure assumed in eq. 3 "
                                "(chosen, Hertzian order)", gt=0.01, le=5000.0)
    bound_factor: float = P(5.0, "1", "tuning bounds [x0/f, x0*f]", gt=1.0, le=100.0)
    sample_rate: float = P(10000.0, "Hz", "accelerometer sampling rate", ge=2000.0,
                           le=100000.0)
    rtol: float = P(1e-6, "1", "solve_ivp relative tolerance of the procedure's model runs",
                    ge=1e-11, le=1e-4)
    testbed_rtol: float = P(1e-8, "1", "solve_ivp relative tolerance of the virtual "
                            "test-bed (the 'real' system)", ge=1e-11, le=1e-4)
    max_nfev: int = P(60, "1", "least-squares residual evaluations at most (per start)",
                      ge=1, le=1000)
    restarts: int = P(2, "1", "extra least-squares starts when Delta stays above epsilon "
                      "(local minima of the ringing misfit)", ge=0, le=20)
    cond_max: float = P(1e4, "1", "identifiable only if cond(J) <= cond_max", gt=1.0,
                        le=1e16)
    rel_change_max: float = P(0.05, "1", "identifiable only if, for each tuned parameter, "
                              "a change by this fraction (others re-fitted) raises the rms "
                              "calibration error by >= 10 %", gt=0.0, le=10.0)


DESIGN = DesignData(base_radius=0.040, lift=0.010, nose_radius=0.015, flank_radius=0.100,
                    roller_radius=0.010, cam_width=0.010, oil_density=870.0, gravity=9.81)


def run(p: CamIdentifyParams, ctx: RunContext = RunContext()) -> CaseResult:
    """Make the virtual measurements, identify, score against the hidden truth."""
    try:
        truth = _virtual_experiment(p)
    except ValueError as exc:
        return CaseResult.failure(f"virtual experiment failed: {exc}")
    try:
        rep = identify(truth.measurements, _settings(p))   # sees the measurements only
    except ValueError as exc:
        return CaseResult.failure(f"identification step failed: {exc}")
    msg = (f"Delta_rms {rep.delta_initial:.3g} -> {rep.delta_final:.3g} m/s^2 "
           f"(epsilon {rep.epsilon_eff:.3g}); tuned {', '.join(rep.tuned_names) or 'none'}")
    if not rep.accepted:
        msg += "; Delta > epsilon: the procedure would return to step 1 (richer model)"
    if rep.non_identifiable:
        msg += f"; not identifiable: {', '.join(rep.non_identifiable)}"
    res = CaseResult(status="ok" if rep.accepted else "not_converged", message=msg,
                     iterations=len(rep.history_delta), nfev=rep.nfev,
                     residual=rep.delta_final)
    _add_procedure(res, rep)
    _add_parameters(res, rep, truth.values)
    preds = _add_holdout(res, p, truth.measurements, rep)
    if truth.five_dof is not None:
        _add_gap(res, rep, truth.five_dof)
    _add_series(res, rep, truth.measurements, preds)
    return res


@dataclass(frozen=True)
class _Truth:
    """The hidden test bed of a case: its measurements, the lumped values to compare the
    identified ones with, and the fig. 2 values when the data come from that model."""

    measurements: Measurements
    values: dict[str, float]
    five_dof: dict[str, float] | None


def _virtual_experiment(p: CamIdentifyParams) -> _Truth:
    """Steps 2-3 on the virtual test bed: the hidden truth and its noisy records."""
    if p.truth_model == "five_dof_gap":
        v5 = hidden_truth5(p.seed, p.spread)
        tv = element_view(v5, DESIGN)
        ms = measure5(v5, DESIGN, _experiment(p))
        return _Truth(ms, tv, v5)
    ms = measure(hidden_truth(p.seed, p.spread), DESIGN, _experiment(p))
    return _Truth(ms, hidden_truth(p.seed, p.spread).values, None)


def _experiment(p: CamIdentifyParams) -> Experiment:
    """How the case measures its test bed (step 3 and the records of step 6)."""
    return Experiment(noise=p.noise_level, seed=p.seed, test_speed_rpm=p.test_speed_rpm,
                      validation_speed_rpm=p.validation_speed_rpm, sample_rate=p.sample_rate,
                      rtol=p.testbed_rtol, holdout_speed_rpm=p.holdout_speed_rpm)


def _settings(p: CamIdentifyParams) -> Settings:
    """The identification procedure's settings of a case."""
    return Settings(n_tuned=p.n_tuned, epsilon=p.epsilon, noise_margin=p.noise_margin,
                    k_c_literature=p.k_c_start,
                    film_thickness=p.film_thickness, oil_pressure_MPa=p.oil_pressure_MPa,
                    bound_factor=p.bound_factor, rtol=p.rtol, max_nfev=p.max_nfev,
                    restarts=p.restarts,
                    cond_max=p.cond_max, rel_change_max=p.rel_change_max)


def _add_procedure(res: CaseResult, rep: Report) -> None:
    """Step 8's verdict: Delta before and after, epsilon, identifiability."""
    res.add("delta_initial", rep.delta_initial, "m/s^2")
    res.add("delta_final", rep.delta_final, "m/s^2")
    res.add("delta_validation", rep.delta_validation, "m/s^2")
    res.add("epsilon_eff", rep.epsilon_eff, "m/s^2")
    res.add("noise_rms", rep.noise_rms, "m/s^2")
    res.add("accepted", rep.accepted, "")
    res.add("tuned", rep.tuned, "")
    res.add("identifiable", rep.identifiable, "")
    res.add("non_identifiable", ",".join(rep.non_identifiable), "")
    res.add("condition_number", rep.condition_number, "1")
    corr = rep.correlation
    off = np.abs(corr[~np.eye(len(corr), dtype=bool)]) if corr.size > 1 else np.zeros(1)
    res.add("max_param_correlation", float(off.max()) if off.size else 0.0, "1")


_PARAM_UNITS = {"m_f": "kg", "m_r": "kg", "m_s": "kg", "k_s": "N/m", "spring_preload": "N",
                "k_T": "N m/rad", "J_c": "kg m^2", "c_T": "N m s/rad", "c_rfs": "N s/m",
                "k_c": "N/m", "c_c": "N s/m", "mu_guide": "1"}


def _add_parameters(res: CaseResult, rep: Report, tv: dict[str, float]) -> None:
    """Identified against true lumped parameters (Table II's columns), and the estimates."""
    errs = {}
    for k, u in _PARAM_UNITS.items():
        res.add(f"{k}_identified", rep.final[k], u)
        res.add(f"{k}_true", tv[k], u)
        errs[k] = rep.final[k] / tv[k] - 1.0
        res.add(f"{k}_rel_error", errs[k], "1")
    for k in rep.tuned_names:
        res.add(f"{k}_rel_std", rep.rel_std.get(k, float("nan")), "1")
        res.add(f"{k}_misfit_change", rep.misfit_change.get(k, float("nan")), "1")
    tuned_err = [abs(errs[k]) for k in rep.tuned_names]
    res.add("max_tuned_rel_error", max(tuned_err) if tuned_err else 0.0, "1")
    res.add("max_measured_rel_error",
            max(abs(errs[k]) for k in _PARAM_UNITS if k not in rep.tuned_names and k not in
                ("k_c", "c_c", "mu_guide")), "1")
    for k, v in rep.estimates.items():
        res.add(f"est_{k}", float(v), _EST_UNITS.get(k, "1"))
    res.add("c_T_true_for_damping_check", tv["c_T"], "N m s/rad")
    res.add("c_rfs_true_for_damping_check", tv["c_rfs"], "N s/m")


def _add_holdout(res: CaseResult, p: CamIdentifyParams, ms: Measurements, rep: Report
                 ) -> dict[str, np.ndarray]:
    """Hold-out speed: the measured follower acceleration predicted by the identified (and,
    for comparison, the untuned step-4) model; relative = rms error / rms signal."""
    ho = ms.holdout
    assert ho is not None
    rate = 1.0 / (ho.t[1] - ho.t[0])
    a_meas = ho.accel
    sig = float(np.sqrt(np.mean(a_meas ** 2)))
    preds = {}
    for tag, vals in (("", rep.final), ("_initial", rep.initial)):
        _, a_mod, _, st_ho = simulate_record(vals, DESIGN, ho.speed_rpm, rate, p.rtol)
        n = min(a_mod.size, a_meas.size)
        d = math.sqrt(dmp.calibration_error(a_meas[:n], a_mod[:n])) if st_ho == "ok" \
            else float("nan")
        preds[tag] = a_mod[:n]
        res.add(f"holdout_delta_rms{tag}", d, "m/s^2")
        res.add(f"holdout_rel_error{tag}", d / sig, "1")
    res.add("holdout_speed", ho.speed_rpm * 2.0 * math.pi / 60.0, "rad/s")
    res.add("holdout_signal_rms", sig, "m/s^2")
    res.add("holdout_noise_rms", float(np.std(a_meas[: ho.dwell_samples])), "m/s^2")
    return preds


def _add_gap(res: CaseResult, rep: Report, v5: dict[str, float]) -> None:
    """Across the model gap: the two-dof k_c, c_c against the fig. 2 model's equivalents."""
    eq = equivalents(physics5_of(v5, cam_of(DESIGN), DESIGN.gravity))
    res.add("m_c_true", v5["m_c"], "kg")
    res.add("contact_mode_hz_true", eq["contact_mode_hz"], "Hz")
    res.add("contact_mode_zeta_true", eq["contact_mode_zeta"], "1")
    res.add("k_c_series_equiv", eq["k_c_series"], "N/m")
    res.add("k_c_modal_equiv", eq["k_c_modal"], "N/m")
    res.add("c_c_modal_equiv", eq["c_c_modal"], "N s/m")
    res.add("k_c_gap_error_series", rep.final["k_c"] / eq["k_c_series"] - 1.0, "1")
    res.add("k_c_gap_error_modal", rep.final["k_c"] / eq["k_c_modal"] - 1.0, "1")
    res.add("c_c_gap_error_modal", rep.final["c_c"] / eq["c_c_modal"] - 1.0, "1")


def _add_series(res: CaseResult, rep: Report, ms: Measurements,
                preds: dict[str, np.ndarray]) -> None:
    """Histories: Delta and the tuned parameters per iteration, the records and models."""
    it = np.arange(len(rep.history_delta), dtype=float)
    res.series["identification/delta_rms"] = Series(it, rep.history_delta, "m/s^2",
                                                    axis="iteration")
    if rep.tuned_names:
        P0 = np.array([[rep.initial[k] for k in rep.tuned_names]])
        res.series["identification/params_rel_initial"] = Series(
            it, np.array(rep.history_params) / P0, "1", axis="iteration",
            labels=tuple(rep.tuned_names))
    res.series["acceleration/record"] = Series(
        rep.t, np.c_[rep.a_measured, rep.a_initial, rep.a_final], "m/s^2",
        labels=("measured", "initial model", "tuned model"))
    ho = ms.holdout
    assert ho is not None
    a_meas = ho.accel
    n = min(preds[""].size, preds["_initial"].size)
    res.series["acceleration/holdout"] = Series(
        ho.t[:n], np.c_[a_meas[:n], preds["_initial"][:n], preds[""][:n]], "m/s^2",
        labels=("measured", "initial model", "tuned model"))


_EST_UNITS = {"c_T_logdec": "N m s/rad", "c_T_half_power": "N m s/rad",
              "loss_factor_half_power": "1", "torsion_zeta": "1", "c_rfs_eq5": "N s/m",
              "spring_zeta": "1", "spring_extremes": "1", "engler_degree": "1",
              "oil_viscosity": "Pa s", "c_c_eq2": "N s/m", "c_c_eq3": "N s/m",
              "k_c_frequency_match": "N/m", "frequency_match_runs": "1"}

TASK = TaskSpec(name="cam_identify", version="5", params=CamIdentifyParams, run=run,
                doc="8-step lumped-parameter identification on virtual experiments",
                outputs=CAM_IDENTIFY_OUTPUTS)
