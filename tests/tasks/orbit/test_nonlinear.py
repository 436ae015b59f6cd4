"""model: nonlinear (issue 15 item 1): eq. 4 transcribed by the same multiple shooting."""

from __future__ import annotations

import numpy as np
import pytest

from tasks.orbit.dynamics import G0, ReferenceOrbit, cw_relative_orbit_state
from tasks.orbit.task import OrbitParams, run
from tasks.orbit.transcription import (
    ElementIntegrator,
    Grid,
    LinearModel,
    RK4Matrices,
    ShootingNLP,
)
from tasks.params import ParamError
from tests.numerics import central_jacobian

FAST = {"n_phases": 4, "n_elements": 2}


def _nlp(e: float, mode: str = "vectorized", n_jobs: int = 1,
         linearised: bool = False) -> ShootingNLP:
    ref = ReferenceOrbit(7378e3 if e == 0.0 else 26570e3, e)
    g = Grid(LinearModel("nonlinear", ref), 0.0, ref.period, 3, 2, 2, 6, 4000 * G0,
             basis="piecewise_linear")
    xs = np.array([100, 100, 100, 100 * ref.n, 100 * ref.n, 100 * ref.n, 100.0])
    integ = ElementIntegrator(g, mode=mode, n_jobs=n_jobs, linearised=linearised)
    x0 = np.r_[cw_relative_orbit_state(ref.n, 100.0, 0.3), 100.0]
    return ShootingNLP(g, integ, x0, np.ones(6), 2e-3, xs, state_var_scale=10.0)


def _point(nlp: ShootingNLP) -> np.ndarray:
    rng = np.random.default_rng(3)
    z = 0.01 * rng.standard_normal(nlp.n)
    z[nlp.nX:] = 0.3 * rng.standard_normal(nlp.nU)
    z[6:nlp.nX:7] = 1.0 / nlp.state_var_scale
    return z


@pytest.mark.parametrize("e", [0.0, 0.7])
def test_nonlinear_jacobian_matches_central_differences(e: float) -> None:
    nlp = _nlp(e)
    z = _point(nlp)
    Je = nlp.eq_jac(z)
    Jf = central_jacobian(nlp.eq, z)
    assert np.max(np.abs(Je - Jf)) < 1e-6 * np.max(np.abs(Je))


@pytest.mark.parametrize("mode,n_jobs", [("sequential", 1), ("threads", 2), ("threads", 3),
                                         ("processes", 2), ("rk4_matrices", 1), ("auto", 2)])
