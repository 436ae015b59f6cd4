"""Nightly regression: compare a results dataset against committed Parquet baselines.

``python -m pipeline regress [--results DIR] [--baselines DIR] [--tolerances YAML]
[--report DIR] [--bless] [--tasks a,b]``

Per task, the baseline is ``<baselines>/<task>.parquet``: one row per case_id with the
compared columns. A drift is a value outside its tolerance, a missing or extra case, or a
schema change (a compared column added or removed). Statuses, strings, booleans and integer
counts compare exactly; floats as ``|new - base| <= atol + rtol * |base|`` with tolerances
per task and column from the YAML file. Any drift makes the exit code 1. Timing is compared
as a ratio to a calibration workload timed in the same process, and only warns.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
import yaml

from pipeline import paths, store
from pipeline.report import format_table

ROOT = Path(__file__).resolve().parent.parent
DEFAULT_BASELINES = ROOT / "tests" / "baselines"
DEFAULT_TOLERANCES = paths.CONF_DIR / "regress" / "tolerances.yaml"
# Never compared: they change from run to run by nature.
VOLATILE = {"wall_time_s", "started_at", "worker_pid", "code_version", "numpy_version",
            "scipy_version", "python_version", "host", "message", "study", "label"}
KEY = "case_id"
TIMING_META = b"mechsweep_timing"
DRIFT_COLUMNS = ["task", "case_id", "label", "column", "kind", "baseline", "new", "limit"]


@dataclass(frozen=True)
class Tol:
    """Absolute (in the column's unit) and relative tolerance of one column."""

    rtol: float = 0.0
    atol: float = 0.0

    def limit(self, base: float) -> float:
        return self.atol + self.rtol * abs(base)


@dataclass
class Tolerances:
    """Tolerances per task and column, with defaults, from a YAML mapping."""

    default: Tol = field(default_factory=lambda: Tol(rtol=1e-9, atol=1e-12))
    tasks: dict[str, dict[str, Any]] = field(default_factory=dict)
    timing_band: float = 3.0

    @classmethod
    def load(cls, path: str | Path | None) -> Tolerances:
        if path is None or not Path(path).exists():
            return cls()
        raw = yaml.safe_load(Path(path).read_text()) or {}
        unknown = set(raw) - {"default", "tasks", "timing_band"}
        if unknown:
            raise ValueError(f"{path}: unknown keys {sorted(unknown)}")
        return cls(default=Tol(**raw.get("default", {})), tasks=raw.get("tasks") or {},
                   timing_band=float(raw.get("timing_band", 3.0)))

    def of(self, task: str, column: str) -> Tol:
        t = self.tasks.get(task) or {}
        cols = t.get("columns") or {}
        if column in cols:
            return Tol(**cols[column])
        if "default" in t:
            return Tol(**t["default"])
        return self.default


def compared_columns(df: pd.DataFrame) -> list[str]:
    """Columns a baseline keeps: outputs, status and solver figures (params are in the id)."""
    roles = df.attrs.get("roles", {})
    keep = [KEY, "status", "iterations", "nfev", "residual"]
    keep += [c for c in df.columns if roles.get(c) == "output"]
    return [c for c in dict.fromkeys(keep) if c in df.columns and c not in VOLATILE]


def _is_exact(series: pd.Series) -> bool:
    return not pd.api.types.is_float_dtype(series.dtype)


def _missing(v: Any) -> bool:
    return v is None or v is pd.NA or (isinstance(v, float) and math.isnan(v))


def compare_task(task: str, base: pd.DataFrame, new: pd.DataFrame, tol: Tolerances,
                 columns: Sequence[str] | None = None) -> list[dict[str, Any]]:
    """Every drift between a task's baseline and new results (empty list: none).

    ``columns``: the new columns to compare (default: :func:`compared_columns`).
    """
    drifts: list[dict[str, Any]] = []
    labels = dict(zip(new.get(KEY, []), new.get("label", []), strict=False))

    def add(cid: str, col: str, kind: str, b: Any = None, n: Any = None, lim: Any = None):
        drifts.append({"task": task, "case_id": cid, "label": labels.get(cid, ""),
                       "column": col, "kind": kind, "baseline": b, "new": n, "limit": lim})

    base_cols = set(base.columns)
    new_cols = set(columns if columns is not None else compared_columns(new))
    # A declared output no case produced is an all-null column of the contract; a baseline
    # from before the contract does not have it. Not a schema change: there is nothing in it.
    new_cols -= {c for c in new_cols - base_cols if c in new and new[c].isna().all()}
    for c in sorted(base_cols - new_cols):
        add("*", c, "column removed")
    for c in sorted(new_cols - base_cols):
        add("*", c, "column added")
    b = base.set_index(KEY)
    n = new.drop_duplicates(KEY, keep="last").set_index(KEY)
    for cid in sorted(set(b.index) - set(n.index)):
        add(cid, "*", "missing case")
    for cid in sorted(set(n.index) - set(b.index)):
        add(cid, "*", "extra case")
    common = sorted(set(b.index) & set(n.index))
    for col in sorted((base_cols & new_cols) - {KEY}):
        exact = _is_exact(b[col])
        t = tol.of(task, col)
        for cid in common:
            bv, nv = b.at[cid, col], n.at[cid, col]
            if _missing(bv) and _missing(nv):
                continue
            if _missing(bv) or _missing(nv):
                add(cid, col, "value", bv, nv, "exact")
            elif exact or isinstance(bv, (str, bool, np.bool_)):
                if bv != nv:
                    add(cid, col, "value", bv, nv, "exact")
            elif float(bv) != float(nv):  # equal values (infinities included) never drift
                lim = t.limit(float(bv))
                if not (math.isfinite(bv) and abs(float(nv) - float(bv)) <= lim):
                    add(cid, col, "value", float(bv), float(nv), lim)
    return drifts


def calibration_seconds(repeats: int = 5) -> float:
    """Time of a fixed numpy workload (best of repeats), the unit of normalised timings."""
    rng = np.random.default_rng(0)
    a = rng.standard_normal((200, 200))
    best = math.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        for _ in range(20):
            np.linalg.solve(a + 200 * np.eye(200), a)
        best = min(best, time.perf_counter() - t0)
    return best


def _timing(df: pd.DataFrame, calib: float) -> float | None:
    if "wall_time_s" not in df or not len(df):
        return None
    return float(df["wall_time_s"].sum()) / calib


def _baseline_path(task: str, baselines: Path) -> Path:
    return baselines / f"{task}.parquet"


def read_baseline(task: str, baselines: Path) -> tuple[pd.DataFrame, float | None]:
    """A task's baseline table and its normalised timing (None if not recorded)."""
    import pyarrow.parquet as pq

    t = pq.read_table(_baseline_path(task, baselines))
    meta = json.loads((t.schema.metadata or {}).get(TIMING_META, b"{}"))
    return t.to_pandas(), meta.get("normalised_time")


def write_baseline(task: str, df: pd.DataFrame, baselines: Path, norm_time: float | None) -> Path:
    """Store the compared columns of a task's results as its baseline."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    baselines.mkdir(parents=True, exist_ok=True)
    cols = compared_columns(df)
    table = pa.Table.from_pandas(df[cols].sort_values(KEY).reset_index(drop=True),
                                 preserve_index=False)
    table = table.replace_schema_metadata(
        {**(table.schema.metadata or {}),
         TIMING_META: json.dumps({"normalised_time": norm_time}).encode()})
    path = _baseline_path(task, baselines)
    tmp = path.with_suffix(".tmp")
    pq.write_table(table, tmp)
    tmp.replace(path)
    return path


def table_names(task: str, results: Path) -> list[str]:
    """Names of a task's per-case tables stored beside results (e.g. ``pareto``)."""
    return store.table_names(task, results)


def _table_frame(task: str, name: str, root: Path) -> pd.DataFrame:
    """A per-case table with one key per entry (``case_id#row``), volatile columns dropped."""
    df = store.load_table(task, name, root)
    if not len(df):
        return df
    out = df.drop(columns=[c for c in df.columns if c in VOLATILE or c == "row"])
    out[KEY] = df[KEY].astype(str) + "#" + df["row"].astype(str)
    return out.reset_index(drop=True)


def _table_baselines(task: str, baselines: Path) -> list[str]:
    return sorted(p.name[len(task) + 1:-len(".parquet")]
                  for p in baselines.glob(f"{task}.*.parquet")) if baselines.is_dir() else []


def regress_tables(task: str, results: Path, baselines: Path, tol: Tolerances,
                   bless: bool = False) -> list[dict[str, Any]]:
    """Compare (or bless) a task's per-case tables; baselines ``<task>.<table>.parquet``.

    Each table entry is keyed by its case and row; tolerances are looked up under
    ``<task>/<table>`` in the tolerance file (falling back to the defaults).
    """
    drifts: list[dict[str, Any]] = []
    for name in sorted(set(table_names(task, results)) | set(_table_baselines(task, baselines))):
        label = f"{task}/{name}"
        new = _table_frame(task, name, results)
        path = baselines / f"{task}.{name}.parquet"
        if not len(new):
            drifts.append({"task": label, "case_id": "*", "label": "", "column": "*",
                           "kind": "table missing from results", "baseline": None,
                           "new": None, "limit": None})
            continue
        if path.exists():
            import pyarrow.parquet as pq

            drifts += compare_task(label, pq.read_table(path).to_pandas(), new, tol,
                                   columns=list(new.columns))
        else:
            drifts.append({"task": label, "case_id": "*", "label": "", "column": "*",
                           "kind": "no baseline", "baseline": None, "new": None,
                           "limit": None})
        if bless:
            baselines.mkdir(parents=True, exist_ok=True)
            tmp = path.with_suffix(".tmp")
            new.sort_values(KEY).reset_index(drop=True).to_parquet(tmp, index=False)
            tmp.replace(path)
    return drifts


def regress(results: Path, baselines: Path, tol: Tolerances, tasks: Sequence[str] | None = None,
            bless: bool = False, calib: float | None = None, timing: bool = True
            ) -> tuple[pd.DataFrame, list[str]]:
    """Compare (or bless) every task; returns the drift table and timing warnings."""
    if tasks:
        names = sorted(tasks)
    else:
        found = set(store.tasks_in(results))
        if baselines.is_dir():
            found |= {p.stem for p in baselines.glob("*.parquet") if "." not in p.stem}
        names = sorted(found)
    calib = calib if calib is not None else calibration_seconds()
    drifts: list[dict[str, Any]] = []
    warnings: list[str] = []
    for task in names:
        new = store.load_results(task, results)
        have_base = _baseline_path(task, baselines).exists()
        if not len(new) and not have_base:
            continue
        if not len(new):
            drifts.append({"task": task, "case_id": "*", "label": "", "column": "*",
                           "kind": "task missing from results", "baseline": None,
                           "new": None, "limit": None})
            continue
        norm = _timing(new, calib)
        if have_base:
            base, base_norm = read_baseline(task, baselines)
            drifts += compare_task(task, base, new, tol)
            if timing and base_norm and norm:
                ratio = norm / base_norm
                if not 1 / tol.timing_band <= ratio <= tol.timing_band:
                    warnings.append(f"timing: {task} takes {ratio:.2f}x its baseline "
                                    f"(normalised by a calibration workload; band "
                                    f"x{tol.timing_band:g})")
        else:
            drifts.append({"task": task, "case_id": "*", "label": "", "column": "*",
                           "kind": "no baseline", "baseline": None, "new": None,
                           "limit": None})
        drifts += regress_tables(task, results, baselines, tol, bless=bless)
        if bless:
            write_baseline(task, new, baselines, norm)
    return pd.DataFrame(drifts, columns=DRIFT_COLUMNS), warnings


def check_baselines(baselines: Path) -> bool:
    """False, with a one-line error, if the baselines folder does not exist."""
    if baselines.is_dir():
        return True
    print(f"mechsweep: error: baselines folder {baselines} not found (the baselines are the "
          "repository's tests/baselines, not shipped in the package); pass --baselines DIR",
          file=sys.stderr)
    return False


def main(argv: Sequence[str] | None = None) -> int:
    """Command line of the regression comparison; exit 1 on any drift, 2 on bad input."""
    ap = argparse.ArgumentParser(prog="mechsweep regress", description=__doc__.split("\n")[0])
    ap.add_argument("--results", type=Path, default=store.DEFAULT_ROOT)
    ap.add_argument("--baselines", type=Path, default=DEFAULT_BASELINES)
    ap.add_argument("--tolerances", type=Path, default=DEFAULT_TOLERANCES)
    ap.add_argument("--report", type=Path, default=Path("outputs") / "regress")
    ap.add_argument("--tasks", default="", help="comma-separated task names (default: all)")
    ap.add_argument("--no-timing", action="store_true",
                    help="skip the timing comparison (runs in another parallel mode)")
    ap.add_argument("--bless", action="store_true",
                    help="rewrite the baselines from the results and say what changed")
    a = ap.parse_args(argv)
    if not a.bless and not check_baselines(a.baselines):
        return 2
    tol = Tolerances.load(a.tolerances)
    tasks = [t for t in a.tasks.split(",") if t]
    table, warnings = regress(a.results, a.baselines, tol, tasks, bless=a.bless,
                              timing=not a.no_timing)
    a.report.mkdir(parents=True, exist_ok=True)
    md = format_table(table, markdown=True) if len(table) else "no drift"
    (a.report / "drift.md").write_text(f"# Regression drift\n\n{md}\n\n" +
                                       "\n".join(f"- {w}" for w in warnings) + "\n")
    table.astype(str).to_parquet(a.report / "drift.parquet")
    for w in warnings:
        print(f"WARNING {w}", file=sys.stderr)
    if a.bless:
        print(f"blessed baselines in {a.baselines}; changes against the old baselines:")
        print(format_table(table) if len(table) else "none")
        return 0
    if len(table):
        print(f"REGRESSION: {len(table)} drift(s)\n{format_table(table)}")
        return 1
    print("regression: no drift")
    return 0


if __name__ == "__main__":
    sys.exit(main())
