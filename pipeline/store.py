"""Parquet results store: datasets with a schema contract, written one part file per flush.

Layout (``root`` is the results folder, e.g. ``outputs/results``; tables and series live
beside it)::

    <root>/<task>/v<version>/part-*.parquet                 one row per case
    <root>/../tables/<task>/<table>/v<version>/part-*.parquet  per-case tables
    <root>/../series/<task>/v<version>/part-*.parquet       tidy time series
    <dataset's parent>/_quarantine/v<version>/...           unreadable parts moved aside

Every part of one ``v<version>`` folder has the same Arrow schema (meta, param and
declared output columns with fixed types), so pandas, pyarrow.dataset, duckdb and polars
read the folder whole. Each field carries its unit (and role) as field metadata; the
schema metadata holds the JSON summary (units, roles, provenance). Parts are written in
``.staging/``, fsynced, renamed into place and the folder fsynced; a reader never sees a
half-written part. A part that cannot be read is moved to ``_quarantine`` with a warning
and its cases count as missing.
"""

from __future__ import annotations

import base64
import contextlib
import functools
import json
import operator
import os
import re
import secrets
import socket
import time
import types
import typing
import warnings
from collections.abc import Callable, Iterable, Iterator, Mapping, Sequence
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from typing import Any

try:
    import fcntl
except ImportError:  # not POSIX: no dataset locks (compact then uses its fallback)
    fcntl = None  # type: ignore[assignment]

import numpy as np
import pandas as pd
import pyarrow as pa
import pyarrow.compute as pc
import pyarrow.parquet as pq

from tasks.result import Output, Series

DEFAULT_ROOT = Path("outputs") / "results"
META_KEY = b"mechsweep"
QUARANTINE = "_quarantine"
STAGING = ".staging"

# Columns every row has, with their units and types.
META_UNITS: dict[str, str] = {
    "case_id": "", "task": "", "task_version": "", "study": "", "label": "",
    "status": "", "message": "", "iterations": "1", "nfev": "1", "residual": "task-defined",
    "wall_time_s": "s", "started_at": "UTC", "worker_pid": "",
}
PROVENANCE_COLUMNS = ("code_version", "numpy_version", "scipy_version", "python_version",
                      "host")
TIMESTAMP = pa.timestamp("us", tz="UTC")
_ARROW: dict[str, pa.DataType] = {"float": pa.float64(), "int": pa.int64(),
                                  "bool": pa.bool_(), "str": pa.string()}
_META_TYPES: dict[str, pa.DataType] = {
    **dict.fromkeys(("case_id", "task", "task_version", "study", "label", "status",
                     "message", *PROVENANCE_COLUMNS), pa.string()),
    "iterations": pa.int64(), "nfev": pa.int64(), "worker_pid": pa.int64(),
    "residual": pa.float64(), "wall_time_s": pa.float64(), "started_at": TIMESTAMP,
}
# Tidy time series: one row per sample (and component).
SERIES_FIELDS: tuple[tuple[str, pa.DataType, str], ...] = (
    ("case_id", pa.string(), ""), ("series", pa.string(), ""),
    ("component", pa.string(), ""), ("timeline", pa.string(), ""),
    ("timeline_value", pa.float64(), "s for timeline t, 1 for iteration"),
    ("value", pa.float64(), "given by the unit column"), ("unit", pa.string(), ""),
    ("started_at", TIMESTAMP, "UTC"),
)

# Parquet settings of series parts: no dictionary for the sample values (nearly all
# distinct: the writer would build one and drop it), statistics only where a filter can
# use them (a part holds every series of its cases, under random case ids). Any Parquet
# reader reads them (plain encodings, snappy, the default of pyarrow).
SERIES_WRITE: dict[str, Any] = {
    "use_dictionary": [f[0] for f in SERIES_FIELDS if f[0] != "value"],
    "write_statistics": ["timeline_value", "value", "started_at"],
}


class StoreError(Exception):
    """Results could not be written (full disk, read-only folder...): a user-readable message."""


# ---------------------------------------------------------------- paths

def results_dir(task: str, root: str | Path = DEFAULT_ROOT) -> Path:
    """Folder of one task's results (holds one ``v<version>`` dataset per task version)."""
    return Path(root) / task


def _kind_root(root: str | Path, kind: str) -> Path:
    return Path(root) if kind == "results" else Path(root).parent / kind


def dataset_dir(task: str, version: str, root: str | Path = DEFAULT_ROOT,
                kind: str = "results", table: str | None = None) -> Path:
    """The folder of one dataset: ``kind`` is results, tables (with ``table``) or series."""
    if not re.fullmatch(r"[A-Za-z0-9._+-]+", str(version)):
        raise ValueError(f"task version {version!r}: only letters, digits and ._+- allowed")
    base = _kind_root(root, kind) / task
    return (base / table if table else base) / f"v{version}"


def _versions(base: Path) -> list[Path]:
    return sorted(p for p in base.glob("v*") if p.is_dir()) if base.is_dir() else []


def _parts_in(d: Path) -> list[Path]:
    return sorted(d.glob("part-*.parquet")) if d.is_dir() else []


def _dataset_parts(base: Path, version: str | None) -> list[Path]:
    """Parts of every (or one) version under a task/table folder, plus old flat parts."""
    dirs = [base / f"v{version}"] if version is not None else _versions(base)
    parts = [p for d in dirs for p in _parts_in(d)]
    if version is None:
        parts += _parts_in(base)  # layout before versioned datasets
    return sorted(parts, key=lambda p: p.name)


def _parts(task: str, root: str | Path, version: str | None = None) -> list[Path]:
    return _dataset_parts(results_dir(task, root), version)


# ---------------------------------------------------------------- schema contract

