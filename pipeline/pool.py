"""The process pool that runs cases: per-case time limits, worker loss as a case failure.

Built on ``pebble.ProcessPool`` (one task per worker at a time, a per-task timeout that
terminates the worker and starts a new one, a dead worker failing only the task it held).
:func:`run_units` consumes work units (lists of cases) from an iterator, keeps at most
``window`` (default 2 x workers) of them in flight, and yields each unit's finished rows
as it completes, in completion order. Policy (also in the README):

- **time limit**: a unit of k cases with limits runs with a limit of the sum of their
  limits (s); a single case past its limit ends ``timeout``, with the limit in its
  message; the worker is terminated (SIGTERM, then SIGKILL after 3 s: a worker stuck in
  compiled code is killed too) and replaced. A timeout is not retried in the same run
  (``retry=[timeout]`` recomputes it in a later run).
- **worker loss**: a single case whose worker dies is run once more on a fresh worker; if
  that worker dies too, the case is ``failed`` with "worker died (signal SIGKILL)" (or the
  exit code). A lost pool (pebble's BrokenProcessPool) is restarted and counts as a worker
  death for every unit it held.
- **batches** (vectorised mode): a batch that times out or loses its worker is split into
  single cases, each run again with its own limit, so only the guilty case gets the status.

Workers are forked by the fork server, which :func:`prestart` starts early (``python -m
pipeline`` at entry, :func:`pipeline.execute.execute` before it reads the stored
statuses) so that it imports numpy, the pipeline and the run's task modules once while
the main process composes the config; ``spawn`` where forkserver does not exist. They ignore
SIGINT (Ctrl-C stops the run from the main process) and die with the main process: on
Linux through ``PR_SET_PDEATHSIG`` (SIGKILL when their parent, the fork server, exits,
which it does when the main process dies), everywhere through a watchdog thread that
polls the parent and the main process every :data:`WATCHDOG_S` s.
"""

from __future__ import annotations

import contextlib
import ctypes
import multiprocessing
import os
import signal
import sys
import threading
import time
from collections import deque
from collections.abc import Callable, Iterable, Iterator, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, wait
from concurrent.futures import TimeoutError as FutureTimeout
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass
from typing import Any

from pebble import ProcessExpired, ProcessPool

from pipeline import backends
from pipeline.backends import BackendError, pid_alive

WATCHDOG_S = 0.5
"""How often (s) a worker checks that the main process still lives."""
PR_SET_PDEATHSIG = 1  # linux/prctl.h
MAX_RESTARTS = 5
"""Pool restarts in a row without a finished unit before the run stops with PoolError."""


class PoolError(BackendError):
    """The worker pool cannot be kept running (it breaks again and again)."""

# (case, status, message, started (epoch s), wall (s)) -> one finished row
FailRow = Callable[[Any, str, str, float, float], Any]


def start_method() -> str:
    """``forkserver`` where it exists (fast, fork-safe), else ``spawn``."""
    return "forkserver" if "forkserver" in multiprocessing.get_all_start_methods() else "spawn"


BASE_PRELOAD = ("__main__", "numpy", "pipeline.execute")
"""What the fork server imports before it forks any worker (then every worker and
replacement starts with them imported); :func:`prestart` adds the run's task modules."""
_preload: list[str] = list(BASE_PRELOAD)
_preload_lock = threading.Lock()


def _context(modules: Sequence[str] = ()) -> Any:
    ctx = multiprocessing.get_context(start_method())
    if start_method() == "forkserver":
        with _preload_lock:  # only read when the server starts (the first pool, or prestart)
            _preload.extend(m for m in modules if m not in _preload)
            ctx.set_forkserver_preload(list(_preload))
    return ctx


def prestart(modules: Sequence[str] = ()) -> bool:
    """Start the fork server now, in the background, so that the workers of later pools
    fork from it warm: it imports :data:`BASE_PRELOAD` and ``modules`` (e.g. the run's
    task modules) once, while this process goes on (composing the config, expanding the
    sweep). The thread-count variables are set first (:func:`pipeline.backends.pin_env`,
    in this process too, which pins its own BLAS pools when it solves a case anyway), so
    the server's BLAS pools start with one thread. No effect where there is no fork
    server, or once it runs (modules it did not import are then imported by each
    worker's warm-up); True if started here.
    """
    if start_method() != "forkserver":
        return False
    from multiprocessing import forkserver

    server = forkserver._forkserver  # the process-wide server that the context uses
    before = server._forkserver_pid
    backends.pin_env()
    _context(modules)
    server.ensure_running()  # (re)spawns a server that is not running; returns before
    return server._forkserver_pid != before  # its imports finish


