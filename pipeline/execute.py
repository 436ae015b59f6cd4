"""Run cases: joblib fan-out with progress, timing, exception capture and incremental storing.

Nesting rule: when cases run in worker processes, a task may only use threads (or
vectorised code) inside a case; when cases run sequentially, a task may use processes.
"""

from __future__ import annotations

import os
import platform
import subprocess
import sys
import time
import traceback
from collections.abc import Sequence
from dataclasses import dataclass, field
from datetime import UTC, datetime
from functools import cache
from pathlib import Path
from typing import Any

import numpy as np
from joblib import Parallel, delayed
from tqdm.auto import tqdm

from pipeline import backends, store
from pipeline import record as recorder
from pipeline.sweep import Case
from tasks import registry
from tasks.result import STATUSES, CaseResult, RunContext

_ROOT = Path(__file__).resolve().parent.parent
BACKENDS = ("sequential", "threading", "loky", "multiprocessing", "dask")
MODES = ("cases", "vectorized")


@dataclass(frozen=True)
class ExecOptions:
    """How to run a list of cases (validated by :func:`ExecOptions.checked`)."""

    n_jobs: int = 1
    backend: str = "loky"
    mode: str = "cases"
    batch_cases: int = 5000
    inner_n_jobs: int = 1
    record: bool = True
    resume: bool = True
    force: bool = False
    progress: bool = True
    flush_every: int = 200
    flush_seconds: float = 10.0
    results_root: Path = store.DEFAULT_ROOT
    recordings_root: Path = recorder.DEFAULT_ROOT
    dask_address: str | None = None

    def checked(self) -> ExecOptions:
        """Raise ValueError naming the field if any option is out of range."""
        if self.backend not in BACKENDS:
            raise ValueError(f"parallel.backend = {self.backend!r}: allowed {BACKENDS}")
        if self.mode not in MODES:
            raise ValueError(f"parallel.mode = {self.mode!r}: allowed {MODES}")
        for name, lo in (("n_jobs", -16), ("batch_cases", 1), ("inner_n_jobs", 1),
                         ("flush_every", 1)):
            v = getattr(self, name)
            if not isinstance(v, int) or v < lo or v == 0:
                raise ValueError(f"parallel.{name} = {v!r}: must be an integer >= {lo}"
                                 + (" (or a negative joblib count)" if lo < 0 else "")
                                 + ", not 0")
        if not self.flush_seconds > 0:
            raise ValueError(f"flush_seconds = {self.flush_seconds!r}: must be > 0")
        return self


@dataclass
class RunSummary:
    """What a run did: counts per status, skipped cases, rows by case_id, files written."""

    counts: dict[str, int] = field(default_factory=lambda: dict.fromkeys(STATUSES, 0))
    skipped: int = 0
    rows: dict[str, dict[str, Any]] = field(default_factory=dict)
    parts: list[Path] = field(default_factory=list)
    wall_time_s: float = 0.0
    interrupted: bool = False

    @property
    def n_run(self) -> int:
        return sum(self.counts.values())


@cache
def provenance() -> dict[str, str]:
    """Code version (git describe + dirty flag), package versions, host."""
    import scipy

    try:
        ver = subprocess.run(["git", "describe", "--always", "--dirty", "--tags"], cwd=_ROOT,
                             capture_output=True, text=True, timeout=10).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        ver = ""
    return {"code_version": ver or "unknown", "numpy_version": np.__version__,
            "scipy_version": scipy.__version__, "python_version": platform.python_version(),
            "host": platform.node()}


def _row(case: Case, res: CaseResult, started: float, wall: float) -> dict[str, Any]:
    row: dict[str, Any] = {
        "case_id": case.case_id, "task": case.task, "task_version": case.task_version,
        "study": case.study, "label": case.label, "status": res.status,
        "message": res.message, "iterations": res.iterations, "nfev": res.nfev,
        "residual": res.residual, "wall_time_s": wall,
        "started_at": datetime.fromtimestamp(started, UTC), "worker_pid": os.getpid(),
    }
    for k, v in case.params.to_dict().items():
        row[k] = tuple(v) if isinstance(v, list) else v
    row.update(provenance())
    clash = [k for k in res.scalars if k in row]
    if clash:
        row["status"], row["message"] = "failed", f"output names clash with columns: {clash}"
        return row
    row.update(res.scalars)
    return row


