"""rerun recordings: one ``.rrd`` per case, one ``.rbl`` blueprint per series layout.

Series named ``group/name`` are logged at entity ``/group/name`` on their own timeline
(``t``, a duration in s, or ``iteration``, a sequence); the case's metadata is a text
document at ``/case``. A case's file is written in one pass with rerun's native chunk
layer (``rerun_bindings``: the ``Chunk.from_columns`` and ``LazyChunkStream.write_rrd``
of ``rerun.chunk`` without importing ``rerun``, which takes 0.3-1 s; no recording stream,
no threads), to a temporary name renamed when complete.

The blueprint (which views, their names and timelines) depends only on the task and the
layout of its series (names, units, timelines, columns), so a writer saves the layout
once per folder as ``<task>/blueprint-<layout>.json`` and the blueprint itself,
``blueprint-<layout>.rbl`` beside it, is built from that when first opened: by
``python -m pipeline.record FILE.rrd`` (which passes the matching ``.rbl`` to the viewer)
or ``python -m pipeline.record --blueprints DIR`` (all missing ones; then
``rerun FILE.rrd DIR/<task>/blueprint-<layout>.rbl`` works too). Sweeps thus never import
rerun's Python package. Blueprint rules: one unit per view (a
group with series in m and N becomes two views; dimensionless series get a view each),
each view holds series of one timeline, the time panel opens on ``t`` when the case has
time histories, and series on another timeline (a solver's ``iteration``) are drawn as
static bar charts against it, so no view is empty (rerun 0.41 plots a time series only
against the one active timeline); the case's metadata is a text view; more than 9 views
are split into tabs, whole groups per tab.
"""

from __future__ import annotations

import contextlib
import functools
import hashlib
import json
import os
import re
import secrets
import socket
import subprocess
import sys
import tempfile
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pyarrow as pa

from pipeline.backends import pid_alive
from tasks.result import Series

DEFAULT_ROOT = Path("outputs") / "recordings"
APP_ID = "mechsweep"
STALE_TMP_S = 600.0
"""A temporary file older than this (s), or left by a dead process of this host, is removed."""

_HOST = socket.gethostname().replace("@", "_")
_TMP_RE = re.compile(r"^\.tmp-(\d+)-[0-9a-f]+@([^@]*)@")


def recording_path(task: str, case_id: str, root: str | Path = DEFAULT_ROOT) -> Path:
    """Where the recording of one case lives."""
    return Path(root) / task / f"{case_id}.rrd"


def app_id(task: str) -> str:
    """The rerun application id of a task's recordings (one blueprint per application)."""
    return f"{APP_ID}_{task}"


# --- layout and blueprint ---------------------------------------------------------------

@dataclass(frozen=True)
class ViewSpec:
    """One view of a blueprint: its kind, title, timeline and entity paths."""

    kind: str  # "timeseries", "bars" (static copy of a secondary timeline), "3d", "text"
    name: str
    timeline: str | None
    entities: tuple[str, ...]
    unit: str = ""


def _layout_key(series: Mapping[str, Series]) -> tuple:
    """What the blueprint depends on: per series its name, kind, unit, timeline, the shape
    of one row of values (() or (k,)) and the labels."""
    return tuple((n, s.kind, s.unit, s.axis, s.values.shape[1:], s.labels)
                 for n, s in series.items())


def _spec_series(key: tuple) -> dict[str, Series]:
    """Stand-in series (one row of zeros) of a layout key: enough to build its blueprint."""
    return {n: Series(np.zeros(1), np.zeros((1, *shape)), unit, axis=axis,
                      labels=tuple(labels), kind=kind)
            for n, kind, unit, axis, shape, labels in key}


def _group(name: str) -> str:
    return name.split("/", 1)[0]


def _leaf(name: str) -> str:
    return name.rsplit("/", 1)[-1]


def _unit_text(unit: str) -> str:
    return unit if unit else "-"


