"""Run cases: joblib fan-out with progress, timing, exception capture and incremental storing.

Each result is checked against its task's declared outputs (an undeclared scalar or a
value of the wrong type makes the case ``failed``). Rows, per-case tables and time series
are buffered per dataset and flushed as part files; a write error stops the run with a
:class:`~pipeline.store.StoreError` once every row that could be written was written.

Nesting rule: when cases run in worker processes, a task may only use threads (or
vectorised code) inside a case; when cases run sequentially, a task may use processes.

Process backends (``loky``, ``multiprocessing``; both names select the same pool) run the
units in :mod:`pipeline.pool` (pebble), which also serves ``sequential`` when a time limit is
set (one child process). Time limit ``case_timeout_s`` (s, top level or per study): a case
past it is stored ``timeout`` and its worker is terminated and replaced; ``retry=[timeout]``
recomputes it later. Worker loss: a case whose worker dies is recomputed once on a fresh
worker; if that one dies too, the case is stored ``failed`` with "worker died (signal
SIGKILL)" (or the exit code) and the sweep goes on. A vectorised batch that times out or
loses its worker is re-run case by case, so only the guilty case gets the status. Threads
cannot be stopped and Dask has no per-task limit: ``threading`` and ``dask`` refuse a limit.
Temporary files of dead writers (``.tmp-*`` recordings, staged parts) are removed when a
run starts.
"""

from __future__ import annotations

import contextlib
import itertools
import operator
import os
import sys
import time
import traceback
from collections import Counter
from collections.abc import Iterable, Iterator, Mapping, Sequence, Sized
from concurrent.futures import Future, ThreadPoolExecutor
from dataclasses import dataclass, field
from datetime import UTC, datetime
from functools import cache
from pathlib import Path
from typing import Any, NamedTuple

import pyarrow as pa
from joblib import Parallel, delayed
from tqdm.auto import tqdm

from pipeline import backends, compact, pool, store
from pipeline import record as recorder
from pipeline.provenance import provenance
from pipeline.store import StoreError
from pipeline.sweep import Case, paused_gc
from tasks import registry
from tasks.result import STATUSES, CaseResult, RunContext, check_outputs

_ROOT = Path(__file__).resolve().parent.parent
BACKENDS = ("sequential", "threading", "loky", "multiprocessing", "dask")
PROCESS_BACKENDS = ("loky", "multiprocessing")  # both run the pebble pool of pipeline.pool
LIMIT_BACKENDS = ("sequential", *PROCESS_BACKENDS)  # backends that honour case_timeout_s
MODES = ("cases", "vectorized")
ROWS_KEPT = 10_000  # RunSummary.rows holds at most this many rows; the store has them all


@dataclass(frozen=True)
class ExecOptions:
    """How to run a list of cases (validated by :func:`ExecOptions.checked`)."""

    n_jobs: int = 1
    backend: str = "loky"
    mode: str = "cases"
    batch_cases: int = 5000
    inner_n_jobs: int = 1
    record: bool = True
    store_series: bool = True
    # a vectorised batch computes while the one before is written (series stored at about
    # the cost of none, given a free core; peak memory holds one written batch more)
    write_overlap: bool = True
    resume: bool = True
    force: bool = False
    progress: bool = True
    flush_every: int = 200
    flush_seconds: float = 10.0
    # at the end of a run, a dataset it wrote to with at least this many parts under 1 MiB
    # (compact.AUTO_SMALL_BYTES) is compacted (pipeline/compact.py); None: never
    compact_min_parts: int | None = 64
    results_root: Path = store.DEFAULT_ROOT
    recordings_root: Path = recorder.DEFAULT_ROOT
    dask_address: str | None = None
    verbose: bool = False
    dask_timeout_s: float = 3.0
    dask_workers_timeout_s: float = 60.0
    retry: tuple[str, ...] = ()
    case_timeout_s: float | None = None
    study_timeouts: tuple[tuple[str, float], ...] = ()  # (study, s): per-study limits

    @property
    def limited(self) -> bool:
        """Whether any case may have a time limit."""
        return self.case_timeout_s is not None or bool(self.study_timeouts)

    def limit_for(self, case: Case) -> float | None:
        """The time limit (s) of a case: its study's, else the top-level one (None: none)."""
        for study, limit in self.study_timeouts:
            if study == case.study:
                return limit
        return self.case_timeout_s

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
        cm = self.compact_min_parts
        if cm is not None and (not isinstance(cm, int) or isinstance(cm, bool) or cm < 2):
            raise ValueError(f"compact_min_parts = {cm!r}: must be an integer >= 2, or null "
                             "(never compact at the end of a run)")
        for name in ("flush_seconds", "dask_timeout_s", "dask_workers_timeout_s"):
            if not getattr(self, name) > 0:
                where = name if name == "flush_seconds" else f"parallel.{name}"
                raise ValueError(f"{where} = {getattr(self, name)!r} s: must be > 0")
        if isinstance(self.retry, str) or not all(isinstance(r, str) for r in self.retry):
            raise ValueError(f"retry = {self.retry!r}: must be a list of statuses {STATUSES}")
        bad = [r for r in self.retry if r not in STATUSES]
        if bad:
            raise ValueError(f"retry: unknown status(es) {bad}; allowed {list(STATUSES)}")
        check_timeout(self.case_timeout_s, "case_timeout_s")
        for study, limit in self.study_timeouts:
            check_timeout(limit, f"studies.{study}.case_timeout_s")
        limits = [self.case_timeout_s, *(t for _, t in self.study_timeouts)]
        if self.backend not in LIMIT_BACKENDS and any(t is not None for t in limits):
            raise ValueError(f"case_timeout_s is set but parallel.backend = {self.backend!r} "
                             "cannot stop a running case; use one of "
                             f"{', '.join(LIMIT_BACKENDS)} (or case_timeout_s=null)")
        return self


