"""Reports built from stored results: the paper-vs-ours table (and, later, figures)."""

from __future__ import annotations

import functools
import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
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


def save_paper_table(table: pd.DataFrame, out: Path) -> pd.DataFrame:
    """Merge a run's paper rows into ``out/paper_table.{parquet,md}`` (newest row wins)."""
    out.mkdir(parents=True, exist_ok=True)
    path = out / "paper_table.parquet"
    new = table.astype({"paper": str, "ours": str})
    if path.exists():
        old = pd.read_parquet(path)
        new = pd.concat([old, new], ignore_index=True).drop_duplicates(
            ["study", "case", "column"], keep="last")
    new.to_parquet(path)
    (out / "paper_table.md").write_text(format_table(new, markdown=True) + "\n")
    return new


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


# ---------------------------------------------------------------------------------------
# Figures and pages: generic plots of stored results, driven by conf/report/pages.yaml.
# ---------------------------------------------------------------------------------------

FIGURE_KINDS = ("lines", "scatter", "bar", "heatmap", "series", "path3d")


@functools.cache
def study_case_ids(study: str) -> frozenset[str]:
    """Case ids a study defines (composed from conf/study/<study>.yaml and expanded).

    A case shared by several studies is stored once, under whichever study ran it first, so
    a figure selects "the rows of study X" by the cases X defines, not by the stored column.
    """
    from hydra import compose, initialize_config_dir
    from omegaconf import OmegaConf

    from pipeline.app import CONF_DIR, studies_from_config
    from pipeline.sweep import expand_all

    with initialize_config_dir(config_dir=CONF_DIR, version_base="1.3"):
        cfg = compose(config_name="config", overrides=[f"+study@studies.{study}={study}"])
    plain = OmegaConf.to_container(cfg, resolve=True)
    return frozenset(c.case_id for c in expand_all(studies_from_config(plain, None)))


def _select(df: pd.DataFrame, spec: Mapping[str, Any]) -> pd.DataFrame:
    """Rows of a figure: optional study, status (default ok) and equality filters."""
    if "study" in spec:
        df = df[df["case_id"].isin(study_case_ids(spec["study"]))]
    if "label" in df:  # the case's label without its sub-grid suffix: "c[x=1]" -> "c"
        df = df.assign(label_base=df["label"].astype(str).str.replace(r"\[.*\]$", "",
                                                                      regex=True))
    status = spec.get("status", "ok")
    if status != "any" and "status" in df:
        df = df[df["status"].isin([status] if isinstance(status, str) else status)]
    for col, val in (spec.get("where") or {}).items():
        if col not in df:
            raise KeyError(f"figure {spec.get('name')}: no column {col!r}")
        vals = val if isinstance(val, list) else [val]
        if all(isinstance(v, float) for v in vals):
            mask = np.zeros(len(df), dtype=bool)
            for v in vals:
                mask |= np.isclose(df[col].astype(float), v, rtol=1e-9, atol=1e-15)
            df = df[mask]
        else:
            df = df[df[col].isin(vals)]
    return df


def _label(df: pd.DataFrame, col: str, spec: Mapping[str, Any], axis: str) -> str:
    if spec.get(f"{axis}label"):
        return str(spec[f"{axis}label"])
    unit = df.attrs.get("units", {}).get(col, "")
    return f"{col} [{unit}]" if unit and unit != "1" else col


def _draw_lines(ax: Any, df: pd.DataFrame, spec: Mapping[str, Any]) -> None:
    x = spec["x"]
    ys = spec["y"] if isinstance(spec["y"], list) else [spec["y"]]
    xs, yscale = float(spec.get("xscale", 1.0)), float(spec.get("yscale", 1.0))
    groups = df.groupby(spec["hue"], sort=True) if spec.get("hue") else [(None, df)]
    marker = spec.get("marker", "")
    for key, g in groups:
        g = g.sort_values(x)
        for y in ys:
            name = y if key is None else (f"{spec['hue']}={key:.4g}" if isinstance(key, float)
                                          else f"{spec['hue']}={key}")
            if key is not None and len(ys) > 1:
                name = f"{y}, {name}"
            ax.plot(g[x] * xs, g[y] * yscale, marker=marker, label=name)
    ax.set_xlabel(_label(df, x, spec, "x"))
    ax.set_ylabel(_label(df, ys[0], spec, "y") if len(ys) == 1 or spec.get("ylabel")
                  else ", ".join(ys))
    if len(ys) > 1 or spec.get("hue"):
        ax.legend(fontsize="small")