def _param_type(ann: Any) -> pa.DataType:
    origin, args = typing.get_origin(ann), typing.get_args(ann)
    if origin is typing.Annotated:
        return _param_type(args[0])
    if origin is typing.Literal:
        return _param_type(type(args[0]))
    if origin in (tuple, list):
        return pa.list_(_param_type(args[0]))
    if origin in (typing.Union, types.UnionType):
        return _param_type(next(a for a in args if a is not type(None)))
    for py, name in ((bool, "bool"), (int, "int"), (float, "float"), (str, "str")):
        if ann is py:
            return _ARROW[name]
    raise TypeError(f"no Parquet type for parameter annotation {ann!r}")


def _field(name: str, typ: pa.DataType, unit: str, role: str) -> pa.Field:
    return pa.field(name, typ, nullable=True,
                    metadata={b"unit": unit.encode(), b"role": role.encode()})


def contract_schema(params: type, outputs: Sequence[Output]) -> pa.Schema:
    """The fixed Arrow schema of a task version: meta, param and declared output columns."""
    fields = [_field(c, _META_TYPES[c], META_UNITS[c], "meta") for c in META_UNITS]
    fields += [_field(c, pa.string(), "", "meta") for c in PROVENANCE_COLUMNS]
    units = params.units()  # type: ignore[attr-defined]
    for name, f in params.model_fields.items():  # type: ignore[attr-defined]
        fields.append(_field(name, _param_type(f.annotation), units[name], "param"))
    taken = {f.name for f in fields}
    clash = sorted(o.name for o in outputs if o.name in taken)
    if clash:
        raise ValueError(f"declared outputs clash with meta/param columns: {clash}")
    fields += [_field(o.name, _ARROW[o.dtype], o.unit, "output") for o in outputs]
    return pa.schema(fields)


def column_units(params: type, output_units: Mapping[str, str]) -> dict[str, str]:
    """Unit of every column of a row: meta columns, the task's parameters, its outputs."""
    return {**META_UNITS, **params.units(), **output_units}  # type: ignore[attr-defined]


def column_roles(columns: Iterable[str], params: type) -> dict[str, str]:
    """Role of each column of a row (``param``, ``meta`` incl. provenance, or ``output``),
    for tasks that declare no outputs (a declared task's roles are in its contract schema)."""
    fields = params.model_fields  # type: ignore[attr-defined]
    return {c: "param" if c in fields else
            "meta" if c in META_UNITS or c in PROVENANCE_COLUMNS else "output"
            for c in columns}


def _pandas_metadata(schema: pa.Schema) -> bytes:
    """pandas metadata so plain ``pd.read_parquet`` restores nullable ints and bools."""
    return _pandas_metadata_of(schema.remove_metadata().serialize().to_pybytes())


@functools.lru_cache(maxsize=64)
def _pandas_metadata_of(serialized: bytes) -> bytes:
    """Only the columns pandas would not restore from their Arrow type alone (nullable
    ints and bools) are listed: every reader of a part parses this JSON twice (in the
    footer and inside the stored Arrow schema), and on a 52-column part the full list is
    6 KB of a 35 KB footer."""
    schema = pa.ipc.read_schema(pa.py_buffer(serialized))
    df = pa.Table.from_pylist([], schema=schema).to_pandas(types_mapper=_nullable)
    md = json.loads(pa.Table.from_pandas(df, schema=schema, preserve_index=False)
                    .schema.metadata[b"pandas"])
    md["columns"] = [c for c in md["columns"] if c["numpy_type"] in _NULLABLE_NAMES]
    return json.dumps(md).encode()


_NULLABLE_NAMES = ("Int64", "boolean")  # pandas' names of the dtypes _nullable maps to


def _nullable(t: pa.DataType) -> Any:
    return {pa.int64(): pd.Int64Dtype(), pa.bool_(): pd.BooleanDtype()}.get(t)


def _units_roles(schema: pa.Schema) -> tuple[dict[str, str], dict[str, str]]:
    md = [(f.name, f.metadata or {}) for f in schema]
    return ({n: m.get(b"unit", b"").decode() for n, m in md},
            {n: m.get(b"role", b"meta").decode() for n, m in md})


def _with_metadata(table: pa.Table, provenance: Mapping[str, Any],
                   extra: Mapping[str, Any] | None = None) -> pa.Table:
    units, roles = _units_roles(table.schema)
    meta = {"units": units, "roles": roles, "provenance": dict(provenance), **(extra or {})}
    md = {META_KEY: json.dumps(meta).encode(), b"pandas": _pandas_metadata(table.schema)}
    return table.replace_schema_metadata(md)


def rows_table(rows: Sequence[Mapping[str, Any]], schema: pa.Schema) -> pa.Table:
    """Rows as a table of exactly ``schema`` (absent columns null)."""
    return pa.Table.from_pylist(list(rows), schema=schema)


def _inferred_table(rows: Sequence[Mapping[str, Any]], units: Mapping[str, str],
                    roles: Mapping[str, str]) -> pa.Table:
    """A table typed from its values (tasks without declared outputs)."""
    df = pd.DataFrame(list(rows))
    if "started_at" in df:
        df["started_at"] = pd.to_datetime(df["started_at"], utc=True)
    for c in ("iterations", "nfev"):
        if c in df:
            df[c] = df[c].astype("Int64")
    for c in df.columns:
        if df[c].dtype != object:
            continue
        vals = df[c].dropna()
        if len(vals) and all(isinstance(v, bool) for v in vals):
            df[c] = df[c].astype("boolean")
        elif len(vals) and all(isinstance(v, int) and not isinstance(v, bool) for v in vals):
            df[c] = df[c].astype("Int64")
    t = pa.Table.from_pandas(df, preserve_index=False)
    return t.cast(pa.schema([_field(f.name, f.type, units.get(f.name, ""),
                                    roles.get(f.name, "meta")) for f in t.schema]))


