"""rerun recordings: one ``.rrd`` per case, series sent with the columnar API.

Series named ``group/name`` are logged at entity ``group/name``; the blueprint shows one
time-series view per group (and a 3-D view for point paths), so a file opens on sensible
plots. Files are written to a temporary name and renamed when complete.
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from pathlib import Path

import numpy as np
import rerun as rr
import rerun.blueprint as rrb

from tasks.result import Series

DEFAULT_ROOT = Path("outputs") / "recordings"
APP_ID = "mechsweep"


def recording_path(task: str, case_id: str, root: str | Path = DEFAULT_ROOT) -> Path:
    """Where the recording of one case lives."""
    return Path(root) / task / f"{case_id}.rrd"


def _index(s: Series) -> rr.TimeColumn:
    if s.axis == "t":
        return rr.TimeColumn("t", duration=s.x)
    return rr.TimeColumn(s.axis, sequence=np.rint(s.x).astype(np.int64))


def _blueprint(series: Mapping[str, Series]) -> rrb.Blueprint:
    groups: dict[str, None] = {}
    spatial: list[str] = []
    for name, s in series.items():
        if s.kind == "points3d":
            spatial.append(name)
        else:
            groups.setdefault(name.split("/")[0], None)
    views: list[rrb.View] = [rrb.Spatial3DView(origin="/", name=n,
                                               contents=[f"/{n}", f"/{n}_path"])
                             for n in spatial]
    for g in groups:
        views.append(rrb.TimeSeriesView(origin=f"/{g}", name=g, contents=["$origin/**"]))
    return rrb.Blueprint(rrb.Grid(*views), collapse_panels=True)


def write_recording(task: str, case_id: str, series: Mapping[str, Series],
                    properties: Mapping[str, str] | None = None,
                    root: str | Path = DEFAULT_ROOT) -> Path | None:
    """Write a case's series to ``<root>/<task>/<case_id>.rrd``; None if no series."""
    if not series:
        return None
    path = recording_path(task, case_id, root)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".tmp-{os.getpid()}-{path.name}")
    rec = rr.RecordingStream(APP_ID, recording_id=case_id, send_properties=False)
    rec.save(tmp, default_blueprint=_blueprint(series))
    if properties:
        rec.log("case", rr.TextDocument("\n".join(f"{k}: {v}" for k, v in properties.items())),
                static=True)
    for name, s in series.items():
        idx = [_index(s)]
        if s.kind == "points3d":
            rec.send_columns(name, indexes=idx, columns=rr.Points3D.columns(positions=s.values))
            rec.log(f"{name}_path", rr.LineStrips3D([s.values]), static=True)
        else:
            rec.send_columns(name, indexes=idx, columns=rr.Scalars.columns(scalars=s.values))
            names = list(s.labels) if s.labels else [name.split("/")[-1]]
            if s.unit:
                names = [f"{n} [{s.unit}]" for n in names]
            rec.log(name, rr.SeriesLines(names=names), static=True)
    rec.flush()
    rec.disconnect()
    del rec
    os.replace(tmp, path)
    return path


def read_recording(path: str | Path) -> dict[str, dict[str, np.ndarray]]:
    """Read back a recording with rerun's chunk API: entity -> {timeline: x, "values": v}.

    Scalar series come back as (n,) or (n, k) float arrays, point series as (n, 3);
    duration timelines in seconds. Scalar series also carry ``"names"``: their plotted
    names with the unit, e.g. ``["Q_st [m^3/s]", "Q_vlp [m^3/s]"]``.
    """
    import rerun.chunk as rch

    out: dict[str, dict[str, list]] = {}
    names: dict[str, list[str]] = {}
    for chunk in rch.RrdReader(str(path)).store().stream():
        batch = chunk.to_record_batch().to_pydict()
        ent = chunk.entity_path.lstrip("/")
        if chunk.is_static:
            for k, v in batch.items():
                if k.endswith(":names") and v:
                    names[ent] = list(v[0])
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
    return result