def _die_with_parent() -> None:
    """Ask Linux to SIGKILL this process when its parent exits (no-op elsewhere)."""
    if not sys.platform.startswith("linux"):
        return
    with contextlib.suppress(OSError, AttributeError):
        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0)


def _watchdog(main_pid: int, parent: int) -> None:
    while True:
        time.sleep(WATCHDOG_S)
        if os.getppid() != parent or not pid_alive(main_pid):
            os._exit(70)  # orphaned: the run this worker served is gone


def init_worker(main_pid: int, setup: Callable[..., Any] | None = None,
                setup_args: tuple = ()) -> None:
    """Worker initializer: die with the main process, run ``setup`` (warm-up before any
    time limit starts), pin BLAS threads."""
    parent = os.getppid()
    _die_with_parent()
    if os.getppid() != parent or not pid_alive(main_pid):  # died before prctl took effect
        os._exit(70)
    threading.Thread(target=_watchdog, args=(main_pid, parent), daemon=True,
                     name="mechsweep-watchdog").start()
    if setup is not None:  # a failing warm-up shows when the case runs, as its failure;
        with contextlib.suppress(Exception):  # a worker dying here would be respawned
            setup(*setup_args)
    backends.pin_threads()


def death_text(exitcode: int | None) -> str:
    """'signal SIGKILL' or 'exit code 3' from a process exit code."""
    if exitcode is None:
        return "unknown cause"
    if exitcode < 0:
        try:
            return f"signal {signal.Signals(-exitcode).name}"
        except ValueError:
            return f"signal {-exitcode}"
    return f"exit code {exitcode}"


@dataclass
class _Job:
    cases: list[Any]
    limit: float | None
    attempt: int = 0
    submitted: float = 0.0


def _limit(cases: Sequence[Any], limit_of: Callable[[Any], float | None]) -> float | None:
    limits = [limit_of(c) for c in cases]
    return None if any(t is None for t in limits) else float(sum(limits))  # type: ignore[arg-type]


def run_units(units: Iterable[list[Any]], work: Callable[..., list[Any]], args: tuple,
              n_workers: int, limit_of: Callable[[Any], float | None], fail_row: FailRow,
              window: int | None = None, setup: Callable[..., Any] | None = None,
              setup_args: tuple = ()) -> Iterator[list[Any]]:
    """Run ``work(unit, *args)`` for every unit in a pool of ``n_workers`` processes.

    Yields each unit's list of finished rows (``work``'s return value), or for a case that
    timed out or whose worker died twice, ``[fail_row(case, status, message, started,
    wall)]``. ``limit_of(case)`` is the case's time limit in s (None: no limit).
    ``setup(*setup_args)`` runs once in each new worker before it takes a unit.
    Closing the generator (or an exception in the consumer) stops the pool.
    """
    run = _PoolRun(iter(units), work, args, n_workers, limit_of, fail_row,
                   max(1, window or 2 * n_workers), (setup, setup_args))
    try:
        yield from run.loop()
    finally:
        _stop(run.pool)