def primary_timeline(series: Mapping[str, Series]) -> str:
    """The timeline the viewer opens on: ``t`` if any series is a time history."""
    axes = [s.axis for s in series.values()]
    return "t" if "t" in axes else axes[0]


def _view_keys(series: Mapping[str, Series]) -> dict[tuple[str, str, str], list[str]]:
    """Scalar series grouped into views: (group, unit, timeline) -> series names."""
    keys: dict[tuple[str, str, str], list[str]] = {}
    for name, s in series.items():
        if s.kind != "points3d":
            # dimensionless series (unit "1") are of different kinds: one view each
            g = name if s.unit == "1" else _group(name)
            keys.setdefault((g, s.unit, s.axis), []).append(name)
    return keys


def view_specs(series: Mapping[str, Series]) -> list[ViewSpec]:
    """The views of a case's blueprint, in display order (see the module docstring)."""
    primary = primary_timeline(series)
    keys = _view_keys(series)
    views: list[ViewSpec] = [ViewSpec("text", "case", None, ("/case",))]
    for name, s in series.items():
        if s.kind == "points3d":
            views.append(ViewSpec("3d", f"{name} [{_unit_text(s.unit)}]", s.axis,
                                  (f"/{name}", f"/{name}_path"), s.unit))
    secondary: list[ViewSpec] = []
    for (g, unit, axis), names in keys.items():
        if names == [g]:  # a series of its own view (dimensionless, or ungrouped)
            title = f"{g} [{_unit_text(unit)}]"
        else:
            title = f"{g} [{_unit_text(unit)}]: {', '.join(_leaf(n) for n in names)}"
        if axis == primary:
            views.append(ViewSpec("timeseries", title, axis, tuple(f"/{n}" for n in names),
                                  unit))
        else:  # a time series view plots only the active timeline: bars work on any
            secondary.append(ViewSpec("bars", f"{title} vs {axis}", axis,
                                      tuple(f"/{n}" for n in names), unit))
    return views + secondary


def _legend_names(name: str, s: Series, shared: bool) -> list[str]:
    """Plotted names with the unit; a labelled series sharing its view is prefixed."""
    if s.labels:
        names = [f"{_leaf(name)} {lb}" if shared else lb for lb in s.labels]
    else:
        names = [_leaf(name)]
    return [f"{n} [{s.unit}]" for n in names] if s.unit else names


def _bar_entities(name: str, s: Series, shared: bool) -> list[tuple[str, str]]:
    """(entity, legend name) of the static bar charts drawn for a secondary-timeline series."""
    names = _legend_names(name, s, shared)
    if s.values.ndim == 1:
        return [(f"/bars/{name}", names[0])]
    labels = s.labels or tuple(f"c{i}" for i in range(s.values.shape[1]))
    return [(f"/bars/{name}/{re.sub(r'[^A-Za-z0-9_.-]', '_', lb)}", n)
            for lb, n in zip(labels, names, strict=True)]


_TAB_VIEWS = 9


def build_blueprint(series: Mapping[str, Series]):  # -> rrb.Blueprint
    """The rerun blueprint for one series layout (import of rerun deferred: it is slow).

    Up to 9 views share one grid; more are split into tabs of at most 9, by group.
    """
    import rerun as rr
    import rerun.blueprint as rrb

    bars = _bars_of(series)
    # the whole history, not a window around the time cursor
    whole = rrb.TimeAxis(view_range=rr.TimeRange(start=rrb.TimeRangeBoundary.infinite(),
                                                 end=rrb.TimeRangeBoundary.infinite()))
    views = []
    for v in view_specs(series):
        if v.kind == "text":
            made = rrb.TextDocumentView(origin="/case", name=v.name)
        elif v.kind == "3d":
            made = rrb.Spatial3DView(origin="/", name=v.name, contents=list(v.entities))
        elif v.kind == "timeseries":
            made = rrb.TimeSeriesView(origin="/", name=v.name, contents=list(v.entities),
                                      axis_x=whole)
        else:
            ents = [e for ent in v.entities for e, _ in bars[ent.lstrip("/")]]
            made = rrb.BarChartView(origin="/", name=v.name, contents=ents)
        views.append((v, made))
    if len(views) <= _TAB_VIEWS:
        root = rrb.Grid(*(m for _, m in views))
    else:  # whole groups per tab, at most 9 views per tab unless one group has more
        blocks: dict[str, list] = {}
        for v, m in views:
            blocks.setdefault(_view_group(v), []).append((v, m))
        tabs: list[list] = [[]]
        for block in blocks.values():
            if tabs[-1] and len(tabs[-1]) + len(block) > _TAB_VIEWS:
                tabs.append([])
            tabs[-1].extend(block)
        root = rrb.Tabs(*(rrb.Grid(*(m for _, m in t), name=_tab_name([v for v, _ in t]))
                          for t in tabs))
    panel = rrb.TimePanel(timeline=primary_timeline(series), state="collapsed",
                          play_state="paused")
    return rrb.Blueprint(root, panel, collapse_panels=True)


