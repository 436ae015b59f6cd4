"""A case's references computed beside its solve in a side worker (tasks/orbit/aside.py):
the same result bits as computed in place, and a worker that dies costs nothing but time."""

from __future__ import annotations

import math
import os

import pytest

from tasks.orbit import aside
from tasks.orbit.aside import Aside, Piece, warm
from tasks.orbit.task import OrbitParams, run
from tasks.result import RunContext

BESIDE = RunContext(inner_n_jobs=2, inner_prefer="processes")


@pytest.fixture(scope="module")
def side_worker() -> None:
    """One warm side worker (it imports numpy, scipy, numba and the task: ~1-3 s)."""
    assert warm(1, timeout_s=120.0), "the side worker did not start within 120 s"


def _same(a: object, b: object) -> bool:
    return a == b or (isinstance(a, float) and isinstance(b, float)
                      and math.isnan(a) and math.isnan(b))


CASES = {"nonlinear": dict(model="nonlinear", n_phases=8, n_elements=2, rk4_steps=8),
         "nonlinear_active": dict(model="nonlinear", n_phases=8, n_elements=2, rk4_steps=8,
                                  incl1_deg=35.0),
         "j2": dict(model="nonlinear", j2=True, n_phases=4, rk4_steps=8),
         "two_periods": dict(model="nonlinear", n_phases=8, revolutions=2.0),
         "eccentric": dict(model="nonlinear", ref_e=0.7, ref_a_m=26570e3, n_phases=8,
                           rk4_steps=32)}


@pytest.mark.parametrize("name", list(CASES))
def test_references_beside_the_solve_have_the_bits_of_references_here(
        name: str, side_worker: None) -> None:
    """Every scalar, the status, message, iterations, integration count and residual of a
    case whose references a side worker computed equal those of the case computed in one
    process (the segment mode's label aside: 2 inner workers may pick threads)."""
    p = OrbitParams(**CASES[name])
    here = run(p, RunContext(inner_n_jobs=2))  # threads preferred: no side worker
    before = aside.remote_pieces
    there = run(p, BESIDE)
    assert aside.remote_pieces == before + 1  # the side worker did compute them
    assert there.status in ("ok", "infeasible", "not_converged")
    assert (there.status, there.message, there.iterations, there.nfev, there.residual) == \
        (here.status, here.message, here.iterations, here.nfev, here.residual)
    assert set(there.scalars) == set(here.scalars)
    diff = {k: (v, here.scalars[k]) for k, v in there.scalars.items()
            if not _same(v, here.scalars[k])}
    assert diff == {}


def test_one_inner_worker_or_threads_compute_every_piece_in_place() -> None:
    """Without a second worker that may be a process, a piece is computed at once, here."""
    for ctx in (RunContext(), RunContext(inner_n_jobs=2),
                RunContext(inner_n_jobs=1, inner_prefer="processes")):
        calls: list[int] = []
        piece = Piece(lambda calls=calls: calls.append(1) or 42, Aside(ctx).start(os.getpid))
        assert calls == [1] and not piece.pending
        assert piece.result() == 42 and not piece.remote and calls == [1]


def _die() -> int:
    os._exit(3)


def test_a_side_worker_that_dies_costs_the_piece_its_place_not_its_value(
        side_worker: None) -> None:
    """A worker killed under a piece: the piece is computed here (same value), and the next
    case warms a new worker and uses it."""
    piece = Piece(lambda: 7, Aside(BESIDE).start(_die))
    assert piece.pending
    assert piece.result() == 7 and not piece.remote
    assert warm(1, timeout_s=120.0)
    again = Piece(lambda: -1, Aside(BESIDE).start(os.getpid))
    assert again.result() != os.getpid() and again.remote  # a worker process's pid


def test_a_side_worker_ends_within_seconds_of_its_callers_kill(tmp_path) -> None:  # noqa: ANN001
    """kill -9 of the process that started a side worker: the worker notices its parent's
    death and exits within a few seconds (not at its 300 s idle timeout)."""
    import signal
    import subprocess
    import sys
    import time
    from pathlib import Path

    root = Path(__file__).resolve().parents[3]
    code = ("import os, sys, time\n"
            "from tasks.orbit.aside import Aside, Piece, warm\n"
            "from tasks.result import RunContext\n"
            "assert warm(1, 120.0)\n"
            "piece = Piece(lambda: -1, Aside(RunContext(inner_n_jobs=2, "
            "inner_prefer='processes')).start(os.getpid))\n"
            "print(piece.result(), flush=True)\n"
            "time.sleep(600)\n")
    caller = subprocess.Popen([sys.executable, "-c", code], cwd=root, stdout=subprocess.PIPE,
                              text=True)
    try:
        worker = int(caller.stdout.readline())
        assert worker > 0 and worker != caller.pid
        os.kill(worker, 0)  # alive
    finally:
        caller.send_signal(signal.SIGKILL)
        caller.wait()
    end = time.monotonic() + 5.0
    while time.monotonic() < end:
        try:
            os.kill(worker, 0)
        except ProcessLookupError:
            return
        time.sleep(0.1)
    os.kill(worker, signal.SIGKILL)
    pytest.fail(f"side worker {worker} still running 5 s after its caller's kill -9")


def test_linear_models_compute_their_references_in_place(side_worker: None) -> None:
    """On CW and LTV a side worker would rebuild the whole problem for little: not used."""
    before = aside.remote_pieces
    for kw in (dict(n_phases=4), dict(model="ltv", ref_e=0.7, ref_a_m=26570e3, n_phases=4)):
        run(OrbitParams(**kw), BESIDE)
    assert aside.remote_pieces == before
