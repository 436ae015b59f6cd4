"""Independent pieces of one orbit case computed beside its solve, in a worker process.

A nonlinear case spends most of its time outside the shooting segments, part of it on its
references: the unconstrained optimum and the smallest feasible peak thrust U* (two BFGS
solves). None of them feeds the constrained solve (unless ``initial_guess:
unconstrained``), and they are Python-bound (scipy's BFGS and SQP loops hold the GIL), so
threads cannot overlap them with it. With ``inner_n_jobs`` >= 2 where processes are
allowed (``RunContext.inner_prefer == "processes"``: the case runs in the main process),
:class:`Aside` hands such a piece to a warm worker process
(``transcription.ready_executor``) and the case collects it when it needs it. task.py
does so on eq. 4 only: the worker rebuilds the problem from the case's parameters, which
on the linear models costs about what the pieces do.

The worker computes the same functions on the same inputs (the case's parameters; it
rebuilds the problem from them), with BLAS on one thread as in ``task.run``, so the
result has the same bits wherever the piece ran (tested). While the worker starts (~1 s:
it imports numpy, scipy, numba and this package), and whenever it cannot answer, the
piece is computed in the case's own process instead: the first case of a run, a worker
that died, a pickling error. Elsewhere (one inner worker, or a case inside a pool worker)
every piece is computed in place, where the case makes its :class:`Piece`
(``Piece(local, Aside(ctx).start(remote, *args))``).
"""

from __future__ import annotations

from collections.abc import Callable
from concurrent.futures import Future
from typing import Any

from tasks.result import RunContext

remote_pieces = 0  # pieces a side worker computed (this process; tests, benchmark)


def warm(n_workers: int = 1, timeout_s: float = 60.0) -> bool:
    """Start ``n_workers`` side workers and wait until they are ready (benchmarks, tests);
    False if they are not within ``timeout_s`` seconds."""
    from tasks.orbit.transcription import warm_executor

    return warm_executor(n_workers, timeout_s)


class Piece:
    """One piece: :meth:`result` returns its value, from the worker or, if it could not
    compute it, from ``local()`` here; ``remote`` says whether the worker did."""

    def __init__(self, local: Callable[[], Any], future: Future | None) -> None:
        self._local, self._future = local, future
        self._value = local() if future is None else None
        self.pending = future is not None
        self.remote = False

    def result(self) -> Any:
        """The piece's value (waits for the worker if it is still computing it)."""
        if self.pending:
            try:
                self._value = self._future.result()
                self.remote = True
                global remote_pieces
                remote_pieces += 1
            except Exception:  # noqa: BLE001 - worker lost or pickling failed: here
                self._value = self._local()
            self.pending = False
        return self._value


class Aside:
    """Where a case's independent pieces run (see the module docstring)."""

    def __init__(self, ctx: RunContext) -> None:
        self.n_workers = ctx.inner_n_jobs - 1 if ctx.inner_prefer == "processes" else 0

    def start(self, remote: Callable[..., Any], *args: Any) -> Future | None:
        """Start ``remote(*args)`` (a module-level function of picklable arguments) in a
        side worker; None if no worker is ready (then the caller computes it in place:
        ``Piece(local, None)``)."""
        from tasks.orbit.transcription import ready_executor

        ex = ready_executor(self.n_workers) if self.n_workers >= 1 else None
        if ex is not None:
            try:
                return ex.submit(remote, *args)
            except Exception:  # noqa: BLE001 - a broken pool: compute here
                pass
        return None
