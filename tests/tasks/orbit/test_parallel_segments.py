"""Parallel shooting segments on the nonlinear model (issue 15 item 2): every segment mode
runs the compiled kernel on chunks of elements, and an element's bits do not depend on
the chunk it is in, so the results are bit-identical."""

from __future__ import annotations

import numpy as np
import pytest

from tasks.orbit.dynamics import G0, ReferenceOrbit, cw_relative_orbit_state
from tasks.orbit.task import OrbitParams, run
from tasks.orbit.transcription import (
    AUTO_THREADS_MIN_STEPS,
    BATCH_STAGE_ELEMENTS,
    MIN_BLOCKS,
    THREAD_TASKS,
    ElementIntegrator,
    Grid,
    LinearModel,
    NonlinearRK4,
    ShootingNLP,
    _chunk_task,
    derivative_block,
    resolve_segment_mode,
    rk4_nonlinear,
)
from tasks.result import RunContext

MODES = [("vectorized", 1), ("sequential", 1), ("threads", 2), ("threads", 3),
         ("processes", 2), ("processes", 3), ("auto", 2)]


def _grid(e: float, n_phases: int = 3, n_elements: int = 2, steps: int = 10) -> Grid:
    ref = ReferenceOrbit(7378e3 if e == 0.0 else 26570e3, e)
    return Grid(LinearModel("nonlinear", ref), 0.0, 0.8 * ref.period, n_phases, n_elements,
                2, steps, 4000 * G0, basis="piecewise_linear")


def _nlp(g: Grid, mode: str, n_jobs: int) -> ShootingNLP:
    """The NLP with ``mode`` (worker processes started before it returns)."""
    ref = g.model.ref
    xs = np.array([100, 100, 100, 100 * ref.n, 100 * ref.n, 100 * ref.n, 100.0])
    integ = ElementIntegrator(g, mode=mode, n_jobs=n_jobs, prefer="processes")
    if integ._procs is not None:
        integ._procs.wait_started(60.0)  # else the chunks run here until the workers are up
    x0 = np.r_[cw_relative_orbit_state(ref.n, 100.0, 0.3), 100.0]
    return ShootingNLP(g, integ, x0, np.ones(6), 2e-3, xs, state_var_scale=10.0)


def _point(nlp: ShootingNLP, seed: int = 3) -> np.ndarray:
    rng = np.random.default_rng(seed)
    z = 0.01 * rng.standard_normal(nlp.n)
    z[nlp.nX:] = 0.3 * rng.standard_normal(nlp.nU)
    z[nlp.nX:nlp.nX + 3] = 0.0  # a node without thrust (|u| = 0 in the mass flow)
    z[6:nlp.nX:7] = 1.0 / nlp.state_var_scale
    return z


@pytest.mark.parametrize("e", [0.0, 0.7])
@pytest.mark.parametrize("mode,n_jobs", MODES)
def test_segment_modes_are_bit_identical(mode: str, n_jobs: int, e: float) -> None:
    """6 elements x 10 steps in one call, element by element, in chunks shared out to 2 or
    3 threads, or one chunk per worker process: continuity residuals and Jacobian equal to
    the last bit."""
    g = _grid(e)
    ref = _nlp(g, "vectorized", 1)
    other = _nlp(g, mode, n_jobs)
    expect = {"auto": "vectorized"}.get(mode, mode)
    assert other.integrator.mode_used == expect  # auto: too few steps to split
    for seed in (3, 4):
        z = _point(ref, seed)
        assert np.array_equal(other.eq(z), ref.eq(z))
        assert np.array_equal(other.eq_jac_values(z), ref.eq_jac_values(z))
    if expect in ("threads", "processes"):
        assert other.integrator.parallel_evaluations >= 2  # the chunks were split
        per = THREAD_TASKS if expect == "threads" else 1  # threads: shared out as free
        assert len(other.integrator._chunks) == min(g.K, per * n_jobs)
    if expect == "processes":  # and the workers computed their chunks
        assert other.integrator._procs.sent >= 2