def _draw_scatter(ax: Any, df: pd.DataFrame, spec: Mapping[str, Any]) -> None:
    x, y = spec["x"], spec["y"]
    xs, ys = float(spec.get("xscale", 1.0)), float(spec.get("yscale", 1.0))
    c = df[spec["hue"]] if spec.get("hue") else None
    sc = ax.scatter(df[x] * xs, df[y] * ys, c=c, s=18)
    if c is not None:
        ax.figure.colorbar(sc, ax=ax).set_label(spec["hue"])
    ax.set_xlabel(_label(df, x, spec, "x"))
    ax.set_ylabel(_label(df, y, spec, "y"))


def _draw_path3d(fig: Any, df: pd.DataFrame, spec: Mapping[str, Any],
                 recordings_root: Path) -> None:
    from pipeline.record import read_recording, recording_path

    ax = fig.add_subplot(projection="3d")
    labels = spec.get("labels")
    rows = df if labels is None else df[df["label"].isin(labels)]
    for _, r in rows.iterrows():
        path = recording_path(r["task"], r["case_id"], recordings_root)
        rec = read_recording(path) if path.exists() else {}
        if spec["series"] not in rec:
            continue
        d = rec[spec["series"]]
        tl = next(k for k in d if k != "values")
        xyz = d["values"][d[tl].argsort()] * float(spec.get("scale", 1.0))
        ax.plot(xyz[:, 0], xyz[:, 1], xyz[:, 2], label=str(r["label"]))
        ax.scatter(*xyz[0], marker="o", s=12)
    names = spec.get("axes", ["x", "y", "z"])
    ax.set_xlabel(names[0])
    ax.set_ylabel(names[1])
    ax.set_zlabel(names[2])
    ax.legend(fontsize="x-small")


def _aggregate(g: pd.DataFrame, y: str, agg: str) -> float:
    if agg == "ok_rate":
        return float((g["status"] == "ok").mean())
    if agg == "count":
        return float(len(g))
    return float(getattr(g[y], agg)())


def _draw_bar(ax: Any, df: pd.DataFrame, spec: Mapping[str, Any]) -> None:
    x, y, agg = spec["x"], spec.get("y", "status"), spec.get("agg", "mean")
    keys = sorted(df[x].unique())
    vals = [_aggregate(df[df[x] == k], y, agg) for k in keys]
    ax.bar([str(k) for k in keys], vals)
    for i, v in enumerate(vals):
        ax.annotate(f"{v:.3g}", (i, v), ha="center", va="bottom", fontsize="small")
    ax.set_xlabel(x)
    ax.set_ylabel(spec.get("ylabel") or f"{agg}({y})")


def _draw_heatmap(ax: Any, df: pd.DataFrame, spec: Mapping[str, Any]) -> None:
    x, y, v = spec["x"], spec["y"], spec["value"]
    if v == "ok_rate":  # fraction of cases with status ok in each cell
        df = df.assign(ok_rate=(df["status"] == "ok").astype(float))
    pv = df.pivot_table(index=y, columns=x, values=v, aggfunc=spec.get("agg", "mean"))
    if spec.get("vlog10"):
        pv = np.log10(pv.astype(float))
    xs, ys = float(spec.get("xscale", 1.0)), float(spec.get("yscale", 1.0))
    im = ax.pcolormesh(pv.columns.astype(float) * xs, pv.index.astype(float) * ys,
                       pv.values * float(spec.get("vscale", 1.0)), shading="nearest")
    if "contour" in spec:  # e.g. the zero-margin line of a regulation map
        cs = ax.contour(pv.columns.astype(float) * xs, pv.index.astype(float) * ys,
                        pv.values, levels=[float(spec["contour"])], colors="k")
        ax.clabel(cs, fmt=lambda v: f"{v:g}", fontsize="small")
    cb = ax.figure.colorbar(im, ax=ax)
    cb.set_label(spec.get("vlabel") or _label(df, v, {}, "v"))
    ax.set_xlabel(_label(df, x, spec, "x"))
    ax.set_ylabel(_label(df, y, spec, "y"))