def _units(case: Case, res: CaseResult) -> dict[str, str]:
    spec = registry.get(case.task)
    return {**store.META_UNITS, **spec.params.units(), **res.units}


Finished = tuple[dict[str, Any], dict[str, str], dict[str, Any]]


def _tables(case: Case, res: CaseResult, started: float) -> dict[str, Any]:
    """A case's tables as plain column dicts keyed by case_id and row, with units."""
    out = {}
    stamp = datetime.fromtimestamp(started, UTC)
    for name, t in res.tables.items():
        cols: dict[str, Any] = {"case_id": [case.case_id] * len(t), "row": list(range(len(t))),
                                "started_at": [stamp] * len(t)}
        cols.update({k: v.tolist() for k, v in t.columns.items()})
        out[name] = (cols, {"case_id": "", "row": "1", "started_at": "UTC", **t.units})
    return out


def _finish(case: Case, res: CaseResult, started: float, wall: float,
            opts: ExecOptions) -> Finished:
    if opts.record and res.series:
        try:
            recorder.write_recording(case.task, case.case_id, res.series,
                                     {"task": case.task, "label": case.label,
                                      "status": res.status, "message": res.message},
                                     root=opts.recordings_root)
        except Exception as exc:  # a broken recording must not lose the row
            res.message = f"{res.message} [recording failed: {exc}]".strip()
    return _row(case, res, started, wall), _units(case, res), _tables(case, res, started)


def _where(exc: BaseException) -> str:
    """file:line of the innermost traceback frame in this project (else the innermost)."""
    frames = traceback.extract_tb(exc.__traceback__)
    ours = [f for f in frames if Path(f.filename).resolve().is_relative_to(_ROOT)]
    f = (ours or frames)[-1]
    return f"{Path(f.filename).resolve().relative_to(_ROOT) if ours else f.filename}:{f.lineno}"


def run_case(case: Case, opts: ExecOptions, ctx: RunContext) -> Finished:
    """Run one case in the current process; never raises for a failing task."""
    spec = registry.get(case.task)
    started, t0 = time.time(), time.perf_counter()
    try:
        res = spec.run(case.params, ctx)
        if not isinstance(res, CaseResult):
            res = CaseResult.failure(f"task returned {type(res).__name__}, not CaseResult")
    except Exception as exc:
        res = CaseResult.failure(f"{type(exc).__name__}: {exc} (at {_where(exc)})")
    return _finish(case, res, started, time.perf_counter() - t0, opts)


def run_batch(cases: Sequence[Case], opts: ExecOptions, ctx: RunContext) -> list[Finished]:
    """Run cases of one task through its vectorised ``run_batch``; per-case on error."""
    spec = registry.get(cases[0].task)
    started, t0 = time.time(), time.perf_counter()
    try:
        results = spec.run_batch([c.params for c in cases], ctx)  # type: ignore[misc]
        if len(results) != len(cases):
            raise RuntimeError(f"run_batch returned {len(results)} results "
                               f"for {len(cases)} cases")
    except Exception:
        return [run_case(c, opts, ctx) for c in cases]
    wall = (time.perf_counter() - t0) / len(cases)
    return [_finish(c, r, started, wall, opts) for c, r in zip(cases, results, strict=True)]