class _PoolRun:
    """The state of one :func:`run_units` call: the source, the retry queue, the futures."""

    def __init__(self, source: Iterator[list[Any]], work: Callable[..., list[Any]],
                 args: tuple, n_workers: int, limit_of: Callable[[Any], float | None],
                 fail_row: FailRow, window: int,
                 setup: tuple[Callable[..., Any] | None, tuple]) -> None:
        self.source, self.work, self.args = source, work, args
        self.n_workers, self.limit_of, self.fail_row = n_workers, limit_of, fail_row
        self.window, self.setup = window, setup
        self.retry: deque[_Job] = deque()
        self.pending: dict[Future, _Job] = {}
        self.pool = _new_pool(n_workers, *setup)
        self.exhausted = False
        self.restarts = 0  # pool restarts since the last finished unit

    def loop(self) -> Iterator[list[Any]]:
        """Submit, wait, settle, restart a broken pool, until every unit is done."""
        while True:
            broken = self._fill()
            if not self.pending and not broken:
                return
            done = () if broken else wait(list(self.pending), return_when=FIRST_COMPLETED)[0]
            for fut in done:
                rows, pool_broke = self._settle(fut, self.pending.pop(fut))
                broken |= pool_broke
                if rows is not None:
                    self.restarts = 0
                    yield rows
            if broken:
                yield from self._restart()

    def _next_job(self) -> _Job | None:
        if self.retry:
            return self.retry.popleft()
        while not self.exhausted:
            unit = next(self.source, None)
            if unit is None:
                self.exhausted = True
            else:
                return _Job(list(unit), _limit(unit, self.limit_of))
        return None

    def _fill(self) -> bool:
        """Keep ``window`` units in flight; True if the pool broke while submitting."""
        while len(self.pending) < self.window:
            job = self._next_job()
            if job is None:
                return False
            job.submitted = time.time()
            try:
                fut = self.pool.schedule(self.work, args=(job.cases, *self.args),
                                         timeout=job.limit)
            except RuntimeError:  # the pool broke between two units
                self.retry.appendleft(job)
                return True
            self.pending[fut] = job
        return False

    def _split(self, job: _Job) -> None:
        self.retry.extend(_Job([c], self.limit_of(c)) for c in job.cases)

    def _settle(self, fut: Future, job: _Job) -> tuple[list[Any] | None, bool]:
        """A finished future: (rows to yield or None if requeued, whether the pool broke)."""
        try:
            return fut.result(), False
        except FutureTimeout:
            if len(job.cases) > 1:
                self._split(job)
                return None, False
            lim = job.limit or 0.0
            return [self.fail_row(job.cases[0], "timeout",
                                  f"timeout: case exceeded case_timeout_s = {lim:g} s "
                                  "(worker terminated)", time.time() - lim, lim)], False
        except BrokenProcessPool:
            # pebble gave up on the whole pool (e.g. a worker died while none held a
            # unit): re-run what it held; after two restarts without progress this
            # counts as a worker death of each unit
            self.retry.appendleft(_Job(job.cases, job.limit,
                                       job.attempt + (self.restarts >= 2)))
            return None, True
        except ProcessExpired as exc:
            if len(job.cases) > 1:
                self._split(job)
            elif job.attempt == 0:
                self.retry.append(_Job(job.cases, job.limit, attempt=1))
            else:
                return [self.fail_row(job.cases[0], "failed",
                                      f"worker died ({death_text(exc.exitcode)}) running "
                                      "this case, twice (it was recomputed once on a "
                                      "fresh worker)", job.submitted,
                                      time.time() - job.submitted)], False
            return None, False
        except Exception as exc:  # work() itself failed: unpicklable result, ...
            wall = time.time() - job.submitted
            return [self.fail_row(c, "failed", f"worker error: {type(exc).__name__}: {exc}",
                                  job.submitted, wall) for c in job.cases], False

    def _restart(self) -> Iterator[list[Any]]:
        """Requeue what a broken pool held, start a new pool; fail thrice-broken units."""
        if self.restarts >= MAX_RESTARTS:
            raise PoolError(f"the worker pool broke {self.restarts + 1} times in a row "
                            "without finishing a unit; stopping the run")
        self.retry.extendleft(reversed([_Job(j.cases, j.limit, j.attempt + (self.restarts >= 2))
                                        for j in self.pending.values()]))
        self.pending.clear()
        _stop(self.pool)
        self.pool = _new_pool(self.n_workers, *self.setup)
        self.restarts += 1
        # a unit that broke the pool three times over is failed, not looped on
        for j in [j for j in self.retry if j.attempt > 1]:
            self.retry.remove(j)
            yield [self.fail_row(c, "failed", "worker died: the process pool broke while "
                                 "running this case, three times", j.submitted,
                                 time.time() - j.submitted) for c in j.cases]


def _new_pool(n_workers: int, setup: Callable[..., Any] | None,
              setup_args: tuple) -> ProcessPool:
    return ProcessPool(max_workers=n_workers, initializer=init_worker,
                       initargs=(os.getpid(), setup, setup_args), context=_context())


def _stop(pool: ProcessPool) -> None:
    pool.stop()
    with contextlib.suppress(Exception):
        pool.join(timeout=10)