def check_timeout(value: Any, where: str = "case_timeout_s") -> float | None:
    """A time limit (s) > 0 or None; ValueError naming ``where`` otherwise."""
    if value is None:
        return None
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not value > 0 \
            or value == float("inf"):
        raise ValueError(f"{where} = {value!r}: must be a finite number of seconds > 0, "
                         "or null for no limit")
    return float(value)


@dataclass
class RunSummary:
    """What a run did: counts per status, skipped cases, rows by case_id, files written.

    ``stored_counts``: latest stored status of each case the run skipped (already stored),
    so counts + stored_counts cover every case of the run. ``rows`` holds the rows of at
    most ``ROWS_KEPT`` cases run (read the others from the store); a vectorised batch's
    rows are made into dicts when ``rows`` is first read. ``total``: entries of the sweep
    (None if it has no length), ``duplicates``: entries that repeated a case_id seen
    before; so an interrupted run did not reach :attr:`not_reached` of its cases.
    """

    counts: dict[str, int] = field(default_factory=lambda: dict.fromkeys(STATUSES, 0))
    skipped: int = 0
    stored_counts: dict[str, int] = field(default_factory=dict)
    parts: list[Path] = field(default_factory=list)
    compacted: list[compact.Compacted] = field(default_factory=list)
    compact_notes: list[str] = field(default_factory=list)  # compactions left out, and why
    compact_s: float = 0.0  # s spent compacting at the end of the run
    wall_time_s: float = 0.0
    interrupted: bool = False
    total: int | None = None
    duplicates: int = 0
    _kept: dict[str, dict[str, Any]] = field(default_factory=dict, repr=False)
    _unmade: list[tuple[str, pa.Table]] = field(default_factory=list, repr=False)
    _n_kept: int = field(default=0, repr=False)

    @property
    def n_run(self) -> int:
        return sum(self.counts.values())

    @property
    def not_reached(self) -> int | None:
        """Cases of the sweep neither run now nor found stored (None: length unknown)."""
        if self.total is None:
            return None
        return max(0, self.total - self.duplicates - self.skipped - self.n_run)

    @property
    def rows(self) -> dict[str, dict[str, Any]]:
        """The rows kept (at most ``ROWS_KEPT``) by case_id, in the order they came."""
        while self._unmade:
            task, table = self._unmade.pop(0)
            for row in _row_dicts(task, table, table.num_rows):
                self._kept[row["case_id"]] = row
        return self._kept

    def keep(self, row: dict[str, Any]) -> None:
        """Keep one case's row (if there is room)."""
        if self._n_kept < ROWS_KEPT:
            self.rows[row["case_id"]] = row
            self._n_kept += 1

    def keep_batch(self, task: str, rows: pa.Table) -> None:
        """Keep a batch's first rows (as many as there is room for), made dicts later."""
        room = min(ROWS_KEPT - self._n_kept, rows.num_rows)
        if room > 0:
            self._unmade.append((task, rows.slice(0, room)))
            self._n_kept += room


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
    outputs = registry.get(case.task).outputs
    problem = check_outputs(outputs, res) if outputs is not None else None
    clash = [k for k in res.scalars if k in row]
    if clash:
        problem = f"output names clash with columns: {clash}"
    if problem:
        row["status"] = "failed"
        row["message"] = f"output contract broken: {problem} (task said: {res.message})"
        return row
    row.update(res.scalars)
    return row


# a case's series as the writer takes them: (case_id, started_at, series by name); the
# writer makes the tidy rows of all it holds at once (store.SeriesBlock), not case by case
SeriesItem = tuple[str, datetime, Mapping[str, Any]]


class Finished(NamedTuple):
    """One finished case as the writer takes it."""

    row: dict[str, Any]             # the results row: meta, params, provenance, outputs
    units: dict[str, str]           # unit of every column of the row
    tables: dict[str, pa.Table]     # per-case tables by name (Arrow, keyed by case_id)
    series: SeriesItem | None       # the series to store, or None (not stored / none)


def _tables(case: Case, res: CaseResult, started: float) -> dict[str, pa.Table]:
    """A case's tables as Arrow tables keyed by case_id and row, with units."""
    stamp = datetime.fromtimestamp(started, UTC)
    return {name: store.table_part(case.case_id, stamp, t.columns, t.units)
            for name, t in res.tables.items()}


def _record(case: Case, res: CaseResult, opts: ExecOptions) -> None:
    """Write the case's rerun recording (if on); a failure is noted in the message only."""
    if opts.record and res.series:
        try:
            recorder.write_recording(case.task, case.case_id, res.series,
                                     {"task": case.task, "label": case.label,
                                      "status": res.status, "message": res.message},
                                     root=opts.recordings_root)
        except Exception as exc:  # a broken recording must not lose the row
            res.message = f"{res.message} [recording failed: {exc}]".strip()


def _finish(case: Case, res: CaseResult, started: float, wall: float,
            opts: ExecOptions) -> Finished:
    _record(case, res, opts)
    row = _row(case, res, started, wall)
    keep = row["status"] == res.status  # a broken output contract stores no outputs
    series = (case.case_id, row["started_at"], res.series) \
        if opts.store_series and res.series and keep else None
    return Finished(row, store.column_units(registry.get(case.task).params, res.units),
                    _tables(case, res, started) if keep else {}, series)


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