def test_nonlinear_segment_modes_give_the_same_map(mode: str, n_jobs: int) -> None:
    ref = _nlp(0.0)
    z = _point(ref)
    other = _nlp(0.0, mode=mode, n_jobs=n_jobs)
    if mode == "processes":
        other.integrator.prefer = "processes"
        other.integrator.__post_init__()
        assert other.integrator.mode_used == "processes"
    np.testing.assert_allclose(other.eq(z), ref.eq(z), rtol=1e-13, atol=1e-13)
    np.testing.assert_allclose(other.eq_jac(z), ref.eq_jac(z), rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("e", [0.0, 0.7])
def test_linearised_kernel_equals_the_rk4_matrices(e: float) -> None:
    """The warm start's map (eq. 4 linearised, compiled kernel) is the RK4 that the
    precomputed matrices of the linear models write out: equal to round-off, sensitivities
    included, and its Jacobian matches central differences."""
    nlp = _nlp(e, linearised=True)
    integ, g = nlp.integrator, nlp.grid
    assert integ.mode_used == "vectorized" and integ._kernel_name == "eq4_lin"
    M = RK4Matrices.build(g.A_stage, g.g_stage, g.cm_stage, g.hs, g.L_stage)
    X, U = nlp.unpack(_point(nlp))
    X0 = X[:g.K]
    Xk, Sk = integ(X0, U, True)
    Xm, Sm = M(X0, U, True)
    scale = np.r_[nlp.xs[:6], 1.0]
    np.testing.assert_allclose(Xk / scale, Xm / scale, rtol=0, atol=1e-13)
    np.testing.assert_allclose(Sk, Sm, rtol=0, atol=1e-12 * np.max(np.abs(Sm)))
    assert np.max(np.abs(Xk[:, :6] - X0[:, :6])) > 1e-3  # the elements do move
    z = _point(nlp)
    Je = nlp.eq_jac(z)
    assert np.max(np.abs(Je - central_jacobian(nlp.eq, z))) < 1e-6 * np.max(np.abs(Je))


@pytest.mark.parametrize("mode,n_jobs", [("sequential", 1), ("threads", 2), ("processes", 2)])
def test_linearised_segment_modes_give_the_same_bits(mode: str, n_jobs: int) -> None:
    ref = _nlp(0.7, linearised=True)
    other = _nlp(0.7, mode=mode, n_jobs=n_jobs, linearised=True)
    if mode == "processes":
        other.integrator.prefer = "processes"
        other.integrator.__post_init__()
        assert other.integrator.mode_used == "processes"
    z = _point(ref)
    np.testing.assert_array_equal(other.eq(z), ref.eq(z))
    np.testing.assert_array_equal(other.eq_jac(z), ref.eq_jac(z))


def test_tiny_orbit_nonlinear_optimum_equals_cw() -> None:
    """A 1 m orbit: eq. 4 is CW to ~1e-6, so the optima agree within 1e-4."""
    kw = dict(rho0_m=1.0, rho1_m=1.0, incl1_deg=35.0, **FAST, nonlinear_check=False)
    cw = run(OrbitParams(model="cw", **kw))
    nl = run(OrbitParams(model="nonlinear", **kw))
    assert cw.status == "ok" and nl.status == "ok", nl.message
    assert nl.scalars["J_N2s"] == pytest.approx(cw.scalars["J_N2s"], rel=1e-4)
    assert nl.scalars["J_linearised_N2s"] == pytest.approx(cw.scalars["J_N2s"], rel=1e-9)


def test_nonlinear_control_hits_the_target_when_replayed() -> None:
    """100 m orbit, 0 -> 30 deg: the CW control misses by ~1 cm on eq. 4, ours by the RK4
    error only (DOP853 replay)."""
    cw = run(OrbitParams(model="cw"))
    nl = run(OrbitParams(model="nonlinear"))
    assert nl.status == "ok", nl.message
    assert nl.scalars["nonlinear_miss_m"] <= 0.01
    assert nl.scalars["nonlinear_miss_m"] < 0.2 * cw.scalars["nonlinear_miss_m"]
    assert nl.scalars["thrust_peak_N"] <= 2e-3 * (1 + 1e-6)
    assert abs(nl.scalars["J_linearisation_rel"]) < 1e-3
    assert nl.scalars["segment_mode_used"] == "vectorized"  # auto, one inner worker


def test_nonlinear_rejects_finite_differences() -> None:
    with pytest.raises(ParamError, match="gradient"):
        OrbitParams.from_mapping({"model": "nonlinear", "gradient": "fd"})


def test_nonlinear_replay_miss_falls_with_the_fourth_power_of_the_node_count() -> None:
    """Experiment orbit_nodes: the replay miss is the RK4 error of the transcription, so
    doubling N (4 RK4 steps per element) divides it by ~2^4; the cost converges too."""
    out = {N: run(OrbitParams(model="nonlinear", n_elements=1, n_phases=N)) for N in (8, 16)}
    assert all(r.status == "ok" for r in out.values())
    ratio = out[8].scalars["nonlinear_miss_m"] / out[16].scalars["nonlinear_miss_m"]
    assert 12.0 < ratio < 20.0
    assert out[16].scalars["thrust_peak_linearisation_rel"] == pytest.approx(0.0, abs=1e-4)
    assert out[8].scalars["J_N2s"] == pytest.approx(out[16].scalars["J_N2s"], rel=1e-3)


def test_auto_segment_mode_follows_model_and_grid() -> None:
    """auto: RK4 matrices on linear models; nonlinear: threads only with 2 workers and
    enough RK4 steps to split, else one vectorised batch."""
    from tasks.orbit.transcription import resolve_segment_mode

    assert resolve_segment_mode("auto", False, 2, 10_000) == "rk4_matrices"
    assert resolve_segment_mode("auto", True, 1, 10_000) == "vectorized"
    assert resolve_segment_mode("auto", True, 2, 64 * 160) == "threads"
    assert resolve_segment_mode("auto", True, 2, 64 * 40) == "vectorized"  # whole cases lose
    assert resolve_segment_mode("auto", True, 2, 16 * 4) == "vectorized"
    assert resolve_segment_mode("rk4_matrices", True, 2, 10) == "vectorized"


def test_nonlinear_optimum_is_the_same_in_every_segment_mode() -> None:
    """The whole solve (warm start, barrier, replay) gives the same J, peak and miss
    whichever way the element integrations run (16 phases x 2 elements, 16 RK4 steps:
    auto runs vectorized there, threads with 2 and 3 workers; the sequential and process
    modes are checked on the element map above)."""
    from tasks.result import RunContext

    kw = dict(model="nonlinear", incl1_deg=35.0, n_phases=16, rk4_steps=16)
    out = {}
    for name, mode, ctx in (("auto", "auto", RunContext(inner_n_jobs=2)),
                            ("vectorized", "vectorized", RunContext()),
                            ("threads2", "threads", RunContext(inner_n_jobs=2)),
                            ("threads3", "threads", RunContext(inner_n_jobs=3))):
        out[name] = run(OrbitParams(**kw, segment_mode=mode), ctx)
        assert out[name].status == "ok", out[name].message
    assert out["auto"].scalars["segment_mode_used"] == "vectorized"
    assert out["threads2"].scalars["segment_mode_used"] == "threads"
    ref = out["vectorized"].scalars
    for mode, r in out.items():  # the compiled kernel: the same bits in every mode
        for col in ("J_N2s", "thrust_peak_N", "J_linearisation_rel", "nonlinear_miss_m"):
            assert r.scalars[col] == ref[col], (mode, col)
