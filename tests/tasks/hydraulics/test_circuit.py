"""Five-capacity circuit (paper sec. 5): figure cases, continuity, Jacobian, solvers, batch."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from scipy.optimize import brentq

from tasks.hydraulics.circuit import FLOWS, NODES, CircuitBatch, CircuitParams, run, run_batch
from tasks.hydraulics.elements import relief_valve
from tasks.params import ParamError

ROOT = Path(__file__).resolve().parents[3]
XSVM = CircuitParams().XSVM
FIG_CASES = {  # label: (Q_n1, XSV, a_St)
    "fig14-15": (1e-3, 0.0, 0.0),
    "fig16-17": (1e-3, XSVM, 0.0),
    "fig18-19": (1e-3, 0.0, 1.0),
    "fig20-21": (1e-3, XSVM, 1.0),
    "fig22-23": (2e-3, XSVM, 1.0),
}
SOLVERS = ["pseudo_dynamic", "pseudo_transient", "newton_hybr", "newton_lm"]


CENTRED_C = {"c_A": 1e-13, "c_B": 1e-13}  # A, B capacities for XSV = 0 (paper study)


def _params(label: str, solver: str = "pseudo_transient", **kw) -> CircuitParams:
    q, x, a = FIG_CASES[label]
    if x == 0.0:
        kw = {**CENTRED_C, **kw}
    return CircuitParams(Q_n1=q, XSV=x, a_St=a, solver=solver, **kw)


@pytest.fixture(scope="module")
def fig() -> dict:
    """The five figure cases with every solver, pseudo_dynamic as one batch."""
    out: dict = {}
    labels = list(FIG_CASES)
    pd = run_batch([_params(k, "pseudo_dynamic") for k in labels])
    for k, r in zip(labels, pd, strict=True):
        out[(k, "pseudo_dynamic")] = r
    for s in SOLVERS[1:]:
        for k in labels:
            out[(k, s)] = run(_params(k, s))
    return out


def test_calibrated_values() -> None:
    p = CircuitParams()
    # RQ2 setting: dp_SM = p_svp at 1.1 l/s
    q = 1.1e-3
    assert p.RL_sm * q + p.RQ_sm * q * q == pytest.approx(p.p_svp, rel=1e-5)
    # SV fully open: 0.6 l/s with a quarter of 20 MPa on each edge, half on the A-B line
    a_edge = p.Cd * p.W_sv * p.XSVM
    assert a_edge * np.sqrt(2 * 5e6 / p.rho) == pytest.approx(0.6e-3, rel=3e-3)
    assert p.R_ab * 0.6e-3 == pytest.approx(10e6, rel=1e-3)
    # SVP proportional band 0.5 MPa
    assert p.AR_svp * 0.5e6 / p.Ksvp == pytest.approx(p.Xsvpm)


@pytest.mark.parametrize("xsv", [-3e-4, 0.0, 2e-4, 5e-4])
def test_analytic_jacobian_matches_finite_differences(xsv: float) -> None:
    p = CircuitParams(Q_n1=1e-3, XSV=xsv, a_St=0.7)
    a = CircuitBatch([p])
    idx = np.array([0])
    x = np.array([[21e6, 19.6e6, 9e6, 10e6, 4e6]])  # VLP regulating, SVP regulating
    J = a.jac(x, idx)[0]
    Jf = np.zeros((5, 5))
    for j in range(5):
        h = 1e-7 * x[0, j]
        xp, xm = x.copy(), x.copy()
        xp[0, j] += h
        xm[0, j] -= h
        Jf[:, j] = (a.model(xp, idx)[0][0] - a.model(xm, idx)[0][0]) / (2 * h)
    assert np.max(np.abs(J - Jf)) <= 1e-6 * np.max(np.abs(J))
    assert a.elements(x)["X_svp"][0] > 0 and a.elements(x)["X_rv"][0] > 0


@pytest.mark.parametrize("solver", SOLVERS)
@pytest.mark.parametrize("label", list(FIG_CASES))
def test_continuity_every_node(fig: dict, label: str, solver: str) -> None:
    r = fig[(label, solver)]
    assert r.status == "ok", r.message
    s = r.scalars
    p = _params(label)
    for node in ("n1", "2", "n2", "A", "B"):
        assert abs(s[f"imbalance_{node}"]) <= p.ftol, node
    # the balances restated from the flows themselves
    assert abs(p.Q_n1 - s["Q_vlp"] - s["Q_sm"] - s["Q_sa"] - s["Q_sb"]) <= p.ftol
    assert abs(s["Q_sm"] - s["Q_svp"]) <= p.ftol and abs(s["Q_svp"] - s["Q_st"]) <= p.ftol
    # every pressure between p_R and p_n1 (passive network fed at n1)
    for k in NODES:
        assert p.p_R - 1.0 <= s[k] <= s["p_n1"] + 1.0


@pytest.mark.parametrize("label", list(FIG_CASES))
def test_solvers_agree(fig: dict, label: str) -> None:
    ref = fig[(label, "newton_lm")].scalars
    for s in SOLVERS:
        sc = fig[(label, s)].scalars
        for k in NODES:
            # weakly tied nodes (A, B at XSV = 0: leakage only) are pinned by the flow
            # tolerance only to ftol / (2 G_leak) ~ 170 Pa
            assert sc[k] == pytest.approx(ref[k], rel=1e-6, abs=200.0), (s, k)


def test_fig14_15_all_flow_through_vlp(fig: dict) -> None:
    s = fig[("fig14-15", "pseudo_dynamic")].scalars
    p = _params("fig14-15")
    assert s["vlp_open"]
    assert s["Q_st"] == 0.0 and abs(s["Q_sm"]) < 1e-9
    # all of Q_n1 through the VLP but the SV centre leakage, which is below 1 %
    leak = s["Q_sa"] + s["Q_sb"]
    assert abs(s["Q_vlp"] + leak - p.Q_n1) <= p.ftol and leak < 0.01 * p.Q_n1
    assert s["p_n1"] == pytest.approx(s["p_2"], abs=10.0)
    assert s["p_2"] == pytest.approx(s["p_n2"], abs=10.0)

    # p_n1 is the VLP pressure that passes Q_vlp (independent scalar root of the VLP law)
    def g(pp: float) -> float:
        q, _, _ = relief_valve(np.array(pp), p.p_R, p.A_vlp, p.A_vlp * (p.p_set - p.p_R),
                               p.KRV, p.XRVM, p.Cd, p.Phi_vlp, p.rho)
        return float(q) - s["Q_vlp"]

    assert s["p_n1"] == pytest.approx(brentq(g, p.p_set, 2 * p.p_set, xtol=1e-6), rel=1e-6)
    assert p.p_set < s["p_n1"] < 1.2 * p.p_set


def test_fig16_17_sv_open_vlp_still_open(fig: dict) -> None:
    s = fig[("fig16-17", "pseudo_dynamic")].scalars
    p = _params("fig16-17")
    assert s["Q_ab"] > 0.3e-3
    # Q_sa = Q_ab = Q_br up to the leakage of the two closed edges (< 1 %)
    assert abs(s["Q_sa"] - s["Q_ab"] - s["Q_ar"]) <= p.ftol
    assert abs(s["Q_br"] - s["Q_ab"] - s["Q_sb"]) <= p.ftol
    assert s["Q_ar"] < 0.01 * s["Q_ab"] and s["Q_sb"] < 0.01 * s["Q_ab"]
    assert p.Q_n1 == pytest.approx(s["Q_ab"] + s["Q_vlp"], rel=1e-2)
    assert s["vlp_open"] and s["Q_vlp"] > 0.2e-3 and s["Q_st"] == 0.0


def test_fig18_19_st_open_vlp_shut_rq2_idle(fig: dict) -> None:
    s = fig[("fig18-19", "pseudo_dynamic")].scalars
    p = _params("fig18-19")
    assert s["p_n1"] < p.p_set
    assert s["Q_vlp"] == 0.0 and not s["vlp_open"]
    leak = s["Q_sa"] + s["Q_sb"]  # SV centre leakage, below 1 %
    assert abs(s["Q_st"] + leak - p.Q_n1) <= 2 * p.ftol and leak < 0.01 * p.Q_n1
    assert not s["rq2_regulating"] and s["X_svp"] == 0.0
    assert s["p_n1"] - s["p_2"] < p.p_svp  # SM drop below the compensator setting


def test_fig20_21_split_between_sv_and_st(fig: dict) -> None:
    s = fig[("fig20-21", "pseudo_dynamic")].scalars
    p = _params("fig20-21")
    assert s["Q_vlp"] == 0.0 and s["p_n1"] < p.p_set
    assert s["Q_ab"] > 0.1e-3 and s["Q_st"] > 0.1e-3
    assert s["Q_ab"] + s["Q_st"] == pytest.approx(p.Q_n1, rel=1e-2)


def test_fig22_23_vlp_drains_part(fig: dict) -> None:
    s = fig[("fig22-23", "pseudo_dynamic")].scalars
    s1 = fig[("fig20-21", "pseudo_dynamic")].scalars
    p = _params("fig22-23")
    assert s["vlp_open"] and s["Q_vlp"] > 0.02 * p.Q_n1
    assert s["Q_ab"] + s["Q_st"] < p.Q_n1
    assert s["p_n1"] > s1["p_n1"] and s["p_n1"] > p.p_set
    assert s["rq2_regulating"]


def test_series_follow_paper_figures(fig: dict) -> None:
    r = fig[("fig22-23", "pseudo_dynamic")]
    pr, fl = r.series["pressure"], r.series["flow"]
    assert pr.axis == "t" and pr.labels == NODES and fl.labels == FLOWS
    np.testing.assert_allclose(pr.values[-1], [r.scalars[k] for k in NODES])
    assert pr.values[0, 0] == pytest.approx(_params("fig22-23").p_0)


def test_batch_equals_per_case() -> None:
    rng = np.random.default_rng(3)
    ps = [CircuitParams(Q_n1=float(rng.uniform(0.2e-3, 2.5e-3)),
                        XSV=float(rng.uniform(-XSVM, XSVM)), a_St=float(rng.uniform(0, 1)),
                        solver=s, max_steps=1500)
          for s in ("pseudo_dynamic", "pseudo_transient", "newton_lm") for _ in range(3)]
    for p, rb in zip(ps, run_batch(ps), strict=True):
        rs = run(p)
        assert rb.status == rs.status and rb.nfev == rs.nfev
        for k in NODES:
            assert rb.scalars[k] == pytest.approx(rs.scalars[k], rel=1e-12)


@pytest.mark.slow
@pytest.mark.parametrize("a_st", [0.0, 1.0])
def test_centred_valve_with_map_default_capacities(a_st: float) -> None:
    """The map-wide c_A, c_B converge at XSV = 0 too, in ~3e4 steps (slow, nightly)."""
    r = run(CircuitParams(Q_n1=1e-3, XSV=0.0, a_St=a_st))
    ref = run(CircuitParams(Q_n1=1e-3, XSV=0.0, a_St=a_st, solver="newton_lm"))
    assert r.status == "ok" and r.iterations > 10_000
    for k in NODES:
        assert r.scalars[k] == pytest.approx(ref.scalars[k], rel=1e-6, abs=200.0)


def test_bad_input() -> None:
    with pytest.raises(ParamError, match="XSV"):
        CircuitParams.from_mapping({"XSV": 1e-3})  # beyond XSVM = 0.5 mm
    with pytest.raises(ParamError, match="a_St"):
        CircuitParams.from_mapping({"a_St": 1.5})


def test_unstable_step_reported() -> None:
    p = _params("fig20-21", "pseudo_dynamic", dt=0.05, max_steps=3000)
    r = run(p)
    assert r.status == "not_converged" and not r.residual <= p.ftol
    assert "stable below 2" in r.message
    # at the default step the bound holds at every figure solution
    assert run(_params("fig20-21", "pseudo_dynamic")).scalars["gershgorin_ratio"] < 2