def _draw_series(fig: Any, df: pd.DataFrame, spec: Mapping[str, Any],
                 recordings_root: Path) -> None:
    """Time histories of labelled cases: one colour per case, one line style per component."""
    import re

    from pipeline.record import read_recording, recording_path

    names = spec["series"] if isinstance(spec["series"], list) else [spec["series"]]
    labels = spec.get("labels")
    rows = df if labels is None else df[df["label"].isin(labels)]
    if labels is not None:
        order = {lb: i for i, lb in enumerate(labels)}
        rows = rows.assign(_o=rows["label"].map(order)).sort_values("_o")
    axes = fig.subplots(len(names), 1, sharex=True, squeeze=False)[:, 0]
    scale = spec.get("scale", {})
    styles = ["-", "--", ":", "-.", (0, (5, 1, 1, 1)), (0, (1, 3))]
    comp: dict[str, list[str]] = {}
    single = len(rows) == 1
    for ci, (_, r) in enumerate(rows.iterrows()):
        path = recording_path(r["task"], r["case_id"], recordings_root)
        rec = read_recording(path) if path.exists() else {}
        color = f"C{ci % 10}"
        for ax, name in zip(axes, names, strict=True):
            if name not in rec:
                continue
            d = rec[name]
            tl = next(k for k in d if k not in ("values", "names"))
            order_t = d[tl].argsort()
            vals = d["values"][order_t] * float(scale.get(name, 1.0))
            vals = vals.reshape(len(order_t), -1)
            comp[name] = [str(n) for n in d.get("names", [name.split("/")[-1]])]
            for j in range(vals.shape[1]):
                if single:  # one case: a colour per component, each named in the legend
                    ax.plot(d[tl][order_t], vals[:, j], color=f"C{j % 10}", lw=1.2,
                            label=re.sub(r" \[.*\]$", "", comp[name][j])
                            if j < len(comp[name]) else None)
                else:
                    ax.plot(d[tl][order_t], vals[:, j], color=color, lw=1.2,
                            ls=styles[j % len(styles)],
                            label=str(r["label"]) if j == 0 else None)
            ax.set_xlabel("t [s]" if tl == "t" else tl)
    for ax, name in zip(axes, names, strict=True):
        parts = comp.get(name, [name])
        units = {m.group(1) for p in parts if (m := re.search(r"\[(.*)\]$", p))}
        bare = [re.sub(r" \[.*\]$", "", p) for p in parts]
        default = ", ".join(bare) + (f" [{units.pop()}]" if len(units) == 1 else "")
        ax.set_ylabel((spec.get("ylabels") or {}).get(name, default), fontsize="small")
        if single:
            ax.set_title(name, fontsize="small")
            if len(parts) > 1:
                ax.legend(fontsize="x-small", ncol=min(len(parts), 5))
        elif len(parts) > 1:
            ax.set_title(name + ": " + ", ".join(
                f"{b} {'solid' if j == 0 else ['dashed', 'dotted', 'dash-dot'][(j - 1) % 3]}"
                for j, b in enumerate(bare)), fontsize="small")
        else:
            ax.set_title(name, fontsize="small")
        ylog = spec.get("ylog")
        if ylog is True or (isinstance(ylog, list) and name in ylog):  # spans decades
            ax.set_yscale("symlog", linthresh=float(spec.get("linthresh", 1e-3)))
        ax.grid(True, alpha=0.3)
    if not single and axes[0].get_legend_handles_labels()[0]:
        axes[0].legend(fontsize="x-small", ncol=2)