def table_part(case_id: str, started_at: Any, columns: Mapping[str, np.ndarray],
               units: Mapping[str, str]) -> pa.Table:
    """One case's per-case table, keyed by ``case_id`` and ``row`` (types from its arrays)."""
    n = len(next(iter(columns.values()))) if columns else 0
    arrays = [pa.array(np.full(n, case_id, dtype=object), pa.string()),
              pa.array(np.arange(n, dtype=np.int64)),
              pa.array(np.full(n, started_at, dtype=object), TIMESTAMP)]
    fields = [_field("case_id", pa.string(), "", "meta"), _field("row", pa.int64(), "1", "meta"),
              _field("started_at", TIMESTAMP, "UTC", "meta")]
    for k, v in columns.items():
        a = pa.array(np.asarray(v))
        if pa.types.is_integer(a.type):
            a = a.cast(pa.int64())
        elif pa.types.is_floating(a.type):
            a = a.cast(pa.float64())
        arrays.append(a)
        fields.append(_field(k, a.type, units.get(k, ""), "output"))
    return pa.Table.from_arrays(arrays, schema=pa.schema(fields))


def const_str(value: str, n: int) -> pa.Array:
    """n copies of one string, built from buffers (pa.repeat goes element by element)."""
    b = value.encode()
    offsets = np.arange(n + 1, dtype=np.int32) * len(b)
    return pa.StringArray.from_buffers(n, pa.py_buffer(offsets), pa.py_buffer(b * n))


def _components(s: Series) -> tuple[Sequence[str], np.ndarray]:
    """A series' component names and its values, component-major (each one contiguous)."""
    if s.values.ndim == 1:
        return ("",), s.values
    return _comp_names(s.labels, s.kind, s.values.shape[1:]), s.values.T.reshape(-1)


def series_part(case_id: str, started_at: Any, series: Mapping[str, Series]) -> pa.Table:
    """A case's series as tidy rows (one per sample and component), built column-wise: the
    row layout the stored series have. The writer makes them for many cases at once
    (:class:`SeriesBlock`), which is tested against this."""
    cols: dict[str, list[pa.Array]] = {f[0]: [] for f in SERIES_FIELDS}
    for name, s in series.items():
        n = len(s.x)
        comps, vals = _components(s)
        m = n * len(comps)
        cols["series"].append(const_str(name, m))
        cols["component"] += [const_str(c, n) for c in comps]
        cols["timeline"].append(const_str(s.axis, m))
        cols["timeline_value"].append(pa.array(np.tile(s.x, len(comps)), pa.float64()))
        cols["value"].append(pa.array(np.asarray(vals, dtype=float), pa.float64()))
        cols["unit"].append(const_str(s.unit, m))
    total = sum(len(a) for a in cols["value"])
    cols["case_id"] = [const_str(case_id, total)]
    cols["started_at"] = [pa.repeat(pa.scalar(started_at, TIMESTAMP), total)]
    schema = pa.schema([_field(n, t, u, "meta" if n in ("case_id", "started_at") else "output")
                        for n, t, u in SERIES_FIELDS])
    arrays = [pa.chunked_array(cols[n], t) for n, t, _ in SERIES_FIELDS]
    return pa.Table.from_arrays(arrays, schema=schema).combine_chunks()


@functools.cache
def _series_schema() -> pa.Schema:
    return pa.schema([_field(n, t, u, "meta" if n in ("case_id", "started_at") else "output")
                      for n, t, u in SERIES_FIELDS])


def _comp_names(labels: Sequence[str], kind: str, tail: tuple[int, ...]) -> Sequence[str]:
    """Component names of a series of values shape ``(n, *tail)``: "" for a 1-D one."""
    if not tail:
        return ("",)
    return labels or (("x", "y", "z") if kind == "points3d" else
                      tuple(str(i) for i in range(tail[0])))


_SERIES_SIG = operator.attrgetter("axis", "unit", "labels", "kind")
_VALUES, _X, _NDIM = (operator.attrgetter(a) for a in ("values", "x", "ndim"))


def _group_series(items: Sequence[tuple[str, Any, Mapping[str, Series]]]
                  ) -> dict[tuple[Any, ...], tuple[Any, Any, list[Any], list[Any]]]:
    """The series of many cases grouped by layout (name, timeline, unit, components): per
    group the series' positions (in case-major, dict order), cases, x and value arrays."""
    return _group_alike(items) or _group_each(items)


def _group_alike(items: Sequence[tuple[str, Any, Mapping[str, Series]]]
                 ) -> dict[tuple[Any, ...], tuple[Any, Any, list[Any], list[Any]]] | None:
    """:func:`_group_series` when every case has series of the same names in the same order,
    each name of one layout (the usual batch), looked at a name at a time; None otherwise."""
    dicts = [i[2] for i in items]
    if not dicts:
        return None
    names = tuple(dicts[0])
    m, n = len(names), len(dicts)
    if not m or set(map(tuple, dicts)) != {names}:
        return None
    groups = {}
    cases = np.arange(n, dtype=np.int64)
    for j, name in enumerate(names):
        ss = list(map(operator.itemgetter(name), dicts))
        sigs = set(map(_SERIES_SIG, ss))
        vs = list(map(_VALUES, ss))
        ndims = set(map(_NDIM, vs))
        if len(sigs) != 1 or len(ndims) != 1:
            return None
        tails = {v.shape[1:] for v in vs} if ndims != {1} else {()}
        if len(tails) != 1:
            return None
        (axis, unit, labels, kind), (tail,) = sigs.pop(), tails
        groups[(name, axis, unit, labels, kind, tail)] = (
            cases * m + j, cases, list(map(_X, ss)), vs)
    return groups


