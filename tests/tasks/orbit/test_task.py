"""orbit_transfer task: analytic optimum, active limit, infeasibility, barrier path, configs."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import yaml

from tasks.orbit.dynamics import G0, ReferenceOrbit
from tasks.orbit.task import TASK, OrbitParams, run
from tasks.params import ParamError
from tasks.registry import get
from tests.confread import study_task

ROOT = Path(__file__).resolve().parents[3]
FAST = {"n_phases": 4, "n_elements": 2, "nonlinear_check": False}


@pytest.fixture(scope="module")
def inactive():  # noqa: ANN201
    """Circular, 100 m orbit tilted 0 -> 30 deg in one period: unconstrained peak 1.82 mN."""
    return run(OrbitParams(**FAST))


@pytest.fixture(scope="module")
def active():  # noqa: ANN201
    """Tilt 0 -> 35 deg: the unconstrained optimum needs 2.2 mN, so the 2 mN limit binds."""
    return run(OrbitParams(**FAST, incl1_deg=35.0, initial_guess="unconstrained"))


def test_registry() -> None:
    assert get("orbit_transfer") is TASK


def test_bad_input_is_rejected_with_field_names() -> None:
    with pytest.raises(ParamError, match="barrier_b"):
        OrbitParams.from_mapping({"barrier_b": 0.2})  # eq. 33: 0.25 < b < 1
    with pytest.raises(ParamError, match="ref_e"):
        OrbitParams.from_mapping({"model": "cw", "ref_e": 0.1})
    with pytest.raises(ParamError, match="start_point_m"):
        OrbitParams.from_mapping({"start_point_m": [0.0, 2e4, 0.0]})
    with pytest.raises(ParamError, match="thrust_max_N"):
        OrbitParams.from_mapping({"thrust_max_N": -1.0})


def test_inactive_limit_matches_gramian_optimum(inactive) -> None:  # noqa: ANN001
    s = inactive.scalars
    assert inactive.status == "ok", inactive.message
    assert s["thrust_limit_active"] is False
    assert s["J_N2s"] == pytest.approx(s["J_gramian_N2s"], rel=5e-3)  # issue: within 0.5 %
    assert s["J_N2s"] >= s["J_gramian_N2s"] * (1 - 1e-9)  # discrete controls: never below
    assert s["thrust_peak_gramian_N"] == pytest.approx(1.8e-3, rel=0.03)  # issue figure
    assert s["max_defect"] <= 1e-8
    assert s["max_continuity_defect"] <= 1e-8


def test_active_limit_is_respected_and_costs_more(active) -> None:  # noqa: ANN001
    s = active.scalars
    assert active.status == "ok", active.message
    assert s["thrust_peak_gramian_N"] > 2.1e-3  # the unconstrained optimum would violate
    assert s["thrust_limit_active"] is True
    assert s["thrust_peak_N"] <= 2e-3 * (1 + 1e-6)  # every control node
    assert s["J_N2s"] > s["J_gramian_N2s"] * (1 + 1e-3)
    assert s["J_N2s"] > s["J_unconstrained_N2s"]
    assert s["max_defect"] <= 1e-8


def test_infeasible_initial_guess_goes_through_modified_barrier(active) -> None:  # noqa: ANN001
    """Start at the unconstrained optimum (violates 2 mN): eq. 32 first, then eq. 31."""
    log = active.series["solver/mu"].values  # one entry per outer iteration
    viol = active.series["solver/max_violation"].values
    assert len(log) == active.scalars["outer_iterations"]
    assert viol[-1] == 0.0
    kind = active.series["solver/log_barrier"].values
    assert kind[0] == 0.0 and kind[-1] == 1.0  # eq. 32 first (infeasible start), then eq. 31
    ref = run(OrbitParams(**FAST, incl1_deg=35.0, initial_guess="blend"))
    assert ref.status == "ok"
    assert active.scalars["J_N2s"] == pytest.approx(ref.scalars["J_N2s"], rel=1e-5)
    # barrier weight falls by b per feasible outer iteration (eq. 33)
    ratios = log[1:] / log[:-1]
    assert np.all((ratios <= 1 / 0.3 + 1e-9) & (ratios > 0))
    assert log[-1] == pytest.approx(1e-7)


def test_impossible_transfer_is_reported_infeasible() -> None:
    """0 -> 60 deg tilt of a 100 m orbit in one period with 2 mN cannot be done.

    Proof: z is a harmonic oscillator; its amplitude A obeys |dA/dt| <= |a_z| / n, so
    A(T) <= U_max T / (m_min n) = 127 m < 100 tan 60 deg = 173 m.
    """
    ref = ReferenceOrbit(7378.0e3, 0.0)
    bound = 2e-3 * ref.period / (99.99 * ref.n)
    assert bound < 100.0 * math.tan(math.radians(60.0))
    r = run(OrbitParams(**FAST, incl1_deg=60.0, barrier_mu_max=10.0))
    assert r.status == "infeasible", r.message
    assert r.scalars["best_violation_rel"] > 0.0
    assert "infeasible" in r.message


def test_series_and_mass_balance(inactive) -> None:  # noqa: ANN001
    se = inactive.series
    traj = se["trajectory/relative"]
    assert traj.kind == "points3d" and traj.values.shape[1] == 3
    np.testing.assert_allclose(traj.values[0], [100.0, 0.0, 0.0], atol=1e-9)
    thr = se["thrust/u"]
    assert thr.labels == ("u_x", "u_y", "u_z", "|u|", "U_max")
    assert se["solver/cost"].axis == "iteration"
    m = se["mass/m"].values
    assert m[0] == 100.0 and np.all(np.diff(m) <= 0.0)
    # rocket equation consistency (eq. 14-15): dv from propellant vs int |u|/m dt
    s = inactive.scalars
    t = thr.x
    dv = np.trapezoid(thr.values[:, 3] / 100.0, t)
    assert s["delta_v_mps"] == pytest.approx(dv, rel=1e-3)
    assert s["propellant_kg"] == pytest.approx(100 * (1 - math.exp(-dv / (4000 * G0))),
                                               rel=1e-3)


def test_deterministic() -> None:
    a = run(OrbitParams(**FAST, incl1_deg=20.0))
    b = run(OrbitParams(**FAST, incl1_deg=20.0))
    assert a.scalars == b.scalars


def test_eccentric_transfer_rk4_order_and_linearisation_error() -> None:
    """Replaying the optimal control through scipy (time domain) converges at 4th order."""
    out = {}
    for steps in (8, 16):
        r = run(OrbitParams(model="ltv", ref_a_m=26570e3, ref_e=0.7, n_phases=4, n_elements=2,
                            rk4_steps=steps))
        assert r.status == "ok", r.message
        assert r.scalars["max_defect"] <= 1e-8
        assert r.scalars["thrust_peak_N"] < 2e-3
        out[steps] = r.scalars
    ratio = out[8]["linear_miss_m"] / out[16]["linear_miss_m"]
    assert 12.0 < ratio < 20.0  # RK4 in true anomaly: error ~ h^4
    assert out[16]["linear_miss_m"] < 0.05
    # the full nonlinear model of eq. 4 misses by more (linearisation), < 1 % of 100 m
    assert out[16]["linear_miss_m"] < out[16]["nonlinear_miss_m"] < 1.0
    assert out[16]["J_N2s"] == pytest.approx(out[8]["J_N2s"], rel=1e-3)


def test_paper_claim_hundreds_of_variables() -> None:
    p = OrbitParams()
    n = p.n_phases * p.n_elements * (7 + 3 * p.control_nodes)
    assert 100 <= n < 1000


def test_ipopt_peer_gives_the_same_optimum(active) -> None:  # noqa: ANN001
    pytest.importorskip("casadi")
    r = run(OrbitParams(**FAST, incl1_deg=35.0, nlp_solver="ipopt_peer"))
    assert r.status == "ok", r.message
    assert r.scalars["J_N2s"] == pytest.approx(active.scalars["J_N2s"], rel=1e-4)
    assert r.scalars["thrust_peak_N"] <= 2e-3 * (1 + 1e-6)


@pytest.mark.parametrize("name", ["orbit_transfer_paper", "orbit_paper_full", "orbit_nodes",
                                  "orbit_order", "orbit_thrust_limit", "nightly_orbit"])
def test_study_cases_validate(name: str) -> None:
    """Every case of the orbit studies is a valid OrbitParams; paper rows name real cases."""
    study = yaml.safe_load((ROOT / f"conf/study/{name}.yaml").read_text())
    assert study_task(study) == "orbit_transfer"
    base = study.get("params") or {}
    labels = set()
    for case in study.get("cases", []):
        c = dict(case)
        labels.add(c.pop("label"))
        sub = c.pop("grid", {})
        for key, values in (sub or {"_": [None]}).items():
            for v in values:
                over = {**base, **c, **({} if key == "_" else {key: v})}
                OrbitParams.from_mapping(over)
    for key, values in (study.get("grid") or {}).items():
        for v in values:
            OrbitParams.from_mapping({**base, key: v})
    for row in study.get("paper", []):
        assert row["case"] in labels
        # issue 13: every row says what kind of agreement it is; the paper prints no numbers
        assert row.get("kind") in ("prediction", "calibrated", "by_construction", "qualitative")
        assert row.get("source")
        if row["kind"] == "prediction":
            assert row.get("rtol", 0.0) <= 0.25


def test_fd_gradients_and_parallel_segments_reach_the_same_optimum(inactive) -> None:  # noqa: ANN001
    from tasks.result import RunContext

    J = inactive.scalars["J_N2s"]
    fd = run(OrbitParams(**FAST, gradient="fd"))
    assert fd.status == "ok", fd.message
    assert fd.scalars["J_N2s"] == pytest.approx(J, rel=1e-6)
    th = run(OrbitParams(**FAST, segment_mode="threads"), RunContext(inner_n_jobs=2))
    assert th.scalars["J_N2s"] == pytest.approx(J, rel=1e-12)
    # processes requested inside a thread-only context fall back to threads, and say so
    pr = run(OrbitParams(**FAST, segment_mode="processes"),
             RunContext(inner_n_jobs=2, inner_prefer="threads"))
    assert "ran as threads" in pr.message
    assert pr.scalars["J_N2s"] == pytest.approx(J, rel=1e-12)


@pytest.mark.parametrize("engine", ["slsqp", "trust-constr"])
def test_scipy_sqp_engines_agree_with_newton(active, engine: str) -> None:  # noqa: ANN001
    r = run(OrbitParams(**FAST, incl1_deg=35.0, sqp_engine=engine,
                        initial_guess="unconstrained"))
    assert active.scalars["sqp_engine_used"] == "newton"
    assert r.status == "ok", r.message
    assert r.scalars["sqp_engine_used"] == engine
    assert r.scalars["J_N2s"] == pytest.approx(active.scalars["J_N2s"], rel=1e-6)
    assert r.scalars["thrust_peak_N"] <= 2e-3 * (1 + 1e-6)
    assert r.scalars["max_defect"] <= 1e-8


def test_min_peak_thrust_matches_closed_forms() -> None:
    """Smallest peak of any control (dual problem) against two bang-bang closed forms."""
    from scipy.special import ellipe

    ref = ReferenceOrbit(7378.0e3, 0.0)
    # out of plane, z'' = -n^2 z + a: amplitude 0 -> 100 m (tilt 0 -> 45 deg) in one period
    tilt = run(OrbitParams(**FAST, incl1_deg=45.0)).scalars
    U_z = 100.0 * 100.0 * ref.n * math.pi / (2.0 * ref.period)
    assert tilt["thrust_peak_min_N"] == pytest.approx(U_z, rel=1e-4)
    # in plane, rho 10 -> 100 m in four periods: |d rho/dt| <= a sqrt(1 + 3 cos^2) / n
    grow = run(OrbitParams(**FAST, rho0_m=10.0, incl1_deg=0.0, revolutions=4.0)).scalars
    mean_gain = 4.0 / math.pi * ellipe(0.75)  # period mean of sqrt(1 + 3 cos^2)
    U_rho = 100.0 * 90.0 * ref.n / (4.0 * ref.period * mean_gain)
    assert grow["thrust_peak_min_N"] == pytest.approx(U_rho, rel=1e-4)
    assert grow["thrust_peak_min_N"] > 0.17e-3 * 1.3  # the 0.17 mN cannot be done
    for s in (tilt, grow):  # the minimum-energy optimum is one control: never below U*
        assert s["thrust_peak_min_N"] <= s["thrust_peak_unconstrained_N"] * (1 + 1e-9)


@pytest.mark.parametrize("factor,status", [(0.99, "infeasible"), (1.01, "ok")])
def test_feasibility_boundary_matches_the_dual_bound(factor: float, status: str) -> None:
    """The barrier (with its restoration phase) finds the transfer possible iff U > U*."""
    U_star = run(OrbitParams(**FAST, incl1_deg=45.0)).scalars["thrust_peak_min_N"]
    r = run(OrbitParams(**FAST, incl1_deg=45.0, thrust_max_N=factor * U_star))
    assert r.status == status, r.message
    s = r.scalars
    assert (s["thrust_margin_rel"] > 0) == (status == "ok")
    if status == "ok":
        assert s["thrust_peak_N"] <= factor * U_star * (1 + 1e-6)
        assert s["max_defect"] <= 1e-8
    else:
        assert "any control needs a peak of at least U*" in r.message