def run_batch(cases: Sequence[Case], opts: ExecOptions,
              ctx: RunContext) -> list[Finished] | BatchFinished:
    """Run cases of one task through its vectorised ``run_batch``; per-case on error.

    A task with declared outputs gets its rows back as one columnar :class:`BatchFinished`
    (the same rows, built column by column); otherwise one Finished per case. The batch
    computes and its rows are built with the garbage collector paused
    (:func:`~pipeline.sweep.paused_gc`).
    """
    spec = registry.get(cases[0].task)
    started, t0 = time.time(), time.perf_counter()
    try:
        with paused_gc():
            results = spec.run_batch([c.params for c in cases], ctx)  # type: ignore[misc]
        if len(results) != len(cases):
            raise RuntimeError(f"run_batch returned {len(results)} results "
                               f"for {len(cases)} cases")
    except Exception:
        return [run_case(c, opts, ctx) for c in cases]
    wall = (time.perf_counter() - t0) / len(cases)
    with paused_gc():
        if spec.outputs is not None:
            return BatchFinished.build(cases, results, started, wall, opts)
        return [_finish(c, r, started, wall, opts)
                for c, r in zip(cases, results, strict=True)]


class BatchFinished:
    """The finished cases of one vectorised batch, rows built columnar (one Arrow table).

    Holds what :class:`Finished` holds for each case, for the whole batch: ``rows`` (the
    task's contract schema, the same values :func:`_row` gives), ``units``, per-case
    ``tables`` and ``series`` (a :class:`~pipeline.store.SeriesBlock` of the cases' tidy
    series, columnar; the writer makes it into tables a slice at a time). Iterating gives
    the batch once, then a placeholder per further case, so a loop that adds and counts
    each finished case (``for f in batch: writer.add(f); bar.update(1)``) stores the
    batch once and counts every case.
    """

    def __init__(self, task: str, version: str, rows: pa.Table, units: dict[str, str],
                 tables: dict[str, list[pa.Table]], series: store.SeriesBlock | None):
        self.task, self.version, self.rows, self.units = task, version, rows, units
        self.tables, self.series = tables, series
        self.n = rows.num_rows

    def __len__(self) -> int:
        return self.n

    def __iter__(self) -> Iterator[Any]:
        n = self.n
        yield self
        yield from itertools.repeat(COUNTED, n - 1)

    def take(self) -> tuple[pa.Table, dict[str, list[pa.Table]], store.SeriesBlock | None]:
        """(rows, tables, series), handed over once: the batch keeps no reference to them,
        so they are freed as soon as the writer has stored them."""
        out = (self.rows, self.tables, self.series)
        self.rows, self.tables, self.series = pa.table({}), {}, None
        return out

    @classmethod
    def build(cls, cases: Sequence[Case], results: Sequence[CaseResult], started: float,
              wall: float, opts: ExecOptions) -> BatchFinished:
        """The batch's rows, tables and series, as :func:`_finish` makes them case by case."""
        spec = registry.get(cases[0].task)
        task, version = spec.name, str(cases[0].task_version)
        schema = _schema(spec.params, spec.outputs)
        stamp = datetime.fromtimestamp(started, UTC)
        n = len(cases)
        if opts.record:
            for case, res in zip(cases, results, strict=True):
                _record(case, res, opts)
        outputs: Sequence[Any] = spec.outputs  # type: ignore[assignment]
        outs = _output_columns(outputs, results)
        taken = {f.name for f in schema if f.metadata.get(b"role") != b"output"}
        problems = _contract_problems(outputs, results, outs, taken)
        units = _batch_units(spec.params, outputs, results, problems)
        status, message = [r.status for r in results], [r.message for r in results]
        for j, problem in problems.items():
            status[j] = "failed"
            message[j] = f"output contract broken: {problem} (task said: {message[j]})"
            for col in outs.values():
                col[j] = None  # a broken output contract stores no outputs
        tables: dict[str, list[pa.Table]] = {}
        for j, (case, res) in enumerate(zip(cases, results, strict=True)):
            if res.tables and j not in problems:
                for name, t in res.tables.items():
                    tables.setdefault(name, []).append(
                        store.table_part(case.case_id, stamp, t.columns, t.units))
        series = None
        if opts.store_series:
            items = [(c.case_id, stamp, r.series) for j, (c, r) in
                     enumerate(zip(cases, results, strict=True)) if r.series and j not in problems]
            series = store.SeriesBlock(items) if items else None
        cols: dict[str, Any] = {
            "case_id": [c.case_id for c in cases], "task": [c.task for c in cases],
            "task_version": [c.task_version for c in cases], "study": [c.study for c in cases],
            "label": [c.label for c in cases], "status": status, "message": message,
            "iterations": [r.iterations for r in results], "nfev": [r.nfev for r in results],
            "residual": [r.residual for r in results],
            "wall_time_s": pa.repeat(pa.scalar(wall, pa.float64()), n),
            "started_at": pa.repeat(pa.scalar(stamp, store.TIMESTAMP), n),
            "worker_pid": pa.repeat(pa.scalar(os.getpid(), pa.int64()), n),
            **{k: store.const_str(v, n) for k, v in provenance().items()}, **outs,
        }
        names = list(spec.params.model_fields)
        cols.update(zip(names, _transposed([c.params.__dict__ for c in cases], names),
                        strict=True))  # (lists of list fields go in as they are)
        arrays = [_column(cols.get(f.name), f.type, n) for f in schema]
        rows = pa.Table.from_arrays(arrays, schema=schema)
        return cls(task, version, rows, units, tables, series)


def _transposed(dicts: Sequence[Mapping[str, Any]], names: Sequence[str]) -> list[Any]:
    """The values of ``names`` in each dict, as one sequence per name (None where a dict
    has no such key)."""
    if not names:
        return []
    get = operator.itemgetter(*names)
    try:
        rows = list(map(get, dicts))
    except KeyError:  # some dict lacks a name
        return [list(map(dict.get, dicts, itertools.repeat(k))) for k in names]
    return list(zip(*rows, strict=True)) if len(names) > 1 else [rows]