def _group_each(items: Sequence[tuple[str, Any, Mapping[str, Series]]]
                ) -> dict[tuple[Any, ...], tuple[Any, Any, list[Any], list[Any]]]:
    """:func:`_group_series` series by series (any mix of names and layouts)."""
    groups: dict[tuple[Any, ...], tuple[list[int], list[int], list[Any], list[Any]]] = {}
    i = 0
    for k, (_, _, series) in enumerate(items):
        for name, s in series.items():
            v = s.values
            sig = (name, s.axis, s.unit, s.labels, s.kind, v.shape[1:])
            g = groups.get(sig)
            if g is None:
                g = groups[sig] = ([], [], [], [])
            g[0].append(i)
            g[1].append(k)
            g[2].append(s.x)
            g[3].append(v)
            i += 1
    return groups


class _Layout:
    """The series of one layout (name, timeline, unit, components) over a block's cases."""

    def __init__(self, key: tuple[Any, ...], members: tuple[Any, Any, list[Any], list[Any]]):
        name, axis, unit, labels, kind, tail = key
        pos, case, self.xs, self.vs = members
        self.pos, self.case = np.asarray(pos, np.int64), np.asarray(case, np.int64)
        self.lens = np.fromiter(map(len, self.xs), np.int64, len(self.xs))
        self.comps = _comp_names(labels, kind, tail)
        self.width = tail[0] if tail else 1
        self.tail = tail
        self.keys = [(name, c, axis, unit) for c in self.comps]
        self.x0 = self.v0 = np.zeros(0, np.int64)  # first sample in the block's sources

    def copy_into(self, src_x: np.ndarray, src_v: np.ndarray, bx: int, bv: int) -> None:
        """Copy the series' arrays into the block's sources from offsets bx and bv (then
        let go of them)."""
        start = np.cumsum(self.lens) - self.lens
        self.x0, self.v0 = bx + start, bv + start * self.width
        n = int(self.lens.sum())
        if n:
            np.concatenate(self.xs, out=src_x[bx:bx + n])
            w, out = self.width, src_v[bv:bv + n * self.width]
            if not self.tail:  # 1-D values
                np.concatenate(self.vs, out=out)
            elif len(self.tail) == 1 and w:  # (n_i, w) values: their rows end to end
                np.concatenate(self.vs, out=out.reshape(n, w))
            else:
                np.concatenate([v.reshape(-1) for v in self.vs], out=out)
        self.xs = self.vs = []


def _floats(n: int) -> np.ndarray:
    """A float64 array of n values in Arrow's memory pool (not the C heap the task's arrays
    come from, so a block written while the next batch runs does not fragment it)."""
    return np.frombuffer(pa.allocate_buffer(8 * n), dtype=np.float64) if n else np.zeros(0)


class SeriesBlock:
    """The tidy time series of many cases, columnar: each series' timeline and values copied
    once, end to end, into one source array each (the task's arrays are let go of), and
    per layout where each case's samples start there. Tidy tables of whole cases are made
    from it a slice at a time (:meth:`table`) in the row order of :func:`series_part`,
    case after case; the string columns are made only then, in Arrow."""

    def __init__(self, items: Sequence[tuple[str, Any, Mapping[str, Series]]]):
        self.case_ids = pa.array([i[0] for i in items], pa.string())
        stamps = [i[1] for i in items]
        self.started = pa.repeat(pa.scalar(stamps[0], TIMESTAMP), len(stamps)) \
            if stamps and all(s is stamps[0] for s in stamps) else pa.array(stamps, TIMESTAMP)
        self._layouts = [_Layout(k, m) for k, m in _group_series(items).items()]
        keys = [k for g in self._layouts for k in g.keys]
        self.keys = [pa.array(list(col), pa.string()) for col in zip(*keys, strict=True)] \
            if keys else [pa.array([], pa.string())] * 4
        rows = np.zeros(len(items), np.int64)  # tidy rows of each case
        nx = [int(g.lens.sum()) for g in self._layouts]
        self._src_x = _floats(sum(nx))
        self._src_v = _floats(sum(n * g.width for n, g in zip(nx, self._layouts,
                                                              strict=True)))
        bx = bv = 0
        for n, g in zip(nx, self._layouts, strict=True):
            np.add.at(rows, g.case, g.lens * len(g.comps))
            g.copy_into(self._src_x, self._src_v, bx, bv)
            bx, bv = bx + n, bv + n * g.width
        self._cum = np.concatenate([[0], np.cumsum(rows)])

    @property
    def num_rows(self) -> int:
        return int(self._cum[-1])

    def __len__(self) -> int:
        return len(self.case_ids)

    def slices(self, max_rows: int, start: int = 0) -> list[tuple[int, int]]:
        """Case ranges [lo, hi) from case ``start`` on, each of whole cases making at most
        ``max_rows`` tidy rows (at least one case)."""
        cum, out, lo = self._cum, [], start
        while lo < len(self):
            hi = int(np.searchsorted(cum, cum[lo] + max_rows, side="right")) - 1
            hi = min(max(hi, lo + 1), len(self))
            out.append((lo, hi))
            lo = hi
        return out

    def _segments(self, lo: int, hi: int) -> list[np.ndarray]:
        """Cases [lo, hi): their segments in row order (case, key, length, first sample in
        the x and value sources, value stride)."""
        segs = []
        base_key = 0
        for g in self._layouts:
            m0, m1 = np.searchsorted(g.case, [lo, hi])
            n = int(m1 - m0)
            for j in range(len(g.comps)):
                segs.append((g.pos[m0:m1], np.full(n, j, np.int64), g.case[m0:m1],
                             np.full(n, base_key + j, np.int64), g.lens[m0:m1],
                             g.x0[m0:m1], g.v0[m0:m1] + j, np.full(n, g.width, np.int64)))
            base_key += len(g.comps)
        cols = [np.concatenate(c) for c in zip(*segs, strict=True)] if segs else \
            [np.zeros(0, np.int64)] * 8
        order = np.lexsort((cols[1], cols[0]))  # by position, then component
        return [c[order] for c in cols[2:]]

    def table(self, lo: int = 0, hi: int | None = None, dictionary: bool = False,
              pool: pa.MemoryPool | None = None) -> pa.Table:
        """The tidy rows of cases [lo, hi) (all by default), as :func:`series_part` has them;
        with ``dictionary`` the string columns dictionary-encoded (what they are in the
        Parquet file anyway; :func:`write_series` stores them as strings). ``pool``: the
        Arrow memory pool of the arrays made (default: Arrow's)."""
        hi = len(self) if hi is None else hi
        case, key, lens, x0, v0, width = self._segments(lo, hi)
        src_x, src_v = self._src_x, self._src_v
        seg = np.repeat(np.arange(len(lens)), lens)  # each row's segment
        t = np.arange(len(seg)) - np.repeat(np.cumsum(lens) - lens, lens)  # sample in it
        timeline_value, value = src_x[x0[seg] + t], src_v[v0[seg] + t * width[seg]]
        case_i = pa.array(np.repeat(case.astype(np.int32), lens))
        key_i = pa.array(np.repeat(key.astype(np.int32), lens))
        started = pc.take(self.started, case_i, memory_pool=pool)
        if dictionary:
            dic = pa.DictionaryArray.from_arrays
            case_id = dic(pa.array(np.repeat((case - lo).astype(np.int32), lens)),
                          self.case_ids.slice(lo, hi - lo))
            series, comp, axis, unit = (dic(key_i, k) for k in self.keys)
        else:
            case_id = self.case_ids.take(case_i)
            series, comp, axis, unit = (k.take(key_i) for k in self.keys)
        arrays = [case_id, series, comp, axis, pa.array(timeline_value), pa.array(value),
                  unit, started]
        schema = _series_schema()
        if dictionary:
            schema = pa.schema([f.with_type(a.type) for f, a in zip(schema, arrays,
                                                                   strict=True)])
        return pa.Table.from_arrays(arrays, schema=schema)