def _view_group(v: ViewSpec) -> str:
    return "case" if v.kind == "text" else _group(v.entities[0].lstrip("/"))


def _tab_name(views: list[ViewSpec]) -> str:
    return ", ".join(dict.fromkeys(_view_group(v) for v in views))


def _bars_of(series: Mapping[str, Series]) -> dict[str, list[tuple[str, str]]]:
    primary = primary_timeline(series)
    keys = _view_keys(series)
    shared = {n for names in keys.values() if len(names) > 1 for n in names}
    return {n: _bar_entities(n, s, n in shared) for n, s in series.items()
            if s.kind == "scalar" and s.axis != primary}


@dataclass
class _Layout:
    key_hash: str
    names_chunks: list  # static SeriesLines chunks, reused by every case of the layout
    bars: dict[str, list[tuple[str, str]]]  # series -> bar-chart entities (secondary axes)
    spec_written: set[str]  # folders whose blueprint-<layout>.json is known to exist


_LAYOUTS: dict[tuple[str, tuple], _Layout] = {}
_BLUEPRINT_VERSION = 3  # bump when build_blueprint or the layout key changes: new names
_MAX_LAYOUTS = 256


def _layout(task: str, series: Mapping[str, Series]) -> _Layout:
    key = (task, _layout_key(series))
    lay = _LAYOUTS.get(key)
    if lay is None:
        if len(_LAYOUTS) >= _MAX_LAYOUTS:
            _LAYOUTS.pop(next(iter(_LAYOUTS)))
        digest = hashlib.blake2b(repr((_BLUEPRINT_VERSION, key)).encode(),
                                 digest_size=5).hexdigest()
        lay = _Layout(digest, _names_chunks(series), _bars_of(series), set())
        _LAYOUTS[key] = lay
    return lay


# --- arrow columns ----------------------------------------------------------------------
# Chunks are made and written with rerun's native module (``rerun_bindings``, the layer
# under ``rerun.chunk``; ``Chunk.from_columns`` and ``LazyChunkStream.write_rrd`` wrap the
# same calls): it imports in ~10 ms, where ``import rerun`` takes 0.3-1 s.

@functools.lru_cache(maxsize=64)
def _desc(archetype: str, component: str, ctype: str):  # -> rerun_bindings.ComponentDescriptor
    """The descriptor of a component of a rerun archetype (cached: same every case)."""
    from rerun_bindings import ComponentDescriptor

    return ComponentDescriptor(f"{archetype}:{component}", f"rerun.archetypes.{archetype}",
                               f"rerun.components.{ctype}")


def _chunk(entity: str, index: Mapping[str, pa.Array], components: dict):
    """One chunk of ``entity``: temporal on the ``index`` timelines, static if none."""
    from rerun_bindings import ChunkInternal

    return ChunkInternal.from_columns(entity, index,
                                      {_desc(*k): v for k, v in components.items()})