def _output_columns(outputs: Sequence[Any], results: Sequence[CaseResult]
                    ) -> dict[str, list[Any]]:
    """Each declared output's values over a batch (None where a case has none)."""
    names = [o.name for o in outputs]
    cols = _transposed([r.scalars for r in results], names)
    return {k: list(c) for k, c in zip(names, cols, strict=True)}


def _column(values: Any, typ: pa.DataType, n: int) -> pa.Array:
    """A row column of ``typ`` from a list or an array (None: n nulls)."""
    if values is None:
        return pa.nulls(n, typ)
    return values if isinstance(values, pa.Array) else pa.array(values, typ)


def _batch_units(params: type, outputs: Sequence[Any], results: Sequence[CaseResult],
                 suspects: Mapping[int, str] | set[int]) -> dict[str, str]:
    """Units of a batch's columns: the params', every declared output some case gave (a
    case the quick contract check passed gives only declared units), and the units of the
    cases it flagged."""
    units = store.column_units(params, {})
    declared = {o.name: o.unit for o in outputs}
    given = declared.keys() if any(r.units == declared for r in results) else \
        set().union(*(r.units.keys() for r in results))
    units.update({k: u for k, u in declared.items() if k in given})
    for j in sorted(suspects):
        units.update(results[j].units)
    return units


COUNTED = object()  # a finished case of a batch already added (see BatchFinished)


def _row_dicts(task: str, rows: pa.Table, n: int) -> list[dict[str, Any]]:
    """The first ``n`` rows of a batch as :func:`_row` makes them (absent outputs left out)."""
    outputs = {o.name for o in registry.get(task).outputs or ()}
    lists = [f.name for f in rows.schema if pa.types.is_list(f.type)]
    out = []
    for r in rows.slice(0, n).to_pylist():
        for k in lists:
            if r[k] is not None:
                r[k] = tuple(r[k])
        out.append({k: v for k, v in r.items() if not (v is None and k in outputs)})
    return out

# Python types a declared output column takes exactly (anything else: checked case by case)
_EXACT_TYPES: dict[str, tuple[type, ...]] = {"float": (float, int), "int": (int,),
                                             "bool": (bool,), "str": (str,)}


def _contract_problems(outputs: Sequence[Any], results: Sequence[CaseResult],
                       columns: Mapping[str, list[Any]], taken: set[str]) -> dict[int, str]:
    """The cases of a batch whose outputs break the contract, with the problem
    (``check_outputs``, or a name clashing with a meta or param column ``taken``): only
    the cases :func:`_contract_suspects` flags are checked. ``columns``: each declared
    output's values (None where a case has none)."""
    suspect = _contract_suspects(outputs, results, columns)
    problems: dict[int, str] = {}
    for j in (range(len(results)) if suspect is None else sorted(suspect)):
        res = results[j]
        problem = check_outputs(outputs, res)
        clash = [k for k in res.scalars if k in taken]
        if clash:
            problem = f"output names clash with columns: {clash}"
        if problem:
            problems[j] = problem
    return problems


def _contract_suspects(outputs: Sequence[Any], results: Sequence[CaseResult],
                       columns: Mapping[str, list[Any]] | None = None) -> set[int] | None:
    """Cases of a batch that ``check_outputs`` must look at: every other case keeps the
    declaration (declared names only, values of exactly the declared Python types, declared
    units, no required output missing from an ok case). None: check them all. A case
    keeping it has no name clashing with a meta or param column (the contract schema
    refuses such declarations). ``columns``: each output's values, if already made."""
    declared = {o.name: o.unit for o in outputs}
    names, unit_items = declared.keys(), declared.items()
    required = {o.name for o in outputs if not o.nullable}
    suspect = set()
    for j, r in enumerate(results):
        keys = r.scalars.keys()
        if r.units == declared and keys == names:  # (the quick look: every output given)
            continue
        if not (keys <= names and r.units.items() <= unit_items
                and (r.status != "ok" or required <= keys)):
            suspect.add(j)
    for o in outputs:
        allowed = _EXACT_TYPES.get(o.dtype)
        if allowed is None:
            return None
        col = columns.get(o.name) if columns is not None else None
        types = set(map(type, col)) if col is not None else None
        if types is None or type(None) in types:  # (None: a missing output, or a None value)
            types = {type(r.scalars[o.name]) for r in results if o.name in r.scalars}
        if not types <= set(allowed):
            return None
    return suspect