def test_blocked_map_equals_the_stepwise_variational_rk4() -> None:
    """The state pass plus blocks of step derivatives is the RK4 map of eq. 4 and its
    exact derivative, as the stage-by-stage variational equations give it (round-off)."""
    g = _grid(0.7, n_phases=4, steps=9)
    nlp = _nlp(g, "vectorized", 1)
    X, U = nlp.unpack(_point(nlp))
    nm = NonlinearRK4(g.ref_stage, g.cm_stage, g.hs, g.L_stage, g.model.ref.mu,
                      derivative_block(g.K, g.steps))
    Xe, S = nm(X, U, True)
    Xr, Sr = rk4_nonlinear(X, U, g.ref_stage, g.cm_stage, g.hs, g.L_stage, g.model.ref.mu,
                           True)
    np.testing.assert_allclose(Xe, Xr, rtol=1e-13, atol=1e-9)
    scale = np.max(np.abs(Sr), axis=0)
    assert np.all(np.abs(S - Sr) <= 1e-12 * scale + 1e-300)
    assert np.array_equal(nm(X, U, False)[0], Xe)


def test_integration_leaves_its_inputs_alone() -> None:
    """One element at a time (sequential) the transposed start state is a view: the map
    must still copy it before stepping."""
    g = _grid(0.0)
    nlp = _nlp(g, "sequential", 1)
    X, U = nlp.unpack(_point(nlp))
    X_before, U_before = X.copy(), U.copy()
    nlp.integrator(X, U, True)
    assert np.array_equal(X, X_before) and np.array_equal(U, U_before)


def test_worker_task_needs_the_grid_once() -> None:
    """A worker without the chunk's grid answers None (the caller then computes the chunk
    itself); with it, the worker's chunk equals the caller's, bit for bit."""
    g = _grid(0.0)
    nlp = _nlp(g, "processes", 2)
    integ = nlp.integrator
    procs = integ._procs
    X, U = nlp.unpack(_point(nlp))
    Xe, S = integ(X, U, True)
    c = integ._chunks[1]
    token = procs.tokens[0] + "-fresh"
    assert _chunk_task(token, None, X[c], U[c]) is None
    for grid in (procs.grids[0], None):  # sent once, then cached
        Xc, Sc = _chunk_task(token, grid, X[c], U[c])
        assert np.array_equal(Xc, Xe[c]) and np.array_equal(Sc, S[c])


def test_derivative_blocks_follow_the_grid() -> None:
    """~512 element steps per block, at least MIN_BLOCKS blocks when the steps allow."""
    assert derivative_block(64, 40) == 8  # the case: 5 blocks
    for K, S in ((64, 40), (6, 10), (1, 200), (300, 3), (8, 4)):
        b = derivative_block(K, S)
        assert 1 <= b <= S
        assert b * K <= BATCH_STAGE_ELEMENTS or b == 1
        assert -(-S // b) >= min(S, MIN_BLOCKS)


def test_auto_picks_threads_on_big_nonlinear_grids() -> None:
    """The kernel releases the GIL and threads hand over no data: auto runs threads from
    AUTO_THREADS_MIN_STEPS element steps with two workers, wherever processes are allowed."""
    n = AUTO_THREADS_MIN_STEPS
    assert resolve_segment_mode("auto", True, 2, n, "processes") == "threads"
    assert resolve_segment_mode("auto", True, 2, n, "threads") == "threads"
    assert resolve_segment_mode("auto", True, 2, n - 1, "threads") == "vectorized"
    assert resolve_segment_mode("auto", True, 1, n, "processes") == "vectorized"
    assert resolve_segment_mode("auto", True, 2, 16, "processes") == "vectorized"
    assert resolve_segment_mode("auto", False, 2, 64 * 40, "processes") == "rk4_matrices"
    assert resolve_segment_mode("processes", True, 2, 10, "threads") == "threads"


def test_nonlinear_solve_is_bit_identical_across_segment_modes() -> None:
    """The whole task (linear warm start, barrier, replay) gives the same numbers to the
    last bit with one call, element by element, with threads and with worker processes."""
    kw = dict(model="nonlinear", incl1_deg=35.0, n_phases=8, rk4_steps=16,
              nonlinear_check=False)
    ctxs = {"vectorized": RunContext(), "sequential": RunContext(),
            "threads": RunContext(inner_n_jobs=2),
            "processes": RunContext(inner_n_jobs=2, inner_prefer="processes")}
    out = {k: run(OrbitParams(**kw, segment_mode=k), c) for k, c in ctxs.items()}
    for k, r in out.items():
        assert r.status == "ok", r.message
        assert r.scalars["segment_mode_used"] == k
    ref = out["vectorized"].scalars
    for r in out.values():
        for col in ("J_N2s", "thrust_peak_N", "J_linearisation_rel", "iterations"):
            if col in ref:
                assert r.scalars[col] == ref[col], col