def _chunks(cases: Sequence[Case], opts: ExecOptions) -> list[list[Case]]:
    """Work units: single cases, or per-task batches when vectorised mode applies."""
    if opts.mode != "vectorized":
        return [[c] for c in cases]
    units: list[list[Case]] = []
    by_task: dict[str, list[Case]] = {}
    for c in cases:
        by_task.setdefault(c.task, []).append(c)
    for task, group in by_task.items():
        if registry.get(task).run_batch is None:
            units += [[c] for c in group]
            continue
        n = max(1, min(opts.batch_cases, -(-len(group) // max(1, _workers(opts)))))
        units += [group[i:i + n] for i in range(0, len(group), n)]
    return units


def _workers(opts: ExecOptions) -> int:
    if opts.backend == "sequential":
        return 1
    return opts.n_jobs if opts.n_jobs > 0 else max(1, (os.cpu_count() or 1) + 1 + opts.n_jobs)


def _work(unit: list[Case], opts: ExecOptions, ctx: RunContext) -> list[Finished]:
    backends.pin_threads()  # same BLAS threads wherever the unit runs
    if len(unit) > 1:
        return run_batch(unit, opts, ctx)
    return [run_case(unit[0], opts, ctx)]


_backend = backends.backend  # Dask client / LocalCluster; nothing for the others


class _Writer:
    """Buffers rows per task and flushes them as part files by count or by time."""

    def __init__(self, opts: ExecOptions, summary: RunSummary):
        self.opts, self.summary = opts, summary
        self.buf: dict[str, list[dict]] = {}
        self.tbuf: dict[str, list[dict]] = {}
        self.units: dict[str, dict[str, str]] = {}
        self.last = time.monotonic()

    def add(self, row: dict, units: dict[str, str], tables: dict[str, Any]) -> None:
        self.buf.setdefault(row["task"], []).append(row)
        self.units.setdefault(row["task"], {}).update(units)
        for name, (cols, tunits) in tables.items():
            key = f"{row['task']}/{name}"
            n = len(cols["case_id"])
            self.tbuf.setdefault(key, []).extend(
                {k: v[i] for k, v in cols.items()} for i in range(n))
            self.units.setdefault(key, {}).update(tunits)
        self.summary.rows[row["case_id"]] = row
        self.summary.counts[row["status"]] = self.summary.counts.get(row["status"], 0) + 1
        n = sum(len(b) for b in self.buf.values())
        if n >= self.opts.flush_every or time.monotonic() - self.last > self.opts.flush_seconds:
            self.flush()

    def flush(self) -> None:
        for task, rows in self.buf.items():
            units = self.units[task]
            spec = registry.get(task)
            roles = {c: ("param" if c in spec.params.model_fields else
                         "meta" if c in store.META_UNITS or c in provenance() else "output")
                     for c in units}
            p = store.write_part(task, rows, units, roles,
                                 {**provenance(), "written_at": datetime.now(UTC).isoformat()},
                                 root=self.opts.results_root)
            if p:
                self.summary.parts.append(p)
        for key, rows in self.tbuf.items():
            units = self.units[key]
            roles = {c: "meta" if c in ("case_id", "row", "started_at") else "output"
                     for c in units}
            p = store.write_part(key, rows, units, roles, provenance(),
                                 root=self.opts.results_root)
            if p:
                self.summary.parts.append(p)
        self.tbuf.clear()
        self.buf.clear()
        self.last = time.monotonic()


def execute(cases: Sequence[Case], opts: ExecOptions) -> RunSummary:
    """Run every case not already stored (unless forced); store rows as they complete."""
    opts = opts.checked()
    t0 = time.perf_counter()
    summary = RunSummary()
    unique: dict[str, Case] = {}
    for c in cases:
        unique.setdefault(c.case_id, c)
    todo = list(unique.values())
    if opts.resume and not opts.force:
        done: set[str] = set()
        for task in {c.task for c in todo}:
            done |= store.stored_case_ids(task, opts.results_root)
        summary.skipped = sum(c.case_id in done for c in todo)
        todo = [c for c in todo if c.case_id not in done]
    writer = _Writer(opts, summary)
    units = _chunks(todo, opts)
    n_workers = min(_workers(opts), max(1, len(units)))
    in_processes = n_workers > 1 and opts.backend in ("loky", "multiprocessing", "dask")
    ctx = RunContext(inner_n_jobs=opts.inner_n_jobs,
                     inner_prefer="threads" if in_processes else "processes")
    bar = tqdm(total=len(todo), disable=not opts.progress or not todo, unit="case",
               file=sys.stderr, dynamic_ncols=True)
    try:
        if n_workers <= 1:
            results: Any = (_work(u, opts, ctx) for u in units)
            _drain(results, writer, bar)
        else:
            with _backend(opts):
                par = Parallel(n_jobs=n_workers,
                               backend=None if opts.backend == "dask" else opts.backend,
                               return_as="generator_unordered")
                _drain(par(delayed(_work)(u, opts, ctx) for u in units), writer, bar)
    except KeyboardInterrupt:
        summary.interrupted = True
    finally:
        bar.close()
        writer.flush()
        summary.wall_time_s = time.perf_counter() - t0
    return summary


def _drain(results: Any, writer: _Writer, bar: tqdm) -> None:
    for batch in results:
        for row, units, tables in batch:
            writer.add(row, units, tables)
            bar.update(1)