def _chunks(cases: Iterable[Case], opts: ExecOptions,
            sizes: Mapping[str, int] | None = None) -> Iterator[list[Case]]:
    """Work units, made as the cases stream in: single cases, or per-task batches when
    vectorised mode applies. A batch has at most ``batch_cases`` cases, and a task's cases
    (``sizes``: how many there are, or at most) are spread over the workers."""
    if opts.mode != "vectorized":
        for c in cases:
            yield [c]
        return
    size: dict[str, int] = {}  # batch size per task; 0: the task has no batch path
    buf: dict[str, list[Case]] = {}
    for c in cases:
        n = size.get(c.task)
        if n is None:
            total = (sizes or {}).get(c.task, opts.batch_cases)
            n = size[c.task] = 0 if registry.get(c.task).run_batch is None else \
                max(1, min(opts.batch_cases, -(-max(1, total) // max(1, _workers(opts)))))
        if not n:
            yield [c]
            continue
        b = buf.setdefault(c.task, [])
        b.append(c)
        if len(b) >= n:
            yield b
            buf[c.task] = []
    for b in buf.values():
        if b:
            yield b


def _workers(opts: ExecOptions) -> int:
    if opts.backend == "sequential":
        return 1
    return opts.n_jobs if opts.n_jobs > 0 else max(1, (os.cpu_count() or 1) + 1 + opts.n_jobs)


def _failed(case: Case, status: str, message: str, started: float, wall: float,
            opts: ExecOptions) -> Finished:
    """The row of a case that did not return (timeout, worker death), built here."""
    return _finish(case, CaseResult.failure(message, status), started, wall,  # type: ignore[arg-type]
                   opts)


def _warm(tasks: Sequence[str], record: bool) -> None:
    """Worker warm-up, before any time limit runs: provenance, the tasks' modules, rerun."""
    provenance()
    for task in tasks:
        registry.get(task)
    if record:
        recorder.warm()  # the writer's module, imported before any case


def _work(unit: list[Case], opts: ExecOptions, ctx: RunContext) -> list[Finished]:
    backends.pin_threads()  # same BLAS threads wherever the unit runs
    if len(unit) > 1:
        return run_batch(unit, opts, ctx)
    return [run_case(unit[0], opts, ctx)]


class _Buffers:
    """What a writer holds until it is stored: rows, tables and series per dataset."""

    def __init__(self) -> None:
        # per dataset: row dicts and columnar batches (Arrow tables), in arrival order
        self.rows: dict[tuple[str, str], list[dict | pa.Table]] = {}
        self.tables: dict[tuple[str, str, str], list[pa.Table]] = {}
        # per dataset: cases' series (made tidy rows when written) and batches' series
        # blocks still to write
        self.series: dict[tuple[str, str], list[SeriesItem | _BlockLeft]] = {}

    def __bool__(self) -> bool:
        return bool(self.rows or self.tables or self.series)

    def extend(self, later: _Buffers) -> None:
        """Append what ``later`` holds after what this one holds, dataset by dataset."""
        for mine, theirs in ((self.rows, later.rows), (self.tables, later.tables),
                             (self.series, later.series)):
            for key, items in theirs.items():
                mine.setdefault(key, []).extend(items)  # type: ignore[attr-defined]


class _BlockLeft:
    """A batch's series block and the first of its cases not yet written."""

    def __init__(self, block: store.SeriesBlock):
        self.block, self.lo = block, 0


class _Written(NamedTuple):
    """What one pass over the buffers stored: rows, part files, errors (what failed)."""

    rows: int
    parts: list[Path]
    errors: list[str]


WRITER_SWITCH_S = 0.0005  # s: the GIL switch interval while a writer thread runs


class _Writer:
    """Buffers rows, tables and series per dataset; flushes them as part files.

    The first row is flushed at once (a write problem shows before much work is lost),
    then by count or by time. Series and tables are written before the rows of their
    cases, so a stored row always has its series. A failed write is retried once; if it
    fails again its rows stay buffered and StoreError is raised after every other dataset
    it could write was written.

    With ``background`` (cases run in this process), flushes are written by one writer
    thread while the next cases are made and run (Parquet encoding and file writes release
    the GIL; with ``write_overlap=false`` a vectorised batch waits for it before it
    computes, see :meth:`paced`). At most one flush is in flight, the next waits for it
    (memory stays bounded); what it could not write goes back to the buffers and its error
    is raised by the next flush (the first one's once the next case or batch is done), or
    by :meth:`flush`, which writes everything left here and now.
    """

    def __init__(self, opts: ExecOptions, summary: RunSummary, background: bool = False):
        self.opts, self.summary = opts, summary
        self.buf = _Buffers()
        self.units: dict[str, dict[str, str]] = {}
        self.last = time.monotonic()
        self.stored = 0
        self.pending = 0  # rows buffered (or being written)
        self.first = True
        self._pool = ThreadPoolExecutor(1, thread_name_prefix="mechsweep-writer") \
            if background else None
        self._job: tuple[Future[_Written], _Buffers] | None = None
        # the writer thread takes the GIL back sooner between its encoding calls (the
        # default 5 ms left the main thread waiting ~3 s for it in a 200k-case sweep)
        self._switch = sys.getswitchinterval()
        if background:
            sys.setswitchinterval(min(self._switch, WRITER_SWITCH_S))

    def add(self, finished: Finished | BatchFinished | object) -> None:
        """Buffer one finished case (or a whole columnar batch; a batch's placeholders are
        already in it), flushing by count or time."""
        if finished is COUNTED:
            return
        if isinstance(finished, BatchFinished):
            self._add_batch(finished)
        else:
            self._add_one(finished)  # type: ignore[arg-type]
        if (self.first or self.pending >= self.opts.flush_every
                or time.monotonic() - self.last > self.opts.flush_seconds):
            self.first = False
            if self._pool is None:
                self.flush()
            else:
                self._hand_over()

    def _add_one(self, finished: Finished) -> None:
        row, units, tables, series = finished
        task, ver = row["task"], str(row["task_version"])
        self.buf.rows.setdefault((task, ver), []).append(row)
        self.pending += 1
        self.units.setdefault(task, {}).update(units)
        for name, t in tables.items():
            self.buf.tables.setdefault((task, name, ver), []).append(t)
        if series is not None and any(len(s.x) for s in series[2].values()):
            self.buf.series.setdefault((task, ver), []).append(series)
        self.summary.keep(row)
        self.summary.counts[row["status"]] = self.summary.counts.get(row["status"], 0) + 1

    def _add_batch(self, b: BatchFinished) -> None:
        key = (b.task, b.version)
        rows, tables, series = b.take()
        self.buf.rows.setdefault(key, []).append(rows)
        self.pending += rows.num_rows
        self.units.setdefault(b.task, {}).update(b.units)
        for name, parts in tables.items():
            self.buf.tables.setdefault((b.task, name, b.version), []).extend(parts)
        if series is not None and len(series):  # (its rows are counted by the writer)
            self.buf.series.setdefault(key, []).append(_BlockLeft(series))
        self.summary.keep_batch(b.task, rows)
        for st, k in Counter(rows.column("status").to_pylist()).items():
            self.summary.counts[st] = self.summary.counts.get(st, 0) + k

    def _hand_over(self) -> None:
        """Give what is buffered to the writer thread (once the flush before it is done)."""
        self._collect(raise_errors=True)
        buf, self.buf = self.buf, _Buffers()
        units = {t: dict(u) for t, u in self.units.items()}
        assert self._pool is not None
        self._job = (self._pool.submit(self._write_job, buf, units), buf)
        self.last = time.monotonic()

    def paced(self, units: Iterable[list[Case]]) -> Iterator[list[Case]]:
        """The work units, a batch given out only once the flush in flight is written: the
        writer thread works while the next batch's cases are made (and the batch before
        finished), never beside a computing batch, whose memory it would add to (unless
        ``write_overlap``)."""
        for unit in units:
            if len(unit) > 1 and not self.opts.write_overlap:
                self._collect(raise_errors=True)
            yield unit

    def _collect(self, raise_errors: bool) -> None:
        """Wait for the flush in flight; what it could not write goes back in front of the
        buffers; its error raised as StoreError (with ``raise_errors``)."""
        if self._job is None:
            return
        job, buf = self._job
        done = job.result()  # an unexpected error of the writer thread is raised here
        self._job = None
        self._account(done)
        if buf:
            buf.extend(self.buf)
            self.buf = buf
        if done.errors and raise_errors:
            raise StoreError(self._message(done.errors))

    def flush(self) -> None:
        """Write every buffered dataset here and now (after the flush in flight, whose
        leftovers are retried); StoreError if any could not be written."""
        self._collect(raise_errors=False)
        done = self._write_all(self.buf, self.units)
        self._account(done)
        self.last = time.monotonic()
        if done.errors:
            raise StoreError(self._message(done.errors))

    def close(self) -> None:
        """Stop the writer thread (after the flush in flight)."""
        if self._pool is not None:
            self._pool.shutdown(wait=True)
            sys.setswitchinterval(self._switch)

    def _account(self, done: _Written) -> None:
        self.stored += done.rows
        self.pending -= done.rows
        self.summary.parts.extend(done.parts)

    def _message(self, errors: list[str]) -> str:
        return ("could not store results: " + "; ".join(errors) +
                f". {self.stored} row(s) of this run were stored, {self.pending} could not "
                "be; nothing stored before was changed. Free space or fix the folder's "
                "permissions, then run again (stored cases are skipped).")

    def _write_job(self, buf: _Buffers, units: Mapping[str, dict[str, str]]) -> _Written:
        """:meth:`_write_all` on the writer thread, then the memory it freed handed back."""
        try:
            return self._write_all(buf, units)
        finally:
            _trim_memory()

    def _write_all(self, buf: _Buffers, units: Mapping[str, dict[str, str]]) -> _Written:
        """Write every dataset of ``buf``: series, then tables, then rows (rows of a task
        whose series or tables failed are held back). What is written leaves ``buf``."""
        done = _Written(0, [], [])
        root = self.opts.results_root
        failed_tasks: set[str] = set()
        for (task, ver), parts in list(buf.series.items()):
            if self._write_series(task, ver, parts, done):
                del buf.series[(task, ver)]
            else:
                failed_tasks.add(task)
        for (task, name, ver), parts in list(buf.tables.items()):
            if _write(f"table {name} of {task}", lambda p=parts, t=task, n=name, v=ver:
                      store.write_tables(p, t, v, n, provenance(), root), done):
                del buf.tables[(task, name, ver)]
            else:
                failed_tasks.add(task)
        rows_written = 0
        for (task, ver), rows in list(buf.rows.items()):
            n = _count(rows)
            if task in failed_tasks:  # rows wait for their series and tables
                done.errors.append(f"{n} row(s) of {task} held back: their series "
                                   "or tables could not be written")
                continue
            if _write(f"{n} row(s) of {task}", lambda r=rows, t=task, v=ver:
                      self._write_rows(t, v, r, units.get(t, {})), done):
                rows_written += n
                del buf.rows[(task, ver)]
        return done._replace(rows=rows_written)

    def _write_series(self, task: str, ver: str, parts: list[SeriesItem | _BlockLeft],
                      done: _Written) -> bool:
        """Write a dataset's buffered series: the cases run one by one as one block (their
        tidy rows made column-wise for all of them at once), then each batch's block, as
        parts of at most SERIES_ROWS rows made one at a time (memory stays bounded). What
        could not be written stays in ``parts``; False then."""
        root = self.opts.results_root
        items = [p for p in parts if not isinstance(p, _BlockLeft)]
        if items:
            parts[:] = [_BlockLeft(store.SeriesBlock(items)),
                        *(p for p in parts if isinstance(p, _BlockLeft))]
        while parts:
            left = parts[0]
            assert isinstance(left, _BlockLeft)
            for lo, hi in left.block.slices(SERIES_ROWS, left.lo):
                if not _write(f"series of {task}", lambda a=lo, b=hi, k=left.block:
                              store.write_series(k, a, b, task, ver, provenance(), root),
                              done):
                    return False
                left.lo = hi
                if self._pool is not None:
                    _trim_memory()  # (a part's buffers, freed on the writer thread)
            parts.pop(0)
        return True

    def _write_rows(self, task: str, version: str, rows: list[dict | pa.Table],
                    units: Mapping[str, str]) -> Any:
        spec = registry.get(task)
        provenance_ = {**provenance(), "written_at": datetime.now(UTC).isoformat()}
        if spec.outputs is not None and str(spec.version) == version:
            schema = _schema(spec.params, spec.outputs)
            pieces = [store.rows_table(list(g), schema) if is_dict else pa.concat_tables(g)
                      for is_dict, g in itertools.groupby(rows, lambda r: isinstance(r, dict))]
            return store.write_rows(task, version, pa.concat_tables(pieces), provenance_,
                                    root=self.opts.results_root)
        rows = [d for r in rows for d in ([r] if isinstance(r, dict) else r.to_pylist())]
        return store.write_part(task, rows, units, store.column_roles(units, spec.params),
                                provenance_, root=self.opts.results_root, version=version)


@cache
def _malloc_trim() -> Any:
    """glibc's malloc_trim, or None (another C library)."""
    try:
        import ctypes

        return ctypes.CDLL("libc.so.6").malloc_trim
    except (OSError, AttributeError):
        return None


def _trim_memory() -> None:
    """Give the OS the memory this thread freed: Arrow's allocator (mimalloc) keeps a heap
    per thread, and glibc an arena per thread; what the writer thread frees would otherwise
    stay in the process's RSS, unusable by the main thread (Dask's workers trim the same
    way)."""
    pa.default_memory_pool().release_unused()
    trim = _malloc_trim()
    if trim is not None:
        trim(0)


def _write(what: str, make: Any, done: _Written) -> bool:
    """Write one buffered dataset (retried once); False, noting the error, if it fails."""
    for attempt in range(2):
        try:
            p = make()
        except StoreError as exc:
            if attempt:
                done.errors.append(f"{what}: {exc}")
                return False
            time.sleep(0.2)
            continue
        if p:
            done.parts.append(p)
        return True
    return False


SERIES_ROWS = 500_000  # a vectorised batch's series go to parts of about this many rows


def _count(rows: list[dict | pa.Table]) -> int:
    return sum(1 if isinstance(r, dict) else r.num_rows for r in rows)


@cache
def _schema(params: type, outputs: tuple) -> pa.Schema:
    return store.contract_schema(params, outputs)


def check_writable(root: Path) -> None:
    """StoreError, before any work, if the results folder cannot be written."""
    try:
        root.mkdir(parents=True, exist_ok=True)
        probe = root / f".probe-{store.part_name()}"
        probe.write_bytes(b"")
        probe.unlink()
    except OSError as exc:
        raise StoreError(f"results folder {root} is not writable: "
                         f"{exc.strerror or exc}") from exc


def _todo(cases: Iterable[Case], opts: ExecOptions, summary: RunSummary,
          stored: dict[tuple[str, str], dict[str, str]], unique: bool) -> Iterator[Case]:
    """The cases to run, as they stream in: each case_id once, stored cases skipped (and
    counted in ``summary``) unless forced or listed in ``retry``. ``stored``: latest stored
    status per (task, version), read once per pair when first needed. A
    :class:`~pipeline.sweep.Sweep` does not even make the cases this leaves out."""
    resume = opts.resume and not opts.force
    seen: set[str] = set()
    checked: set[str] = set()

    def drop(cid: str, task: str, version: str) -> bool:
        if not unique:
            if cid in seen:
                summary.duplicates += 1
                return True
            seen.add(cid)
        if resume:
            key = (task, str(version))
            st = stored.get(key)
            if st is None:
                st = stored[key] = store.stored_status(task, opts.results_root, key[1])
            old = st.get(cid)
            if old is not None and old not in opts.retry:
                summary.skipped += 1
                summary.stored_counts[old] = summary.stored_counts.get(old, 0) + 1
                return True
        return False

    iterate = getattr(cases, "iterate", None)
    source = iterate(drop) if iterate is not None else \
        (c for c in cases if not drop(c.case_id, c.task, c.task_version))
    for c in source:
        if c.task not in checked:
            _check_contract(c.task)
            checked.add(c.task)
        yield c


def _released(head: list[list[Case]], rest: Iterator[list[Case]]) -> Iterator[list[Case]]:
    """``head`` then ``rest``, each unit let go of once given out (no run-long reference)."""
    while head:
        yield head.pop(0)
    yield from rest


def _check_contract(task: str) -> None:
    """A task whose contract schema cannot be built fails here, before its cases run."""
    spec = registry.get(task)
    if spec.outputs is not None:
        _schema(spec.params, spec.outputs)


def execute(cases: Iterable[Case], opts: ExecOptions) -> RunSummary:
    """Run every case not already stored (unless forced); store rows as they complete.

    ``cases``: a list, or a stream such as a :class:`~pipeline.sweep.Sweep` (then only
    counts, the ids seen and bounded buffers are kept: cases are made, filtered, batched and
    run as they come). Stored statuses are read once per (task, version).
    """
    opts = opts.checked()
    t0 = time.perf_counter()
    summary = RunSummary(total=len(cases) if isinstance(cases, Sized) else None)
    resume = opts.resume and not opts.force
    stored: dict[tuple[str, str], dict[str, str]] = {}
    listed = isinstance(cases, Sequence)
    known = getattr(cases, "tasks", None) if not listed else \
        {(c.task, str(c.task_version)) for c in cases}
    if known and (opts.backend in PROCESS_BACKENDS or opts.limited):
        # the fork server imports the tasks while the stored statuses are read below
        pool.prestart([registry.module_of(t) for t in sorted({t for t, _ in known})
                       if t in registry.names()])
    for task, ver in sorted(known or ()):
        _check_contract(task)  # before any work
        if resume:
            stored[(task, ver)] = store.stored_status(task, opts.results_root, ver)
    stream = _todo(cases, opts, summary, stored, unique=bool(getattr(cases, "unique", False)))
    if listed:  # all in memory already: exact batch sizes and progress total
        todo = list(stream)
        sizes: Mapping[str, int] = Counter(c.task for c in todo)
        units: Iterator[list[Case]] = _chunks(todo, opts, sizes)
        n_cases: int | None = len(todo)
    else:
        sizes = dict(getattr(cases, "task_counts", {}) or {})
        for (task, _), st in stored.items():  # spread what is left over the workers
            if task in sizes:
                sizes[task] = max(1, sizes[task] - len(st))
        units = _chunks(stream, opts, sizes)
        n_cases = len(cases) if isinstance(cases, Sized) and not any(stored.values()) \
            else None  # a count known up front only when nothing is stored
    workers = _workers(opts)
    head = list(itertools.islice(units, workers))  # fewer than workers: all of them
    n_workers = min(workers, max(1, len(head)))
    remote = opts.backend == "dask" and bool(opts.dask_address)  # a cluster: always use it
    pooled = bool(head) and (n_workers > 1 or remote)
    in_processes = pooled and opts.backend in ("loky", "multiprocessing", "dask") \
        or opts.limited  # a time limit runs every case in a pool worker
    ctx = RunContext(inner_n_jobs=opts.inner_n_jobs,
                     inner_prefer="threads" if in_processes else "processes")
    with contextlib.ExitStack() as stack:
        if pooled:  # reach the cluster (or start the pool) before anything is written
            stack.enter_context(backends.backend(opts))
        if head:
            check_writable(opts.results_root)
        # cases run here: flushes after the first are written by a writer thread
        writer = _Writer(opts, summary, background=not pooled and not opts.limited)
        stopped = _run_units(_released(head, units), opts, ctx, n_workers, pooled,
                             writer, summary, t0, n_cases if head else 0,
                             sorted({t for t, _ in known or ()}))
    if stopped is not None:
        raise StoreError(f"{stopped} [the run stopped at this error; the buffered rows were "
                         f"then stored on retry ({writer.stored} row(s) in all); run again "
                         "to compute the remaining cases]")
    if opts.compact_min_parts is not None and not summary.interrupted:
        _compact_written(summary, opts.compact_min_parts)
    return summary


def _compact_written(summary: RunSummary, min_parts: int) -> None:
    """Compact each dataset the run wrote a part to that now holds at least ``min_parts``
    parts under compact.AUTO_SMALL_BYTES (so later reads open a few files, not hundreds;
    larger parts cost more to read than to open). Never fails the run: its rows are stored
    already, and a compaction that cannot finish leaves the dataset as it was (or finished:
    pipeline/compact.py); one that another process is running is left to it; Ctrl-C stops
    compacting (the next compaction completes or undoes the one it stopped)."""
    t0 = time.perf_counter()
    for d in sorted({p.parent for p in summary.parts}):
        try:
            if compact.small_parts(d) < min_parts:
                continue
            done = compact.compact_dataset(d, wait=False)
        except compact.BusyError:
            summary.compact_notes.append(f"{d}: another process is compacting it")
            continue
        except KeyboardInterrupt:
            summary.compact_notes.append(
                f"{d}: compaction interrupted (no row lost; `python -m pipeline compact` "
                "finishes it)")
            break
        except Exception as exc:  # noqa: BLE001 - the rows are stored; say why, go on
            summary.compact_notes.append(f"{d}: not compacted ({type(exc).__name__}: {exc})")
            continue
        if done.parts_after < done.parts_before:
            summary.compacted.append(done)
    summary.compact_s = time.perf_counter() - t0


def _run_units(units: Iterable[list[Case]], opts: ExecOptions, ctx: RunContext,
               n_workers: int, pooled: bool, writer: _Writer, summary: RunSummary,
               t0: float, n_cases: int | None, tasks: Sequence[str] = ()
               ) -> StoreError | None:
    """Run the work units (in this process, the process pool of :mod:`pipeline.pool`, or
    joblib's threading / Dask backend) and store rows as they come; the StoreError that
    stopped the run, if any (the final flush has retried what was buffered).
    ``n_cases``: the number of cases (None if not known up front); ``tasks``: the tasks a
    pool worker imports before its first case.
    """
    stopped: StoreError | None = None
    recorder.clean_stale_temps(_temp_roots(opts))  # left by writers killed earlier
    bar = tqdm(total=n_cases, disable=not opts.progress or n_cases == 0, unit="case",
               file=sys.stderr, dynamic_ncols=True)
    try:
        if n_cases != 0 and (opts.backend in PROCESS_BACKENDS and pooled or opts.limited):
            results = pool.run_units(units, _work, (opts, ctx), n_workers if pooled else 1,
                                     opts.limit_for,
                                     lambda c, st, msg, t, w: _failed(c, st, msg, t, w, opts),
                                     setup=_warm, setup_args=(tuple(tasks), opts.record))
            with contextlib.closing(results):  # stops the pool on any exit
                _drain(results, writer, bar)
        elif not pooled:
            _drain((_work(u, opts, ctx) for u in writer.paced(units)), writer, bar)
        else:
            par = Parallel(n_jobs=n_workers,
                           backend=None if opts.backend == "dask" else opts.backend,
                           return_as="generator_unordered")
            _drain(par(delayed(_work)(u, opts, ctx) for u in units), writer, bar)
    except KeyboardInterrupt:
        summary.interrupted = True
    except StoreError as exc:
        stopped = exc  # the final flush retries what is buffered, then we stop
    finally:
        bar.close()
        summary.wall_time_s = time.perf_counter() - t0
        try:
            writer.flush()  # raises StoreError, naming what was lost, if it still fails
        finally:
            writer.close()
    return stopped


def _temp_roots(opts: ExecOptions) -> list[Path]:
    root = Path(opts.results_root)
    return [root, root.parent / "tables", root.parent / "series", Path(opts.recordings_root)]


def _drain(results: Any, writer: _Writer, bar: tqdm) -> None:
    for batch in results:
        if isinstance(batch, BatchFinished):  # a columnar batch: added and counted at once
            writer.add(batch)
            bar.update(len(batch))
            continue
        for finished in batch:
            writer.add(finished)
            bar.update(1)
