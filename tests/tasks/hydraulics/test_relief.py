"""Simplified hydraulic system (paper sec. 4): physics, paper statements, numerics."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from tasks.hydraulics.relief import (
    PAPER_Q_U_CAV_LIMIT,
    ReliefParams,
    calibrate,
    reference_brentq,
    run,
    run_batch,
    stability_ratio,
)
from tasks.params import ParamError

ROOT = Path(__file__).resolve().parents[3]
LPS = 1e-3  # m^3/s per l/s
SOLVERS = ["pseudo_dynamic", "pseudo_transient", "newton_hybr", "newton_lm"]
PAPER_QU = [0.0, 0.5, 2.5, 5.95, 7.0, -0.5, -2.0, -3.0]


def solve(Q_u_lps: float, **kw) -> dict:
    r = run(ReliefParams(Q_u=Q_u_lps * LPS, **kw))
    assert r.status == "ok", r.message
    return r.scalars


def test_calibration_reproduces_defaults() -> None:
    p = ReliefParams()
    cal = calibrate(p_S=p.p_S, p_R=p.p_R, p_vap=p.p_vap, p_set=p.p_set, rho=p.rho,
                    Cd_vlp=p.Cd_vlp, Phi_vlp=p.Phi_vlp, A_vlp=p.A_vlp)
    for k, v in cal.items():
        assert getattr(p, k) == pytest.approx(v, rel=1e-5), k
    assert abs(p.FRV0 - p.A_vlp * (20e6 - 1e5)) <= 1e-9


@pytest.mark.parametrize("solver", SOLVERS)
@pytest.mark.parametrize("q", PAPER_QU)
def test_flow_balance(solver: str, q: float) -> None:
    p = ReliefParams(Q_u=q * LPS, solver=solver)
    r = run(p)
    assert r.status == "ok", r.message
    s = r.scalars
    # node C1 continuity with the delivered user flow (= Q_u unless cavitating)
    assert abs(s["Q_st"] - s["Q_u_delivered"] - s["Q_vlp"]) <= p.ftol
    assert r.residual <= p.ftol
    assert s["p_C1"] >= p.p_vap


def test_agrees_with_brentq_on_fine_grid() -> None:
    qs = np.linspace(-3e-3, 7e-3, 101)
    ps = [ReliefParams(Q_u=float(q)) for q in qs]
    for p, r in zip(ps, run_batch(ps), strict=True):
        assert r.status == "ok", r.message
        ref = reference_brentq(p, xtol=1e-9)
        # 1e-6 relative; 0.1 Pa absolute floor for states resting near p_vap = 1 kPa
        assert abs(r.scalars["p_C1"] - ref) <= 1e-6 * abs(ref) + 0.1, (p.Q_u, ref)


def test_fig3_qu0() -> None:
    s = solve(0.0)
    assert s["p_C1"] == pytest.approx(23e6, rel=0.01)
    assert s["Q_st"] == pytest.approx(1.4e-3, rel=0.01)
    assert s["Q_vlp"] == pytest.approx(s["Q_st"], abs=1e-11)  # all St flow to the VLP
    assert s["p_C1"] < 30e6 and s["vlp_open"]


def test_fig4_qu_half_lowers_pressure_and_relief_flow() -> None:
    s0, s1 = solve(0.0), solve(0.5)
    assert s1["p_C1"] < s0["p_C1"]
    assert s1["Q_vlp"] < s0["Q_vlp"]
    assert s1["Q_st"] > s0["Q_st"]
    assert s1["X_rv"] < s0["X_rv"]
    assert s1["vlp_open"]


def test_fig5_qu_2p5_relief_shut() -> None:
    s = solve(2.5)
    assert s["p_C1"] < 20e6
    assert s["Q_vlp"] == 0.0 and not s["vlp_open"]
    assert s["Q_st"] == pytest.approx(2.5e-3, abs=1e-11)


def test_fig6_cavitation_limit() -> None:
    below = solve(PAPER_Q_U_CAV_LIMIT / LPS * (1 - 1e-3))
    above = solve(PAPER_Q_U_CAV_LIMIT / LPS * (1 + 1e-3))
    assert not below["cavitating"] and below["Q_u_deficit"] == 0.0
    assert above["cavitating"]
    at = solve(5.95)
    assert at["p_C1"] == pytest.approx(1e3, abs=100.0)  # at the vapour pressure


def test_fig7_cavitates_and_reports_deficit() -> None:
    r = run(ReliefParams(Q_u=7e-3))
    s = r.scalars
    assert r.status == "ok" and s["cavitating"] and "cavitation" in r.message
    assert s["p_C1"] == 1e3
    assert s["Q_u_delivered"] == pytest.approx(5.95e-3, rel=1e-4)
    assert s["Q_u_deficit"] == pytest.approx(7e-3 - s["Q_u_delivered"])


def test_fig8_backflow_raises_pressure_lowers_st() -> None:
    s0, sb = solve(0.0), solve(-0.5)
    assert sb["p_C1"] > s0["p_C1"] and sb["Q_vlp"] > s0["Q_vlp"]
    assert sb["Q_st"] < s0["Q_st"]


def test_fig9_10_large_backflow_reverses_st() -> None:
    ps = [solve(q) for q in (-0.5, -1.0, -2.0, -3.0)]
    p_c1 = [s["p_C1"] for s in ps]
    assert np.all(np.diff(p_c1) > 0)  # larger backflow, higher p_C1
    assert ps[2]["p_C1"] < 30e6 and ps[2]["Q_st"] > 0
    assert ps[3]["p_C1"] > 30e6 and ps[3]["Q_st"] < 0 and ps[3]["st_reversed"]


@pytest.mark.parametrize("q", PAPER_QU)
def test_history_monotone(q: float) -> None:
    p = ReliefParams(Q_u=q * LPS)
    assert stability_ratio(p) < 1.0
    r = run(p)
    h = r.series["pressure/p_C1"].values
    d = np.diff(h)
    assert np.all(d >= 0) or np.all(d <= 0)
    assert r.series["pressure/p_C1"].axis == "t"
    assert h[-1] == pytest.approx(r.scalars["p_C1"])
    # the imbalance shrinks monotonically too
    q_st, q_v = r.series["flow"].values.T
    imb = np.abs(q_st - p.Q_u - q_v)
    if not r.scalars["cavitating"]:
        assert np.all(np.diff(imb) <= 1e-18)


def test_stability_limit_documented_value() -> None:
    p = ReliefParams()
    # limit dt < 2 C / L: default dt = 1 ms gives 0.73; 2.73 ms is the bound
    assert stability_ratio(p) == pytest.approx(0.7316, rel=1e-3)
    assert stability_ratio(ReliefParams(dt=2.0 * p.dt)) == pytest.approx(2 * 0.7316, rel=1e-3)


def test_too_large_step_is_reported_not_returned() -> None:
    p = ReliefParams(Q_u=0.0, dt=4e-3, max_steps=2000)  # dt L/C = 2.9 > 2
    r = run(p)
    assert r.status == "not_converged"
    assert "unstable" in r.message and "dt*L/C_C1" in r.message
    assert r.residual > p.ftol
    p = ReliefParams(Q_u=0.0, dt=1.0, max_steps=2000)  # violently unstable: diverges
    r = run(p)
    assert r.status == "not_converged" and "unstable" in r.message


def test_step_below_limit_converges_near_limit() -> None:
    r = run(ReliefParams(Q_u=0.0, dt=2.5e-3))  # ratio 1.83: oscillating but convergent
    assert r.status == "ok"
    h = np.diff(r.series["pressure/p_C1"].values)
    assert np.any(np.sign(h[1:]) != np.sign(h[:-1]))  # overshoot above the monotone limit


def test_solvers_agree() -> None:
    for q in PAPER_QU:
        vals = [solve(q, solver=s)["p_C1"] for s in SOLVERS]
        assert np.ptp(vals) <= 1e-6 * abs(vals[0]) + 0.1, (q, vals)


def test_bad_input_rejected() -> None:
    with pytest.raises(ParamError, match="Q_u"):
        ReliefParams.from_mapping({"Q_u": 1.0})
    with pytest.raises(ParamError, match="p_set"):
        ReliefParams.from_mapping({"p_set": 5e4})
    with pytest.raises(ParamError, match="solver"):
        ReliefParams.from_mapping({"solver": "bisection"})


def test_deterministic() -> None:
    a, b = run(ReliefParams(Q_u=1e-3)), run(ReliefParams(Q_u=1e-3))
    assert a.scalars == b.scalars
    assert np.array_equal(a.series["pressure/p_C1"].values, b.series["pressure/p_C1"].values)
