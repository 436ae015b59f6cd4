"""Reports built from stored results: the paper-vs-ours table (and, later, figures)."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import pandas as pd

from pipeline import store
from pipeline.sweep import Case, PaperRow, Study

TABLE_COLUMNS = ["study", "case", "column", "unit", "paper", "ours", "diff", "rel_diff",
                 "tolerance", "within", "status", "source", "note"]


def _tolerance_text(r: PaperRow) -> str:
    parts = []
    if r.rtol is not None:
        parts.append(f"rtol {r.rtol:g}")
    if r.atol is not None:
        parts.append(f"atol {r.atol:g}")
    return ", ".join(parts) or "exact"


def compare(paper: Any, ours: Any, rtol: float | None, atol: float | None) -> bool:
    """True if ours matches paper: |ours - paper| <= atol + rtol |paper| (exact if neither)."""
    if ours is None or (isinstance(ours, float) and math.isnan(ours)):
        return False
    if isinstance(paper, (bool, str)) or isinstance(ours, (bool, str)):
        return paper == ours
    limit = (atol or 0.0) + (rtol or 0.0) * abs(float(paper))
    return abs(float(ours) - float(paper)) <= limit


def paper_table(studies: Sequence[Study], cases: Sequence[Case],
                rows: Mapping[str, Mapping[str, Any]] | None = None,
                results_root: str | Path = store.DEFAULT_ROOT) -> pd.DataFrame:
    """One row per paper statement: paper value, ours, difference, within tolerance."""
    by_label = {(c.study, c.label): c for c in cases}
    rows = dict(rows or {})
    cache: dict[str, pd.DataFrame] = {}
    out = []
    for s in studies:
        for r in s.paper:
            case = by_label.get((s.name, r.case))
            rec: Mapping[str, Any] | None = None
            if case is not None:
                rec = rows.get(case.case_id)
                if rec is None:
                    if case.task not in cache:
                        cache[case.task] = store.load_results(case.task, results_root)
                    df = cache[case.task]
                    hit = df[df["case_id"] == case.case_id]
                    rec = hit.iloc[-1].to_dict() if len(hit) else None
            ours = None if rec is None else rec.get(r.column)
            status = "missing case" if case is None else \
                "not run" if rec is None else str(rec.get("status"))
            if rec is not None and r.column not in rec:
                status = f"no column {r.column!r}"
            numeric = isinstance(ours, (int, float)) and not isinstance(ours, bool) \
                and isinstance(r.paper, (int, float)) and not isinstance(r.paper, bool)
            diff = float(ours) - float(r.paper) if numeric else None
            rel = diff / abs(float(r.paper)) if numeric and r.paper else None
            out.append({
                "study": s.name, "case": r.case, "column": r.column, "unit": r.unit,
                "paper": r.paper, "ours": ours, "diff": diff, "rel_diff": rel,
                "tolerance": _tolerance_text(r),
                "within": compare(r.paper, ours, r.rtol, r.atol),
                "status": status, "source": r.source, "note": r.note,
            })
    return pd.DataFrame(out, columns=TABLE_COLUMNS)


def _fmt(v: Any) -> str:
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return "-"
    if isinstance(v, bool):
        return str(v)
    if isinstance(v, float):
        return f"{v:.4g}"
    return str(v)


def format_table(df: pd.DataFrame, columns: Sequence[str] | None = None,
                 markdown: bool = False) -> str:
    """Plain-text (or Markdown) rendering of a table, numbers to 4 significant digits."""
    cols = list(columns or df.columns)
    cells = [[_fmt(v) for v in row] for row in df[cols].itertuples(index=False)]
    if markdown:
        lines = ["| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
        lines += ["| " + " | ".join(c.replace("|", "\\|") for c in r) + " |" for r in cells]
        return "\n".join(lines)
    widths = [max([len(c)] + [len(r[i]) for r in cells]) for i, c in enumerate(cols)]
    lines = ["  ".join(c.ljust(w) for c, w in zip(cols, widths, strict=True))]
    lines.append("  ".join("-" * w for w in widths))
    lines += ["  ".join(v.ljust(w) for v, w in zip(r, widths, strict=True)) for r in cells]
    return "\n".join(lines)


SHORT_COLUMNS = ["study", "case", "column", "unit", "paper", "ours", "rel_diff", "within",
                 "status"]