def draw_figure(spec: Mapping[str, Any], results_root: str | Path,
                recordings_root: str | Path, path: Path) -> Path | None:
    """Draw one figure spec to a PNG; None if there are no rows to draw."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    kind = spec.get("kind", "lines")
    if kind not in FIGURE_KINDS:
        raise ValueError(f"figure {spec.get('name')}: kind {kind!r} not in {FIGURE_KINDS}")
    raw = (store.load_table(spec["task"], spec["table"], results_root) if spec.get("table")
           else store.load_results(spec["task"], results_root))
    if spec.get("table") and len(raw):  # each table row with its case's params and status
        parent = store.load_results(spec["task"], results_root)
        units = {**parent.attrs.get("units", {}), **raw.attrs.get("units", {})}
        raw = raw.merge(parent.drop(columns=[c for c in parent.columns
                                             if c in raw.columns and c != "case_id"]),
                        on="case_id", how="left")
        raw.attrs = {"units": units}
    df = _select(raw, spec)
    if df.empty:
        return None
    size = spec.get("size", [7.0, 4.5 if kind != "series" else 2.2 * (
        len(spec["series"]) if isinstance(spec["series"], list) else 1) + 1.0])
    fig = plt.figure(figsize=tuple(size), dpi=110)
    if kind == "series":
        _draw_series(fig, df, spec, Path(recordings_root))
    elif kind == "path3d":
        _draw_path3d(fig, df, spec, Path(recordings_root))
    else:
        ax = fig.add_subplot()
        {"lines": _draw_lines, "scatter": _draw_scatter, "bar": _draw_bar,
         "heatmap": _draw_heatmap}[kind](ax, df, spec)
        if spec.get("logy") and kind in ("lines", "scatter"):  # symlog: zeros allowed
            ax.set_yscale("symlog", linthresh=float(spec.get("linthresh", 1e-10)))
        ax.grid(True, alpha=0.3)
    fig.suptitle(spec.get("title", spec.get("name", "")), fontsize="medium")
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path)
    plt.close(fig)
    return path


def _html(title: str, body_md: list[tuple[str, str]]) -> str:
    import html

    parts = [f"<html><head><meta charset='utf-8'><title>{html.escape(title)}</title>"
             "<style>body{font-family:sans-serif;max-width:1100px;margin:auto}"
             "table{border-collapse:collapse;font-size:small}td,th{border:1px solid #ccc;"
             "padding:2px 6px}</style></head><body>"]
    for kind, content in body_md:
        if kind == "h1":
            parts.append(f"<h1>{html.escape(content)}</h1>")
        elif kind == "h2":
            parts.append(f"<h2>{html.escape(content)}</h2>")
        elif kind == "img":
            parts.append(f"<p><img src='{html.escape(content)}' style='max-width:100%'></p>")
        elif kind == "table":
            parts.append(content)
        else:
            parts.append(f"<p>{html.escape(content)}</p>")
    parts.append("</body></html>")
    return "\n".join(parts)


def build_pages(pages: Mapping[str, Mapping[str, Any]], results_root: str | Path,
                recordings_root: str | Path, out: str | Path,
                table: pd.DataFrame | None = None) -> list[Path]:
    """Write one Markdown + HTML page per paper with its figures and paper table."""
    out = Path(out)
    written = []
    index = ["# mechsweep paper-reproduction report", ""]
    for key, page in pages.items():
        pdir = out / key
        md = [f"# {page.get('title', key)}", ""]
        blocks: list[tuple[str, str]] = [("h1", page.get("title", key))]
        if page.get("intro"):
            md += [page["intro"], ""]
            blocks.append(("p", page["intro"]))
        studies = set(page.get("studies") or [])
        if table is not None and len(table) and studies:
            t = table[table["study"].isin(studies)]
            if len(t):
                cols = ["case", "column", "unit", "paper", "ours", "diff", "rel_diff",
                        "tolerance", "within", "source", "note"]
                md += ["## Paper vs ours", "", format_table(t, cols, markdown=True), ""]
                blocks += [("h2", "Paper vs ours"),
                           ("table", t[cols].to_html(index=False, na_rep="-"))]
        for spec in page.get("figures") or []:
            name = spec["name"]
            try:
                png = draw_figure(spec, results_root, recordings_root, pdir / f"{name}.png")
            except (KeyError, ValueError) as exc:
                md += [f"*figure {name} not drawn: {exc}*", ""]
                continue
            if png is None:
                md += [f"*figure {name}: no results yet (run its experiment)*", ""]
                continue
            cap = spec.get("caption", "")
            md += [f"## {spec.get('title', name)}", "", f"![{name}]({name}.png)", "", cap, ""]
            blocks += [("h2", spec.get("title", name)), ("img", f"{name}.png"), ("p", cap)]
        pdir.mkdir(parents=True, exist_ok=True)
        (pdir / "index.md").write_text("\n".join(md) + "\n")
        (pdir / "index.html").write_text(_html(page.get("title", key), blocks))
        written.append(pdir / "index.md")
        index.append(f"- [{page.get('title', key)}]({key}/index.md)")
    out.mkdir(parents=True, exist_ok=True)
    (out / "index.md").write_text("\n".join(index) + "\n")
    return written


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m pipeline report``: build outputs/report/ from the stored results."""
    import argparse

    import yaml

    root = Path(__file__).resolve().parent.parent
    ap = argparse.ArgumentParser(prog="mechsweep report")
    ap.add_argument("--output-dir", type=Path, default=Path("outputs"),
                    help="the run's output_dir (results/, recordings/ below it)")
    ap.add_argument("--pages", type=Path, default=root / "conf" / "report" / "pages.yaml")
    a = ap.parse_args(argv)
    pages = yaml.safe_load(a.pages.read_text())["pages"]
    out = a.output_dir / "report"
    tpath = out / "paper_table.parquet"
    table = pd.read_parquet(tpath) if tpath.exists() else None
    written = build_pages(pages, a.output_dir / "results", a.output_dir / "recordings", out,
                          table)
    for w in written:
        print(f"wrote {w}")
    return 0
