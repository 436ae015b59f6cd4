"""The paper-vs-ours table: one row per paper statement, its kind and its verdict.

Conventions for the paper rows of a study (``PaperRow`` in ``pipeline/sweep.py``):

- ``kind``: ``prediction`` (no parameter of ours was set from this number or its figure),
  ``calibrated`` (a parameter was fitted to it; the note names the parameter),
  ``by_construction`` (follows from an input or an identity) or ``qualitative`` (a direction
  or a regime). A row without a kind is shown as ``unclassified``.
- Tolerance of a ``prediction`` or ``qualitative`` row: at most ``MAX_REL_TOL`` (25 %):
  ``rtol <= 0.25`` and, when the paper value is not zero, ``atol <= 0.25 |paper|``. A wider
  row is rejected when the table is built (``check_paper_rows``) unless its note gives a
  measured reason, written as ``reason: <text>`` (``REASON_MARK``; e.g. ``reason: fig. 6 is
  read off the plot to +-0.5 m/s``). A zero paper value with an ``atol`` cannot be checked
  relatively; the note should say which scale the atol is small against.
- ``source``: where the paper states the value (figure, equation, page, section). A row
  whose paper value is not stated by the paper (read off a plot by us, computed by our own
  closed form, taken from an issue) has a source beginning ``not in the paper``
  (``NOT_IN_PAPER``, case-insensitive), e.g. ``not in the paper: W_tot / 2``. Such a row
  never counts as a matched prediction.

Verdicts (column ``verdict``): ``match`` (a prediction or qualitative row within its
tolerance of a value the paper states), ``consistent`` (within tolerance of a value not in
the paper), ``calibrated`` (a calibrated row whose fit still holds), ``by construction`` (the
identity holds), ``miss`` (outside the tolerance, whatever the kind), ``not run`` (no stored
case or column) and ``unclassified`` (no kind). ``within`` (the plain tolerance check) is
given only for prediction and qualitative rows.
"""

from __future__ import annotations

import math
import re
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

import pandas as pd

from pipeline import store
from pipeline.sweep import ROW_KINDS, Case, PaperRow, Study, SweepError

TABLE_COLUMNS = ["study", "case", "column", "unit", "paper", "ours", "diff", "rel_diff",
                 "tolerance", "kind", "verdict", "within", "status", "source", "note"]
SHORT_COLUMNS = ["study", "case", "column", "unit", "paper", "ours", "rel_diff", "kind",
                 "verdict", "status"]
MAX_REL_TOL = 0.25
REASON_MARK = "reason:"
NOT_IN_PAPER = "not in the paper"
UNCLASSIFIED = "unclassified"
VERDICTS = ("match", "consistent", "calibrated", "by construction", "miss", "not run",
            UNCLASSIFIED)
_REASON = re.compile(r"\breason:\s*\S", re.IGNORECASE)


class PaperRowError(SweepError):
    """Paper rows that break the table's conventions (too wide without a reason...)."""


def has_reason(note: str) -> bool:
    """True if a note gives a reason in the ``reason: <text>`` convention."""
    return bool(_REASON.search(note or ""))


def not_in_paper(source: str) -> bool:
    """True if a row's source says the paper does not state its value."""
    return str(source or "").strip().lower().startswith(NOT_IN_PAPER)