_F32x3 = pa.list_(pa.field("item", pa.float32(), nullable=False), 3)
_POINTS = pa.list_(_F32x3)
_STRIPS = pa.list_(pa.list_(pa.field("item", _F32x3, nullable=False)))
_SCALARS = ("Scalars", "scalars", "Scalar")
_POSITIONS = ("Points3D", "positions", "Position3D")


def _scalars(values: np.ndarray) -> pa.Array:
    n = values.shape[0]
    k = 1 if values.ndim == 1 else values.shape[1]
    offsets = pa.array(np.arange(0, n * k + 1, k, dtype=np.int32))
    return pa.ListArray.from_arrays(offsets, pa.array(values.reshape(-1), pa.float64()))


def _positions(values: np.ndarray) -> pa.Array:
    flat = pa.array(np.ascontiguousarray(values, dtype=np.float32).reshape(-1))
    pts = pa.FixedSizeListArray.from_arrays(flat, type=_F32x3)
    offsets = pa.array(np.arange(values.shape[0] + 1, dtype=np.int32))
    return pa.ListArray.from_arrays(offsets, pts, type=_POINTS)


def _one_row(arr: pa.Array, typ: pa.DataType | None = None) -> pa.Array:
    """``arr`` as the single row of a list column (one component batch)."""
    return pa.ListArray.from_arrays(pa.array([0, len(arr)], pa.int32()), arr, type=typ)


def _index(axis: str, x: np.ndarray) -> pa.Array:
    """A timeline column: ``t`` as a duration in whole ns, others as a sequence."""
    if axis == "t":
        return pa.array(np.rint(x * 1e9).astype(np.int64), pa.duration("ns"))
    return pa.array(np.rint(x).astype(np.int64), pa.int64())


def _names_chunks(series: Mapping[str, Series]) -> list:
    """Static legend names (with units) of the scalar series: the same for every case."""
    shared = {n for names in _view_keys(series).values() if len(names) > 1 for n in names}
    return [_chunk(f"/{name}", {}, {("SeriesLines", "names", "Name"): _one_row(
                pa.array(_legend_names(name, s, name in shared), pa.string()))})
            for name, s in series.items() if s.kind == "scalar"]


def _timeline_columns(series: Mapping[str, Series]) -> list[tuple[str, np.ndarray, list[str]]]:
    """Series sharing a timeline and its values, in order: (axis, x, names)."""
    groups: list[tuple[str, np.ndarray, list[str]]] = []
    for name, s in series.items():
        for axis, x, members in groups:
            if axis == s.axis and x.shape == s.x.shape and np.array_equal(x, s.x):
                members.append(name)
                break
        else:
            groups.append((s.axis, s.x, [name]))
    return groups


def _case_chunks(series: Mapping[str, Series], lay: _Layout, text: str | None) -> list:
    """A case's chunks: one per series on its timeline, its text, 3-D paths and bar charts
    (static), and the layout's names chunks."""
    chunks: list = []
    for axis, x, names in _timeline_columns(series):
        index = {axis: _index(axis, x)}  # one column shared by the series on it
        for name in names:
            s = series[name]
            comp = {_POSITIONS: _positions(s.values)} if s.kind == "points3d" else \
                {_SCALARS: _scalars(s.values)}
            chunks.append(_chunk(f"/{name}", index, comp))
    if text is not None:
        chunks.append(_chunk("/case", {}, {("TextDocument", "text", "Text"):
                                           _one_row(pa.array([text], pa.string()))}))
    for name, s in series.items():
        if s.kind == "points3d":
            strip = _one_row(_positions(s.values).values, _STRIPS.value_type)
            chunks.append(_chunk(f"/{name}_path", {}, {("LineStrips3D", "strips",
                                                        "LineStrip3D"): _one_row(strip, _STRIPS)}))
        ents = lay.bars.get(name, ())
        for k, (ent, _) in enumerate(ents):
            v = s.values if s.values.ndim == 1 else s.values[:, k]
            chunks.append(_chunk(ent, {}, _bar_components(v, s.x, k, len(ents))))
    return chunks + lay.names_chunks