def series_batch(items: Sequence[tuple[str, Any, Mapping[str, Series]]]) -> pa.Table:
    """The series of many cases ((case_id, started_at, series) each) as one tidy table: the
    rows of ``series_part`` of each case, concatenated, built column-wise for the batch."""
    return SeriesBlock(items).table()


# ---------------------------------------------------------------- writing

_HOST = re.sub(r"[^A-Za-z0-9.-]", "_", socket.gethostname() or "host")[:40]


def part_name() -> str:
    """A part file name no other writer can produce: UTC time, host, pid, random token."""
    stamp = time.strftime("%Y%m%dT%H%M%S", time.gmtime())
    return f"part-{stamp}-{_HOST}-{os.getpid()}-{secrets.token_hex(8)}.parquet"


def _fsync_dir(d: Path) -> None:
    try:
        fd = os.open(d, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def lock_path(d: Path) -> Path:
    """The lock file of dataset folder ``d`` (beside it, hidden)."""
    return d.parent / f".{d.name}.lock"


@contextlib.contextmanager
def locked(d: Path, exclusive: bool, path: Path | None = None,
           wait: bool = True) -> Iterator[None]:
    """Hold dataset ``d``'s lock: shared while a writer renames a part in, exclusive while
    ``compact`` swaps the folder (so no part lands in the folder being swapped out).
    ``path``: another lock file (compact's own); ``wait=False``: BlockingIOError if held.
    A lock is released when its process dies."""
    if fcntl is None:
        yield
        return
    fd = os.open(path or lock_path(d), os.O_RDWR | os.O_CREAT, 0o644)
    try:
        fcntl.flock(fd, (fcntl.LOCK_EX if exclusive else fcntl.LOCK_SH)
                    | (0 if wait else fcntl.LOCK_NB))
        yield
    finally:
        os.close(fd)  # releases the lock


def _write_file(table: pa.Table, f: Any, stored_schema: pa.Schema | None = None,
                **options: Any) -> None:
    """Write ``table`` as Parquet to the open file ``f`` (``options``: of
    ``pyarrow.parquet.write_table``). ``stored_schema``: the Arrow schema readers get (its
    metadata included), when the table holds dictionary-encoded strings that are stored as
    strings: Parquet dictionary-encodes string columns anyway, so the file is the one the
    plain strings give, written without hashing every value again. The writer's buffers
    come from the C allocator (see :func:`write_series`)."""
    options.setdefault("memory_pool", pa.system_memory_pool())
    if stored_schema is None:
        pq.write_table(table, f, **options)
        return
    md = dict(stored_schema.metadata or {})
    md[b"ARROW:schema"] = base64.b64encode(stored_schema.serialize().to_pybytes())
    with pq.ParquetWriter(f, table.schema, store_schema=False, **options) as w:
        w.write_table(table)
        w.add_key_value_metadata(md)


def write_table(table: pa.Table, dest: Path, **options: Any) -> Path:
    """Write a table as a new part in folder ``dest``: staged, fsynced, renamed, dir fsynced.
    ``options``: of :func:`_write_file`.

    Raises StoreError (nothing left behind) if it cannot be written.
    """
    name = part_name()
    staging = dest.parent / STAGING
    tmp = staging / f"{name}.tmp"
    try:
        dest.mkdir(parents=True, exist_ok=True)
        staging.mkdir(exist_ok=True)
        with open(tmp, "wb") as f:
            _write_file(table, f, **options)
            f.flush()
            os.fsync(f.fileno())
        with locked(dest, exclusive=False):
            os.replace(tmp, dest / name)
    except OSError as exc:
        with contextlib.suppress(OSError):
            tmp.unlink(missing_ok=True)
        raise StoreError(f"cannot write {table.num_rows} row(s) to {dest}: "
                         f"{exc.strerror or exc}") from exc
    _fsync_dir(dest)
    return dest / name


def write_part(task: str, rows: list[dict[str, Any]], units: Mapping[str, str],
               roles: Mapping[str, str], provenance: Mapping[str, Any],
               root: str | Path = DEFAULT_ROOT, schema: pa.Schema | None = None,
               version: str | None = None) -> Path | None:
    """Write case rows of one task version as one new part; returns its path (None if none).

    With ``schema`` (the task's contract) the part has exactly that schema; without, the
    column types are inferred from the values. ``version`` defaults to the rows'
    ``task_version``.
    """
    if not rows:
        return None
    version = str(version if version is not None else rows[0].get("task_version") or "0")
    table = rows_table(rows, schema) if schema is not None else \
        _inferred_table(rows, units, roles)
    return write_table(_with_metadata(table, provenance), dataset_dir(task, version, root))


def write_rows(task: str, version: str, table: pa.Table, provenance: Mapping[str, Any],
               root: str | Path = DEFAULT_ROOT) -> Path | None:
    """Write case rows already in a table (the task's contract schema) as one new part."""
    if not table.num_rows:
        return None
    return write_table(_with_metadata(table, provenance), dataset_dir(task, version, root))


def write_tables(parts: Sequence[pa.Table], task: str, version: str, table: str,
                 provenance: Mapping[str, Any], root: str | Path = DEFAULT_ROOT) -> Path:
    """Write buffered per-case tables (one case's rows of the task's table ``table`` each)
    as one new part file of that table's dataset."""
    whole = pa.concat_tables(list(parts), promote_options="default")
    return write_table(_with_metadata(whole, provenance),
                       dataset_dir(task, version, root, "tables", table))


def write_series(block: SeriesBlock, lo: int, hi: int, task: str, version: str,
                 provenance: Mapping[str, Any], root: str | Path = DEFAULT_ROOT) -> Path:
    """Write the tidy series of cases [lo, hi) of a block as one new series part (the
    schema, metadata and plain strings of :func:`series_part`'s rows). Its buffers come
    from the C allocator, not Arrow's default (mimalloc keeps a heap per thread: what a
    writer thread frees there would stay in the process's memory)."""
    stored = _with_metadata(_series_schema().empty_table(), provenance).schema
    pool = pa.system_memory_pool()
    table = block.table(lo, hi, dictionary=True, pool=pool).replace_schema_metadata(
        stored.metadata)
    return write_table(table, dataset_dir(task, version, root, "series"),
                       stored_schema=stored, **SERIES_WRITE)


# ---------------------------------------------------------------- reading

def quarantine(path: Path, reason: str) -> Path | None:
    """Move an unreadable part to ``<dataset parent>/_quarantine/<version>/`` with a warning."""
    d = path.parent
    qdir = (d.parent / QUARANTINE / d.name) if d.name.startswith("v") else d / QUARANTINE
    dest: Path | None = qdir / path.name
    try:
        qdir.mkdir(parents=True, exist_ok=True)
        os.replace(path, dest)  # type: ignore[arg-type]
    except OSError:
        dest = None
    where = f"moved to {dest}" if dest else "could not be moved (left in place, ignored)"
    warnings.warn(f"mechsweep: unreadable part file {path} ({reason}) {where}; its cases "
                  "count as missing", RuntimeWarning, stacklevel=3)
    return dest


def _open(path: Path, columns: Sequence[str] | None = None,
          filters: Any = None) -> pa.Table | str | None:
    """A part's table (or some columns), the reason it is unreadable, or None if it is gone
    (moved away by another reader meanwhile). One open: footer and data."""
    try:
        with open(path, "rb") as fh:  # a small part in one read: fewer, larger reads
            small = os.fstat(fh.fileno()).st_size <= SMALL_PART_BYTES
            data = fh.read() if small else None
        f = pq.ParquetFile(pa.BufferReader(data) if data is not None else path)
        schema = f.schema_arrow
        if META_KEY not in (schema.metadata or {}) or "case_id" not in schema.names:
            return "not a mechsweep part: no case_id column or metadata"
        cols = None if columns is None else [c for c in columns if c in schema.names]
        if filters is not None:
            return pq.read_table(path, columns=cols, filters=filters)
        return f.read(columns=cols, use_threads=False)
    except (OSError, pa.ArrowException, ValueError) as exc:
        if not path.exists():
            return None
        return f"{type(exc).__name__}: {exc}"


SMALL_PART_BYTES = 1 << 22  # parts up to 4 MiB are read whole, then parsed in memory
READ_THREADS = 3  # threads reading parts at once (I/O and decoding release the GIL)


def _read_all(parts: Sequence[Path] | Callable[[], Sequence[Path]],
              columns: Sequence[str] | None = None, filters: Any = None) -> list[pa.Table]:
    """The readable parts' tables, in order, read a few at a time; unreadable parts are
    quarantined (one warning each, in order) and left out.

    ``parts`` may be a function listing them: then, if a listed part is gone when it is
    opened (``compact`` merged it meanwhile), the parts are listed and read again. A part
    whose rows a merged part read with it holds (its ``compacted_from``) is left out, so
    every row is read once while a compaction commits.
    """
    relist = parts if callable(parts) else None
    for attempt in range(5):
        listed = list(relist() if relist else parts)  # type: ignore[operator]
        if len(listed) < 2:
            got = [_open(p, columns, filters) for p in listed]
        else:  # contiguous runs of parts per task: a hand-over per part cost more than it
            n = min(READ_THREADS, len(listed))
            size = -(-len(listed) // (4 * n))
            runs = [listed[i:i + size] for i in range(0, len(listed), size)]
            with ThreadPoolExecutor(n) as pool:
                done = pool.map(lambda run: [_open(p, columns, filters) for p in run], runs)
                got = [t for tables in done for t in tables]
        gone = any(t is None for t in got)
        if gone and relist is not None and attempt < 4:
            continue
        merged: set[str] = set()
        out: list[tuple[Path, pa.Table]] = []
        for p, t in zip(listed, got, strict=True):
            if isinstance(t, str):
                quarantine(p, t)
            elif t is not None:
                merged.update(_shared_meta(t).get("compacted_from", ()))
                out.append((p, t))
        return [t for p, t in out if p.name not in merged]
    return []  # not reached


def _meta(t: pa.Table | pa.Schema) -> dict[str, Any]:
    """A part's mechsweep metadata (a fresh dict: callers may change it)."""
    schema = t if isinstance(t, pa.Schema) else t.schema
    return json.loads((schema.metadata or {}).get(META_KEY, b"{}"))


def _shared_meta(t: pa.Table) -> dict[str, Any]:
    """:func:`_meta` without the part's ``written_at`` (null in it), parsed once for all
    parts that differ only there (the parts of one run); read only: the dict is shared."""
    raw = (t.schema.metadata or {}).get(META_KEY, b"{}")
    return _meta_of(_WRITTEN_AT.sub(b'"written_at": null', raw))


_WRITTEN_AT = re.compile(rb'"written_at": "[^"]*"')


@functools.lru_cache(maxsize=256)
def _meta_of(raw: bytes) -> dict[str, Any]:
    return json.loads(raw)


def _frame(parts: Sequence[Path] | Callable[[], Sequence[Path]],
           columns: Sequence[str] | None = None,
           where: pc.Expression | None = None) -> pd.DataFrame:
    """Parts as one DataFrame, converted once from one Arrow table, so a column's dtype does
    not depend on how rows were grouped into parts (an all-null part stays float).
    ``columns``: read only these; ``where``: keep only the rows it selects."""
    tables, units, roles = [], {}, {}
    for t in _read_all(parts, columns):
        meta = _shared_meta(t)
        units.update(meta.get("units", {}))
        roles.update(meta.get("roles", {}))
        if where is not None and t.num_rows:
            t = t.filter(where)  # a filter on an unknown column raises (ArrowInvalid)
        if t.num_rows:
            tables.append(t)
    if tables:
        try:
            whole = pa.concat_tables(tables, promote_options="permissive")
            df = whole.to_pandas(types_mapper=_nullable)
        except (pa.ArrowInvalid, pa.ArrowTypeError):  # old parts of clashing types
            df = pd.concat([t.to_pandas(types_mapper=_nullable) for t in tables],
                           ignore_index=True, sort=False)
    else:
        df = pd.DataFrame(columns=list(META_UNITS))
    df.attrs["units"], df.attrs["roles"] = units, roles
    return df


def stored_status(task: str, root: str | Path = DEFAULT_ROOT,
                  version: str | None = None) -> dict[str, str]:
    """Latest stored status per case_id (reads only case_id, status, started_at).

    The latest is the row with the greatest ``started_at`` (the last part in name order on a
    tie); a row without ``started_at`` counts only for a case that has no other row.
    """
    frames = []
    for t in _read_all(lambda: _parts(task, root, version),
                       ["case_id", "status", "started_at"]):
        n = t.num_rows
        if not n:
            continue
        st = t.column("status") if "status" in t.column_names else pa.array(["ok"] * n)
        when = t.column("started_at") if "started_at" in t.column_names else \
            pa.nulls(n, TIMESTAMP)
        frames.append(pa.table({"case_id": t.column("case_id"), "status": st,
                                "started_at": pc.cast(when, TIMESTAMP)}))
    if not frames:
        return {}
    df = pa.concat_tables(frames, promote_options="permissive").to_pandas()
    df = df.sort_values("started_at", kind="stable", na_position="first") \
        .drop_duplicates("case_id", keep="last")
    codes, names = pd.factorize(df["status"])  # one str object per status, not per case
    return dict(zip(df["case_id"].tolist(), names.to_numpy(object)[codes].tolist(),
                    strict=True))


def stored_case_ids(task: str, root: str | Path = DEFAULT_ROOT) -> set[str]:
    """Case ids already stored for a task (reads only the case_id column)."""
    ids: set[str] = set()
    for t in _read_all(lambda: _parts(task, root), ["case_id"]):
        ids.update(t.column("case_id").to_pylist())
    return ids


def _latest(df: pd.DataFrame) -> pd.DataFrame:
    attrs = df.attrs
    df = df.sort_values("started_at", kind="stable")
    if not df["case_id"].is_unique:  # (a quick check: most datasets hold each case once)
        df = df.drop_duplicates("case_id", keep="last")
    df = df.reset_index(drop=True)
    df.attrs = attrs
    return df


def _expression(filters: Any) -> pc.Expression | None:
    """A pyarrow expression from one, or from pandas-style tuples (``[("status", "==",
    "ok")]``, a list of lists for OR), as ``pd.read_parquet(filters=...)`` takes them."""
    if filters is None or isinstance(filters, pc.Expression):
        return filters
    return pq.filters_to_expression(filters)


def _filter_columns(filters: Any) -> list[str] | None:
    """Columns pandas-style filter tuples use ([] without filters; None for an expression,
    whose columns are not listed: then every column is read)."""
    if filters is None:
        return []
    if isinstance(filters, pc.Expression):
        return None
    groups = filters if filters and isinstance(filters[0], list) else [filters]
    return [str(t[0]) for g in groups for t in g]


def _results_root(root: str | Path, fn: str, task: str) -> None:
    """A results folder that does not exist is a wrong path, not an empty dataset."""
    if not Path(root).is_dir():
        raise FileNotFoundError(
            f"{fn}({task!r}, root={str(root)!r}): no such results folder (a run writes "
            f"<output_dir>/results; the task's name comes first, then the folder)")


def load_results(task: str, root: str | Path = DEFAULT_ROOT, latest: bool = True,
                 version: str | None = None, columns: Sequence[str] | None = None,
                 filters: Any = None) -> pd.DataFrame:
    """Stored rows of a task (one ``version``, or all) as a DataFrame; latest row per case_id
    unless latest=False. Units and roles are in ``df.attrs["units"]`` / ``["roles"]``.

    ``columns``: read only these columns (the others are never read). ``filters``: a pyarrow
    expression or pandas-style tuples; with ``latest`` they select among each case's latest
    rows (an older row that matches is not returned in place of a newer one that does not).
    A ``root`` that does not exist raises FileNotFoundError; a task with nothing stored
    there gives an empty frame.
    """
    _results_root(root, "load_results", task)

    def parts() -> list[Path]:
        return _parts(task, root, version)

    where = _expression(filters)
    used = _filter_columns(filters)
    read = None if columns is None or used is None else list(dict.fromkeys(
        [*columns, *used, *(("case_id", "started_at") if latest else ())]))
    df = _frame(parts, read, where)
    if latest and len(df):
        if where is not None:  # keep only rows that are their case's newest run
            newest = _frame(parts, ["case_id", "started_at"]).groupby("case_id")["started_at"]
            df = df[df["started_at"].to_numpy() == df["case_id"].map(newest.max()).to_numpy()]
        df = _latest(df)
    if columns is not None:
        missing = [c for c in columns if c not in df.columns]
        if missing and parts():
            raise KeyError(f"load_results({task!r}): no column(s) {missing}")
        attrs = df.attrs
        df = df[[c for c in columns if c in df.columns]]
        df.attrs = attrs
    return df


def _latest_run(df: pd.DataFrame, keys: Sequence[str]) -> pd.DataFrame:
    """Only the rows of each case's newest run."""
    attrs = df.attrs
    newest = df.groupby("case_id")["started_at"].transform("max")
    df = (df[df["started_at"] == newest].drop_duplicates(list(keys), keep="last")
          .reset_index(drop=True))
    df.attrs = attrs
    return df


def load_table(task: str, table: str, root: str | Path = DEFAULT_ROOT,
               version: str | None = None) -> pd.DataFrame:
    """A task's per-case table (e.g. a Pareto front): one row per entry, with ``case_id`` and
    ``row``; for each case only the rows of its latest run. ``root``: the results folder
    (FileNotFoundError if it does not exist)."""
    _results_root(root, "load_table", task)

    def parts() -> list[Path]:
        found = _dataset_parts(_kind_root(root, "tables") / task / table, version)
        if version is None:
            found += _parts_in(results_dir(task, root) / table)  # layout before this one
        return found

    df = _frame(parts)
    if len(df):
        attrs = df.attrs
        df = _latest_run(df, ["case_id", "row"]).sort_values(["case_id", "row"]) \
            .reset_index(drop=True)
        df.attrs = attrs
    return df


def table_names(task: str, root: str | Path = DEFAULT_ROOT) -> list[str]:
    """Names of a task's per-case tables stored beside ``root`` (e.g. ``pareto``)."""
    base = _kind_root(root, "tables") / task
    names = {p.name for p in base.iterdir() if p.is_dir() and _dataset_parts(p, None)} \
        if base.is_dir() else set()
    old = results_dir(task, root)
    if old.is_dir():
        names |= {p.name for p in old.iterdir() if p.is_dir() and _parts_in(p)
                  and not re.fullmatch(r"v\d.*", p.name)}
    return sorted(names)


def load_series(task: str, case_id: str | None = None, root: str | Path = DEFAULT_ROOT,
                version: str | None = None) -> pd.DataFrame:
    """A task's time series as tidy rows: case_id, series, component, timeline,
    timeline_value (s, or iteration number), value, unit, started_at; for each case only its
    latest run. ``root`` is the results folder (series live in ``<root>/../series``;
    FileNotFoundError if it does not exist)."""
    _results_root(root, "load_series", task)
    filters = [("case_id", "==", case_id)] if case_id is not None else None
    frames = [t.to_pandas() for t in _read_all(
        lambda: _dataset_parts(_kind_root(root, "series") / task, version), filters=filters)
        if t.num_rows]
    if not frames:
        return pd.DataFrame(columns=[f[0] for f in SERIES_FIELDS])
    df = pd.concat(frames, ignore_index=True)
    newest = df.groupby("case_id")["started_at"].transform("max")
    return df[df["started_at"] == newest].reset_index(drop=True)


def tasks_in(root: str | Path = DEFAULT_ROOT) -> list[str]:
    """Tasks that have a dataset under root."""
    r = Path(root)
    return sorted(p.name for p in r.iterdir() if p.is_dir() and _parts(p.name, r)) \
        if r.is_dir() else []


def read_metadata(task: str, root: str | Path = DEFAULT_ROOT) -> list[dict[str, Any]]:
    """Schema metadata (units, roles, provenance) of each part file, oldest first."""
    out = []
    for p in _parts(task, root):
        try:
            schema = pq.read_schema(p)
        except (OSError, pa.ArrowException) as exc:
            quarantine(p, f"{type(exc).__name__}: {exc}")
            continue
        out.append(_meta(schema))
    return out