def _numeric(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def row_problem(r: PaperRow) -> str | None:
    """Why a paper row is not allowed (None if it is): a too wide prediction tolerance."""
    if r.kind not in ("prediction", "qualitative") or has_reason(r.note):
        return None
    if r.rtol is not None and r.rtol > MAX_REL_TOL:
        return f"rtol = {r.rtol:g} > {MAX_REL_TOL:g}"
    if r.atol is not None and _numeric(r.paper) and r.paper != 0 \
            and r.atol > MAX_REL_TOL * abs(float(r.paper)):
        return (f"atol = {r.atol:g} > {MAX_REL_TOL:g} |paper| = "
                f"{MAX_REL_TOL * abs(float(r.paper)):g}")
    return None


def check_paper_rows(studies: Iterable[Study]) -> None:
    """Reject prediction/qualitative rows wider than 25 % whose note gives no ``reason:``."""
    bad = [f"study {s.name!r}, case {r.case!r}, column {r.column!r} ({r.kind}): {why}"
           for s in studies for r in s.paper if (why := row_problem(r))]
    if bad:
        raise PaperRowError(
            "paper rows with a tolerance wider than 25 % need a measured reason in their "
            "note ('reason: ...'), or another kind:\n  " + "\n  ".join(bad))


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


def verdict(kind: str | None, ran: bool, within: bool, source: str) -> str:
    """The verdict of one row (see the module docstring)."""
    if kind is None or kind not in ROW_KINDS:
        return UNCLASSIFIED
    if not ran:
        return "not run"
    if not within:
        return "miss"
    if kind == "calibrated":
        return "calibrated"
    if kind == "by_construction":
        return "by construction"
    return "consistent" if not_in_paper(source) else "match"


def _stored_row(case: Case, rows: Mapping[str, Mapping[str, Any]],
                cache: dict[str, pd.DataFrame], root: str | Path) -> Mapping[str, Any] | None:
    rec = rows.get(case.case_id)
    if rec is None:
        if case.task not in cache:
            cache[case.task] = store.load_results(case.task, root)
        df = cache[case.task]
        hit = df[df["case_id"] == case.case_id] if "case_id" in df else df.iloc[:0]
        rec = hit.iloc[-1].to_dict() if len(hit) else None
    return rec


def paper_table(studies: Sequence[Study], cases: Iterable[Case],
                rows: Mapping[str, Mapping[str, Any]] | None = None,
                results_root: str | Path = store.DEFAULT_ROOT) -> pd.DataFrame:
    """One row per paper statement: paper value, ours, difference, kind and verdict.

    Raises PaperRowError (before reading any result) if a row breaks the 25 % rule.
    """
    check_paper_rows(studies)
    wanted = {(s.name, r.case) for s in studies for r in s.paper}  # keep only these cases
    by_label = {(c.study, c.label): c for c in cases if (c.study, c.label) in wanted} \
        if wanted else {}
    rows = dict(rows or {})
    cache: dict[str, pd.DataFrame] = {}
    out = []
    for s in studies:
        for r in s.paper:
            case = by_label.get((s.name, r.case))
            rec = None if case is None else _stored_row(case, rows, cache, results_root)
            ours = None if rec is None else rec.get(r.column)
            status = "missing case" if case is None else \
                "not run" if rec is None else str(rec.get("status"))
            ran = rec is not None and r.column in rec
            if rec is not None and r.column not in rec:
                status = f"no column {r.column!r}"
            numeric = _numeric(ours) and _numeric(r.paper)
            diff = float(ours) - float(r.paper) if numeric else None
            rel = diff / abs(float(r.paper)) if numeric and r.paper else None
            ok = ran and compare(r.paper, ours, r.rtol, r.atol)
            out.append({
                "study": s.name, "case": r.case, "column": r.column, "unit": r.unit,
                "paper": r.paper, "ours": ours, "diff": diff, "rel_diff": rel,
                "tolerance": _tolerance_text(r), "kind": r.kind or UNCLASSIFIED,
                "verdict": verdict(r.kind, ran, ok, r.source),
                "within": ok if r.kind in ("prediction", "qualitative") else None,
                "status": status, "source": r.source, "note": r.note,
            })
    return pd.DataFrame(out, columns=TABLE_COLUMNS)


def summary_counts(table: pd.DataFrame) -> str:
    """Counts of paper rows per kind and per verdict, and the predictions matched (text)."""
    if table is None or not len(table):
        return "paper rows: none"
    kinds = table["kind"].fillna(UNCLASSIFIED) if "kind" in table else \
        pd.Series([UNCLASSIFIED] * len(table))
    verdicts = table["verdict"].fillna(UNCLASSIFIED) if "verdict" in table else \
        pd.Series([UNCLASSIFIED] * len(table))
    kc = kinds.value_counts()
    vc = verdicts.value_counts()
    korder = [k for k in (*ROW_KINDS, UNCLASSIFIED) if k in kc] + \
        [k for k in kc.index if k not in (*ROW_KINDS, UNCLASSIFIED)]
    vorder = [v for v in VERDICTS if v in vc] + [v for v in vc.index if v not in VERDICTS]
    sources = table["source"].fillna("") if "source" in table else pd.Series([""] * len(table))
    pred = kinds.isin(["prediction", "qualitative"]).to_numpy() & \
        ~sources.map(not_in_paper).to_numpy()
    matched = int((verdicts.to_numpy()[pred] == "match").sum())
    return "\n".join([
        f"paper rows: {len(table)}; by kind: " + ", ".join(f"{k} {kc[k]}" for k in korder),
        "by verdict: " + ", ".join(f"{v} {vc[v]}" for v in vorder),
        f"predictions matched (prediction + qualitative rows on values the paper states): "
        f"{matched} of {int(pred.sum())}",
    ])


def save_paper_table(table: pd.DataFrame, out: Path) -> pd.DataFrame:
    """Merge a run's paper rows into ``out/paper_table.{parquet,md}`` (newest row wins)."""
    out.mkdir(parents=True, exist_ok=True)
    path = out / "paper_table.parquet"
    new = table.astype({"paper": str, "ours": str})
    for col in ("kind", "verdict"):  # tables of older runs have neither
        if col not in new:
            new[col] = UNCLASSIFIED
    if "within" in new:
        new["within"] = new["within"].astype(object)
    if path.exists():
        old = pd.read_parquet(path)
        new = pd.concat([old, new], ignore_index=True).drop_duplicates(
            ["study", "case", "column"], keep="last")
    for col in ("kind", "verdict"):
        new[col] = new[col].fillna(UNCLASSIFIED)
    order = [c for c in TABLE_COLUMNS if c in new] + [c for c in new if c not in TABLE_COLUMNS]
    new = new[order].reset_index(drop=True)
    new.to_parquet(path)
    (out / "paper_table.md").write_text(
        "# Paper vs ours\n\n" + summary_counts(new).replace("\n", "  \n") + "\n\n"
        + paper_table_markdown(new) + "\n")
    return new


# ---------------------------------------------------------------------------------------
# Numbers with units, four significant digits.
# ---------------------------------------------------------------------------------------

PREFIXED_UNITS = {"Pa", "N", "W", "J", "m", "s", "Hz", "N m", "V", "A", "N/m", "N s/m"}
_PREFIXES = {-9: "n", -6: "µ", -3: "m", 0: "", 3: "k", 6: "M", 9: "G"}


def as_number(v: Any) -> Any:
    """A stored table cell back as bool/float when it is one (the parquet keeps strings)."""
    if isinstance(v, str):
        s = v.strip()
        if s in ("True", "False"):
            return s == "True"
        if s in ("None", "nan", ""):
            return None
        try:
            return float(s)
        except ValueError:
            return v
    return v


def format_quantity(v: Any, unit: str = "") -> str:
    """A value to 4 significant digits with its unit: 23000000.66 Pa -> '23 MPa'."""
    v = as_number(v)
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return "-"
    if isinstance(v, bool) or not _numeric(v):
        return str(v)
    unit = "" if unit in (None, "1", "-") else str(unit)
    x = float(v)
    if unit in PREFIXED_UNITS and x != 0 and (abs(x) >= 1e4 or abs(x) < 1e-2):
        e = int(math.floor(math.log10(abs(x)) / 3.0)) * 3
        e = max(-9, min(9, e))
        text = f"{x / 10.0 ** e:.4g}"
        if abs(float(text)) >= 1000 and e < 9:  # 999.96 rounds up to 1000
            e += 3
            text = f"{x / 10.0 ** e:.4g}"
        num, unit = text, _PREFIXES[e] + unit
    else:
        num = f"{x:.4g}"
    return f"{num} {unit}".strip()


def format_percent(v: Any) -> str:
    """A relative difference as a signed percentage, 4 significant digits."""
    v = as_number(v)
    if v is None or isinstance(v, bool) or not _numeric(v) or math.isnan(float(v)):
        return "-"
    return f"{100.0 * float(v):+.4g} %"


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
    cols = [c for c in (columns or df.columns) if c in df.columns]
    cells = [[_fmt(as_number(v) if c in ("paper", "ours") else v)
              for c, v in zip(cols, row, strict=True)]
             for row in df[cols].itertuples(index=False)]
    if markdown:
        lines = ["| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
        lines += ["| " + " | ".join(c.replace("|", "\\|") for c in r) + " |" for r in cells]
        return "\n".join(lines)
    widths = [max([len(c)] + [len(r[i]) for r in cells]) for i, c in enumerate(cols)]
    lines = ["  ".join(c.ljust(w) for c, w in zip(cols, widths, strict=True))]
    lines.append("  ".join("-" * w for w in widths))
    lines += ["  ".join(v.ljust(w) for v, w in zip(r, widths, strict=True)) for r in cells]
    return "\n".join(lines)


# ---------------------------------------------------------------------------------------
# Renderings of the paper table: values with units, verdicts, Markdown and HTML.
# ---------------------------------------------------------------------------------------

PAGE_COLUMNS = ["case", "column", "paper", "ours", "rel_diff", "tolerance", "kind", "verdict",
                "source", "note"]
FULL_COLUMNS = ["study", "case", "column", "paper", "ours", "diff", "rel_diff", "tolerance",
                "kind", "verdict", "status", "source", "note"]


def display_rows(table: pd.DataFrame, columns: Sequence[str]) -> list[dict[str, str]]:
    """Cells of the paper table as text: numbers to 4 significant digits with their units."""
    out = []
    for rec in table.to_dict("records"):
        unit = str(rec.get("unit") or "")
        cells = {}
        for c in columns:
            v = rec.get(c)
            if c in ("paper", "ours", "diff"):
                cells[c] = format_quantity(v, unit)
            elif c == "rel_diff":
                cells[c] = format_percent(v)
            elif c in ("kind", "verdict"):
                cells[c] = UNCLASSIFIED if v is None or (isinstance(v, float) and math.isnan(v)) \
                    else str(v)
            else:
                cells[c] = _fmt(as_number(v) if c == "within" else v)
        out.append(cells)
    return out


def paper_table_markdown(table: pd.DataFrame, columns: Sequence[str] | None = None) -> str:
    """The paper table as Markdown, values with units."""
    cols = list(columns or FULL_COLUMNS)
    cols = [c for c in cols if c in table.columns]
    lines = ["| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    for cells in display_rows(table, cols):
        lines.append("| " + " | ".join(cells[c].replace("|", "\\|").replace("\n", " ")
                                       for c in cols) + " |")
    return "\n".join(lines)


def inline_html(text: str) -> str:
    """Escaped text with Markdown `code` spans as <code> (no literal backticks)."""
    import html

    return re.sub(r"`([^`]+)`", lambda m: f"<code>{m.group(1)}</code>", html.escape(text))


def html_unit_text(text: str) -> str:
    """Escaped text with unit powers as superscripts (m^3/s -> m&sup3;/s)."""
    import html

    s = html.escape(text)
    return re.sub(r"\^(-?\d+)", lambda m: f"<sup>{m.group(1)}</sup>", s)


def paper_table_html(table: pd.DataFrame, columns: Sequence[str] | None = None) -> str:
    """The paper table as an HTML table; each row coloured by its verdict."""
    import html

    cols = list(columns or FULL_COLUMNS)
    cols = [c for c in cols if c in table.columns]
    head = "".join(f"<th>{html.escape(c)}</th>" for c in cols)
    body = []
    for cells in display_rows(table, cols):
        cls = "v-" + cells.get("verdict", UNCLASSIFIED).replace(" ", "-")
        tds = []
        for c in cols:
            text = html_unit_text(cells[c]) if c in ("paper", "ours", "diff") \
                else inline_html(cells[c])
            num = " num" if c in ("paper", "ours", "diff", "rel_diff") else ""
            tds.append(f"<td class='c-{c}{num}'>{text}</td>")
        body.append(f"<tr class='{cls}'>" + "".join(tds) + "</tr>")
    return ("<div class='scroll'><table class='paper'><thead><tr>" + head
            + "</tr></thead><tbody>" + "\n".join(body) + "</tbody></table></div>")