_PALETTE = [0x1F77B4FF, 0xFF7F0EFF, 0x2CA02CFF, 0xD62728FF, 0x9467BDFF, 0x8C564BFF,
            0xE377C2FF, 0x7F7F7FFF, 0xBCBD22FF, 0x17BECFFF]  # tab10, RGBA


def _tensor_type() -> pa.DataType:
    """Arrow type of rerun's ``TensorData`` (a struct: shape, names, union of buffers)."""
    u8 = [("U8", pa.uint8()), ("U16", pa.uint16()), ("U32", pa.uint32()),
          ("U64", pa.uint64()), ("I8", pa.int8()), ("I16", pa.int16()), ("I32", pa.int32()),
          ("I64", pa.int64()), ("F16", pa.float16()), ("F32", pa.float32()),
          ("F64", pa.float64())]
    buffers = [pa.field("_null_markers", pa.null())] + [
        pa.field(n, pa.list_(pa.field("item", t, nullable=False)), nullable=False)
        for n, t in u8]
    return pa.struct([
        pa.field("shape", pa.list_(pa.field("item", pa.uint64(), nullable=False)),
                 nullable=False),
        pa.field("names", pa.list_(pa.field("item", pa.string(), nullable=False))),
        pa.field("buffer", pa.dense_union(buffers, type_codes=list(range(12))))])


_TENSOR = _tensor_type()
_EMPTY_BUFFERS = [pa.array([], f.type) for f in _TENSOR.field("buffer").type]


def _tensor_1d(values: np.ndarray) -> pa.Array:
    """One row (a batch of one) of rerun's TensorData column: a 1-D float64 tensor."""
    union_t = _TENSOR.field("buffer").type
    data = _one_row(pa.array(np.asarray(values, dtype=np.float64)), union_t[11].type)
    children = [*_EMPTY_BUFFERS[:11], data]
    buf = pa.UnionArray.from_buffers(union_t, 1, [None, pa.py_buffer(np.int8([11]).tobytes()),
                                                  pa.py_buffer(np.int32([0]).tobytes())],
                                     children=children)
    shape = pa.array([[len(values)]], _TENSOR.field("shape").type)
    names = pa.nulls(1, _TENSOR.field("names").type)
    tensor = pa.StructArray.from_arrays([shape, names, buf], fields=list(_TENSOR))
    return _one_row(tensor)


def _bar_components(values: np.ndarray, x: np.ndarray, k: int, n: int
                    ) -> dict[tuple[str, str, str], pa.Array]:
    """Bar-chart components (one row each) of column k of n: bars side by side, each 0.8/n
    of a step wide."""
    step = float(np.min(np.diff(x))) if len(x) > 1 and np.all(np.diff(x) > 0) else 1.0
    w = 0.8 * step / n
    xk = np.asarray(x, dtype=float) + (k - (n - 1) / 2) * w
    color = pa.array([_PALETTE[k % len(_PALETTE)]], pa.uint32())
    return {("BarChart", "values", "TensorData"): _tensor_1d(values),
            ("BarChart", "color", "Color"): _one_row(color),
            ("BarChart", "abscissa", "TensorData"): _tensor_1d(xk),
            ("BarChart", "widths", "Length"): _one_row(pa.array(np.full(len(x), w, np.float32)))}


# --- files ------------------------------------------------------------------------------

def _tmp_name(final: str) -> str:
    folder, name = os.path.split(final)
    return os.path.join(folder, f".tmp-{os.getpid()}-{secrets.token_hex(4)}@{_HOST}@{name}")


def clean_stale_tmp(folder: Path, max_age_s: float = STALE_TMP_S) -> list[Path]:
    """Remove ``.tmp-*`` files in ``folder`` left by dead writers of this host or older
    than ``max_age_s`` (s); returns the removed paths."""
    removed = []
    now = time.time()
    try:
        entries = list(os.scandir(folder))
    except FileNotFoundError:
        return removed
    for e in entries:
        if not e.name.startswith(".tmp-"):
            continue
        m = _TMP_RE.match(e.name)
        dead = m is not None and m.group(2) == _HOST and not pid_alive(int(m.group(1)))
        try:
            old = now - e.stat().st_mtime > max_age_s
            if dead or old:
                os.unlink(e.path)
                removed.append(Path(e.path))
        except FileNotFoundError:
            pass
    return removed


