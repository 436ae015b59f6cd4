"""Parquet results store: one dataset per task, one atomically written part file per flush.

Layout: ``<root>/<task>/part-<utc>-<pid>-<seq>.parquet``. Each part carries, in its schema
metadata, the unit and role (param / output / meta) of every column and the provenance of
the run. A part is written to a temporary name and renamed, so an interrupted run never
leaves a half-written file; the next run only computes what is missing.
"""

from __future__ import annotations

import json
import os
import time
from collections.abc import Mapping
from itertools import count
from pathlib import Path
from typing import Any

import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq

DEFAULT_ROOT = Path("outputs") / "results"
META_KEY = b"mechsweep"
_SEQ = count()

# Columns every row has, with their units.
META_UNITS: dict[str, str] = {
    "case_id": "", "task": "", "task_version": "", "study": "", "label": "",
    "status": "", "message": "", "iterations": "1", "nfev": "1", "residual": "task-defined",
    "wall_time_s": "s", "started_at": "UTC", "worker_pid": "",
}


def results_dir(task: str, root: str | Path = DEFAULT_ROOT) -> Path:
    """Directory of one task's dataset."""
    return Path(root) / task


def write_part(task: str, rows: list[dict[str, Any]], units: Mapping[str, str],
               roles: Mapping[str, str], provenance: Mapping[str, Any],
               root: str | Path = DEFAULT_ROOT) -> Path | None:
    """Write rows as one new part file (atomically); returns its path (None if no rows)."""
    if not rows:
        return None
    d = results_dir(task, root)
    d.mkdir(parents=True, exist_ok=True)
    df = _typed(pd.DataFrame(rows))
    table = pa.Table.from_pandas(df, preserve_index=False)
    meta = {
        "units": {c: units.get(c, "") for c in df.columns},
        "roles": {c: roles.get(c, "meta") for c in df.columns},
        "provenance": dict(provenance),
    }
    table = table.replace_schema_metadata({**(table.schema.metadata or {}),
                                           META_KEY: json.dumps(meta).encode()})
    stamp = time.strftime("%Y%m%dT%H%M%S", time.gmtime())
    name = f"part-{stamp}-{os.getpid()}-{next(_SEQ):05d}.parquet"
    tmp = d / f".tmp-{name}"
    pq.write_table(table, tmp)
    os.replace(tmp, d / name)
    return d / name


def _typed(df: pd.DataFrame) -> pd.DataFrame:
    """Nullable dtypes where a column mixes values with missing ones (failed cases)."""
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
    return df


def _parts(task: str, root: str | Path) -> list[Path]:
    d = results_dir(task, root)
    return sorted(d.glob("part-*.parquet")) if d.is_dir() else []


def stored_case_ids(task: str, root: str | Path = DEFAULT_ROOT) -> set[str]:
    """Case ids already stored for a task (reads only the case_id column)."""
    ids: set[str] = set()
    for p in _parts(task, root):
        ids.update(pq.read_table(p, columns=["case_id"]).column(0).to_pylist())
    return ids


def load_results(task: str, root: str | Path = DEFAULT_ROOT, latest: bool = True) -> pd.DataFrame:
    """All stored rows of a task as a DataFrame (latest row per case_id unless latest=False).

    Units and roles of the columns are in ``df.attrs["units"]`` and ``df.attrs["roles"]``.
    """
    frames, units, roles = [], {}, {}
    for p in _parts(task, root):
        t = pq.read_table(p)
        meta = json.loads((t.schema.metadata or {}).get(META_KEY, b"{}"))
        units.update(meta.get("units", {}))
        roles.update(meta.get("roles", {}))
        frames.append(t.to_pandas())
    frames = [f for f in frames if not f.empty]
    if not frames:
        df = pd.DataFrame(columns=list(META_UNITS))
    else:
        df = pd.concat(frames, ignore_index=True, sort=False)
    if latest and len(df):
        df = (df.sort_values("started_at", kind="stable")
                .drop_duplicates("case_id", keep="last")
                .reset_index(drop=True))
    df.attrs["units"] = units
    df.attrs["roles"] = roles
    return df


def load_table(task: str, table: str, root: str | Path = DEFAULT_ROOT) -> pd.DataFrame:
    """A task's per-case table (e.g. a Pareto front): one row per entry, with ``case_id`` and
    ``row``; for each case only the rows of its latest run."""
    df = load_results(f"{task}/{table}", root, latest=False)
    if len(df):
        newest = df.groupby("case_id")["started_at"].transform("max")
        df = (df[df["started_at"] == newest].drop_duplicates(["case_id", "row"], keep="last")
              .sort_values(["case_id", "row"]).reset_index(drop=True))
    return df


def tasks_in(root: str | Path = DEFAULT_ROOT) -> list[str]:
    """Tasks that have a dataset under root."""
    r = Path(root)
    return sorted(p.name for p in r.iterdir() if p.is_dir() and _parts(p.name, r)) \
        if r.is_dir() else []


def read_metadata(task: str, root: str | Path = DEFAULT_ROOT) -> list[dict[str, Any]]:
    """Schema metadata (units, roles, provenance) of each part file, oldest first."""
    out = []
    for p in _parts(task, root):
        md = pq.read_schema(p).metadata or {}
        out.append(json.loads(md.get(META_KEY, b"{}")))
    return out