# a staged Parquet part of pipeline.store: part-<UTC stamp>-<host>-<pid>-<token>.parquet.tmp
_STAGED_RE = re.compile(r"^part-\d{8}T\d{6}-(.+)-(\d+)-[0-9a-f]+\.parquet\.tmp$")
_STORE_HOST = re.sub(r"[^A-Za-z0-9.-]", "_", socket.gethostname() or "host")[:40]


# pipeline.execute.check_writable's probe: .probe-part-<UTC stamp>-<host>-<pid>-<token>.parquet
_PROBE_RE = re.compile(r"^\.probe-part-\d{8}T\d{6}-(.+)-(\d+)-[0-9a-f]+\.parquet$")


def _clean_staging(folder: Path, max_age_s: float, probes: bool = False) -> list[Path]:
    removed = []
    now = time.time()
    for e in os.scandir(folder):
        m = (_PROBE_RE if probes else _STAGED_RE).match(e.name)
        if m is None and (probes or not e.name.endswith(".tmp")):
            continue
        dead = m is not None and m.group(1) == _STORE_HOST and not pid_alive(int(m.group(2)))
        try:
            if dead or now - e.stat().st_mtime > max_age_s:
                os.unlink(e.path)
                removed.append(Path(e.path))
        except OSError:  # gone already, or a read-only folder: not this function's problem
            pass
    return removed


def clean_stale_temps(roots: Sequence[Path], max_age_s: float = STALE_TMP_S,
                      depth: int = 3) -> list[Path]:
    """Remove temporary files of dead writers below ``roots`` (up to ``depth`` levels):
    ``.tmp-*`` recordings and blueprints, staged ``.staging/*.tmp`` parts and write probes
    (``.probe-*`` in a root), of dead
    processes of this host or older than ``max_age_s`` (s). A live writer's are kept."""
    removed: list[Path] = []
    for root in roots:
        with contextlib.suppress(OSError):  # a probe file of a writer killed at its start
            removed += _clean_staging(Path(root), max_age_s, probes=True)
        level = [Path(root)]
        for _ in range(depth + 1):
            below: list[Path] = []
            for d in level:
                try:
                    subs = [Path(e.path) for e in os.scandir(d) if e.is_dir()]
                except OSError:  # missing, not a folder, unreadable
                    continue
                try:
                    if d.name == ".staging":
                        removed += _clean_staging(d, max_age_s)
                        continue
                    removed += clean_stale_tmp(d, max_age_s)
                except OSError:  # unreadable or read-only: the run reports it if it matters
                    continue
                # version folders hold only renamed parts; quarantine is left alone
                below += [s for s in subs if not re.fullmatch(r"v\d[A-Za-z0-9._+-]*", s.name)
                          and s.name != "_quarantine"]
            level = below
    return removed


_CLEANED: dict[str, float] = {}
_RECLEAN_S = 60.0  # a long-lived writer re-checks a folder at most this often (s)


def _prepare_folder(folder: str) -> None:
    now = time.monotonic()
    last = _CLEANED.get(folder)
    if last is not None and now - last < _RECLEAN_S:
        return
    os.makedirs(folder, exist_ok=True)
    clean_stale_tmp(Path(folder))
    if len(_CLEANED) > 1024:
        _CLEANED.clear()
    _CLEANED[folder] = now


def _atomic_write(path: str, write) -> None:
    """Call ``write(tmp)`` then rename tmp to ``path``; the temporary never survives a failure."""
    tmp = _tmp_name(path)
    try:
        write(tmp)
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        raise


def _ensure_spec(task: str, series: Mapping[str, Series], lay: _Layout, folder: str) -> str:
    """Save the layout's description ``blueprint-<layout>.json`` in ``folder`` if missing;
    the name of the ``.rbl`` built from it when first viewed."""
    stem = f"blueprint-{lay.key_hash}"
    if folder not in lay.spec_written:
        path = os.path.join(folder, f"{stem}.json")
        if not os.path.exists(path):
            text = json.dumps({"version": _BLUEPRINT_VERSION, "task": task,
                               "series": _layout_key(series)}, indent=1)
            _atomic_write(path, lambda tmp: Path(tmp).write_text(text + "\n"))
        lay.spec_written.add(folder)
    return f"{stem}.rbl"


def build_blueprint_file(spec: str | Path) -> Path:
    """Build the ``.rbl`` of a ``blueprint-<layout>.json`` beside it (or, if that folder is
    read-only, in the temporary folder) and return its path; rerun is imported here."""
    spec = Path(spec)
    data = json.loads(spec.read_text())
    key = tuple((n, kind, unit, axis, tuple(shape), tuple(labels))
                for n, kind, unit, axis, shape, labels in data["series"])
    bp = build_blueprint(_spec_series(key))
    name = spec.with_suffix(".rbl").name
    try:
        path = spec.parent / name
        _atomic_write(str(path), lambda tmp: bp.save(app_id(data["task"]), tmp))
    except OSError:  # a read-only folder: the viewer gets a copy in the temporary folder
        path = Path(tempfile.gettempdir()) / "mechsweep-blueprints" / name
        path.parent.mkdir(exist_ok=True)
        _atomic_write(str(path), lambda tmp: bp.save(app_id(data["task"]), tmp))
    return path


def build_blueprints(roots: Sequence[str | Path]) -> list[Path]:
    """Build the missing ``.rbl`` of every ``blueprint-*.json`` below ``roots``."""
    built = []
    for root in roots:
        for spec in sorted(Path(root).rglob("blueprint-*.json")):
            if not spec.with_suffix(".rbl").exists():
                built.append(build_blueprint_file(spec))
    return built


def warm() -> None:
    """Import what writing recordings needs (rerun's native module, ~10 ms), e.g. in a
    worker before its first case's time limit starts."""
    import rerun_bindings  # noqa: F401


def _write_rrd(chunks: list, path: str, application_id: str, recording_id: str) -> None:
    """Write chunks (``rerun_bindings.ChunkInternal``) to an ``.rrd`` file in one pass:
    ``rerun.chunk.LazyChunkStream.write_rrd`` without ``rerun``'s slow import."""
    from rerun_bindings import LazyChunkStreamInternal

    LazyChunkStreamInternal.from_iter(chunks).write_rrd(path, application_id, recording_id)


def write_recording(task: str, case_id: str, series: Mapping[str, Series],
                    properties: Mapping[str, str] | None = None,
                    root: str | Path = DEFAULT_ROOT, *, blueprint: bool = True) -> Path | None:
    """Write a case's series to ``<root>/<task>/<case_id>.rrd``; None if no series.

    ``properties`` (task, label, status, ...) become the text shown in the ``case`` view.
    With ``blueprint`` (default) the layout's description ``blueprint-<layout>.json`` is
    saved beside it once (the ``.rbl`` is built from it when first viewed). Stale
    temporary files of dead writers in the folder are removed on the first write of this
    process into it.
    """
    if not series:
        return None
    folder = os.path.join(os.fspath(root), task)
    path = os.path.join(folder, f"{case_id}.rrd")
    _prepare_folder(folder)
    lay = _layout(task, series)
    lines = [f"{k}: {v}" for k, v in (properties or {}).items()]
    lines.append(f"case_id: {case_id}")
    if blueprint:
        lines.append(f"blueprint: {_ensure_spec(task, series, lay, folder)}")
    chunks = _case_chunks(series, lay, "\n".join(lines))
    _atomic_write(path, lambda tmp: _write_rrd(chunks, tmp, app_id(task), case_id))
    return Path(path)


def read_recording(path: str | Path) -> dict[str, dict[str, np.ndarray]]:
    """Read back a recording with rerun's chunk API: entity -> {timeline: x, "values": v}.

    Scalar series come back as (n,) or (n, k) float arrays, point series as (n, 3);
    duration timelines in seconds. Scalar series also carry ``"names"``: their plotted
    names with the unit, e.g. ``["Q_st [m^3/s]", "Q_vlp [m^3/s]"]``. The case's text is
    under ``"case"`` as ``{"text": np.array([text])}``.
    """
    import rerun.chunk as rch

    out: dict[str, dict[str, list]] = {}
    names: dict[str, list[str]] = {}
    texts: dict[str, str] = {}
    for chunk in rch.RrdReader(str(path)).stream():
        batch = chunk.to_record_batch().to_pydict()
        ent = chunk.entity_path.lstrip("/")
        if chunk.is_static:
            for k, v in batch.items():
                if k.endswith(":names") and v:
                    names[ent] = list(v[-1])
                elif k.endswith("TextDocument:text") and v:
                    texts[ent] = v[-1][0] if isinstance(v[-1], list) else v[-1]
            continue
        data_cols = [k for k in batch if k.endswith(":scalars") or k.endswith(":positions")]
        if not data_cols:
            continue
        slot = out.setdefault(ent, {})
        for tl in chunk.timeline_names:
            vals = batch[tl]
            if vals and hasattr(vals[0], "total_seconds"):
                vals = [v.total_seconds() for v in vals]
            slot.setdefault(tl, []).extend(vals)
        for k in data_cols:
            rows = batch[k]
            if k.endswith(":positions"):
                rows = [r[0] for r in rows]
            slot.setdefault("values", []).extend(rows)
    result: dict[str, dict[str, np.ndarray]] = {}
    for ent, slot in out.items():
        result[ent] = {}
        for k, v in slot.items():
            arr = np.asarray(v, dtype=float)
            if k == "values" and arr.ndim == 2 and arr.shape[1] == 1:
                arr = arr[:, 0]
            result[ent][k] = arr
        if ent in names:
            result[ent]["names"] = np.asarray(names[ent])
    for ent, text in texts.items():
        result.setdefault(ent, {})["text"] = np.asarray([text])
    return result


def recording_blueprint(path: str | Path, build: bool = True) -> Path | None:
    """The ``.rbl`` blueprint named in a recording's case text; with ``build`` (default)
    built from the layout's ``.json`` beside it if not there yet. None if neither exists."""
    text = read_recording(path).get("case", {}).get("text")
    if text is None:
        return None
    m = re.search(r"^blueprint: (\S+)$", str(text[0]), flags=re.M)
    if m is None:
        return None
    bp = Path(path).parent / m.group(1)
    if bp.exists():
        return bp
    spec = bp.with_suffix(".json")
    if build and spec.exists():
        return build_blueprint_file(spec)
    return None


def viewer_command(args: Sequence[str]) -> list[str]:
    """The rerun viewer command for recordings (and options) ``args``, with the blueprint
    of each recording appended once."""
    extra: list[str] = []
    for a in args:
        if a.endswith(".rrd") and Path(a).exists():
            bp = recording_blueprint(a)
            if bp is not None and str(bp) not in extra:
                extra.append(str(bp))
    exe = Path(sys.executable).with_name("rerun")
    return [str(exe) if exe.exists() else "rerun", *args, *extra]


def main(argv: Sequence[str] | None = None) -> int:
    """Open recordings in the rerun viewer with their blueprints (built on first use).

    Usage: python -m pipeline.record FILE.rrd [FILE.rrd ...] [rerun options]
           python -m pipeline.record --blueprints DIR [DIR ...]   (build every missing .rbl)
    """
    args = list(sys.argv[1:] if argv is None else argv)
    if not args or args[0] in ("-h", "--help"):
        print(main.__doc__)
        return 0
    if args[0] == "--blueprints":
        for p in build_blueprints(args[1:]):
            print(p)
        return 0
    return subprocess.call(viewer_command(args))


if __name__ == "__main__":
    raise SystemExit(main())
