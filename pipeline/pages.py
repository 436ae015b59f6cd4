"""Report pages: one Markdown + HTML page per paper (paper table, figures) and an index.

``python -m pipeline report [output_dir=DIR | --output-dir DIR] [pages=FILE]`` rebuilds
``DIR/report/`` from the stored results of ``DIR`` (default ``outputs``).
"""

from __future__ import annotations

import html
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import pandas as pd

from pipeline.figures import FigureOutcome, conf_dir, make_figure
from pipeline.paper_table import (
    PAGE_COLUMNS,
    inline_html,
    paper_table_html,
    paper_table_markdown,
    summary_counts,
)

CSS = """
body{font-family:system-ui,-apple-system,'Segoe UI',sans-serif;max-width:1260px;margin:1.5em auto;
 padding:0 1em;color:#222;line-height:1.45}
h1{font-size:1.6em;margin-bottom:.3em}h2{font-size:1.2em;margin-top:1.6em;
 border-bottom:1px solid #ddd;padding-bottom:.2em}
body.wide{max-width:none}a{color:#1a5fb4}nav{font-size:small;margin-bottom:1em}
code{background:#f2f2f2;padding:1px 4px;border-radius:3px;font-size:.92em}
table{border-collapse:collapse;font-size:12px;margin:.5em 0}
td,th{border:1px solid #d4d4d4;padding:3px 6px;vertical-align:top;text-align:left}
th{background:#f4f4f4}td.num{text-align:right;white-space:nowrap}
td.c-source{min-width:10em}td.c-note{min-width:16em}
.scroll{overflow-x:auto}
td.c-tolerance,td.c-verdict{white-space:nowrap}
tr.v-match td{background:#eaf7ea}tr.v-miss td{background:#fbe6e6}
tr.v-calibrated td{background:#eef2fb}tr.v-by-construction td{background:#f3f3f3}
tr.v-consistent td{background:#f4f8ea}tr.v-unclassified td{background:#fff7df}
tr.v-not-run td{background:#fff;color:#888}
.note{background:#fff7df;border-left:4px solid #e0b000;padding:.5em .8em;margin:.6em 0}
.counts{background:#f6f8fa;border:1px solid #e1e4e8;padding:.5em .8em;white-space:pre-line}
img{max-width:100%;border:1px solid #eee}figure{margin:.5em 0}
figcaption{font-size:small;color:#555}ul.toc{columns:2;font-size:small}
dl.legend dt{font-weight:600}dl.legend dd{margin:0 0 .3em 1.2em}
"""

KIND_LEGEND = {
    "prediction": "no parameter of ours was set from this number or its figure",
    "calibrated": "a parameter of ours was fitted to this number (the note names it)",
    "by_construction": "follows from an input or an identity",
    "qualitative": "a direction or a regime the paper describes",
    "unclassified": "no kind given yet",
}
VERDICT_LEGEND = {
    "match": "a prediction or qualitative row within its tolerance of a value the paper "
             "states",
    "consistent": "within tolerance of a reference value that is not in the paper",
    "calibrated": "the fit to the paper value still holds (not a reproduction)",
    "by construction": "the identity holds",
    "miss": "outside the tolerance",
    "not run": "no stored case or column",
    "unclassified": "no kind, so no verdict",
}


def run_command(experiment: str, output_dir: str | Path | None = None) -> str:
    """The command that produces an experiment's results (in the report's output_dir)."""
    cmd = "python -m pipeline" + ("" if experiment == "paper" else f" experiment={experiment}")
    if output_dir is not None and str(output_dir) not in ("outputs", "outputs/"):
        cmd += f" output_dir={output_dir}"
    return cmd


def not_drawn_text(fig: FigureOutcome, output_dir: str | Path | None) -> str:
    """The note that replaces a figure which cannot be drawn yet (Markdown)."""
    main = " (the main job)" if fig.experiment == "paper" else ""
    return (f"No results yet for figure {fig.name}: {fig.reason}. Run its experiment{main} "
            f"to produce it: `{run_command(fig.experiment, output_dir)}`, then "
            f"`python -m pipeline report"
            + (f" output_dir={output_dir}`." if output_dir is not None
               and str(output_dir) not in ("outputs", "outputs/") else "`."))


def _document(title: str, body: list[str], nav: str = "", wide: bool = False) -> str:
    return ("<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'>"
            f"<title>{html.escape(title)}</title><style>{CSS}</style></head>"
            + ("<body class='wide'>" if wide else "<body>")
            + (f"<nav>{nav}</nav>" if nav else "") + "\n".join(body) + "</body></html>\n")


def _counts_html(table: pd.DataFrame) -> str:
    return f"<div class='counts'>{html.escape(summary_counts(table))}</div>"


def _legend_html() -> str:
    rows = ["<h2>How to read the paper table</h2><p>Each row compares one number or "
            "statement of the paper (<em>paper</em>) with our stored result (<em>ours</em>). "
            "Its <em>kind</em> says what agreement it can show; its <em>verdict</em> says "
            "what it shows. Only <em>match</em> rows are reproductions.</p>",
            "<dl class='legend'>"]
    rows += [f"<dt>kind {html.escape(k)}</dt><dd>{html.escape(v)}</dd>"
             for k, v in KIND_LEGEND.items()]
    rows += [f"<dt>verdict {html.escape(k)}</dt><dd>{html.escape(v)}</dd>"
             for k, v in VERDICT_LEGEND.items()]
    rows.append("</dl>")
    return "\n".join(rows)


def _page(key: str, page: Mapping[str, Any], results_root: Path, recordings_root: Path,
          pdir: Path, table: pd.DataFrame | None, output_dir: str | Path | None,
          searchpath: tuple[str, ...]) -> tuple[str, str, dict[str, int]]:
    title = str(page.get("title", key))
    md = [f"# {title}", "", "[All papers](../index.md)", ""]
    body = [f"<h1>{html.escape(title)}</h1>"]
    if page.get("intro"):
        md += [str(page["intro"]), ""]
        body.append(f"<p>{inline_html(str(page['intro']))}</p>")
    order = {s: i for i, s in enumerate(page.get("studies") or [])}
    studies = set(order)
    t = None
    if table is not None and len(table):  # the page's studies in their listed order
        t = table[table["study"].isin(studies)]
        t = t.iloc[t["study"].map(order).argsort(kind="stable")]
    figures = []
    for spec in page.get("figures") or []:
        try:
            figures.append(make_figure(spec, results_root, recordings_root,
                                       pdir / f"{spec['name']}.png", searchpath))
        except (KeyError, ValueError) as exc:
            figures.append(FigureOutcome(str(spec.get("name")), None, f"error: {exc}",
                                         str(spec.get("experiment", "paper"))))
    drawn = sum(f.path is not None for f in figures)
    body.append(f"<p>{drawn} of {len(figures)} figures drawn"
                + (f"; {len(t)} paper rows." if t is not None else "; no paper rows stored "
                   "(run the main job).") + "</p>")
    toc = [f"<li><a href='#{html.escape(f.name)}'>{html.escape(f.name)}</a>"
           + ("" if f.path else " (not drawn)") + "</li>" for f in figures]
    if toc:
        body.append("<ul class='toc'>" + "".join(toc) + "</ul>")
    if t is not None and len(t):
        md += ["## Paper vs ours", "", summary_counts(t).replace("\n", "  \n"), "",
               paper_table_markdown(t, PAGE_COLUMNS), ""]
        body += ["<h2>Paper vs ours</h2>", _counts_html(t), paper_table_html(t, PAGE_COLUMNS)]
    elif studies:
        note = ("No paper rows stored yet: run the main job "
                f"(`{run_command('paper', output_dir)}`).")
        md += ["## Paper vs ours", "", f"*{note}*", ""]
        body += ["<h2>Paper vs ours</h2>", f"<p class='note'>{inline_html(note)}</p>"]
    specs = {str(s.get("name")): s for s in page.get("figures") or []}
    for f in figures:
        spec = specs.get(f.name, {})
        ftitle = str(spec.get("title", f.name))
        cap = str(spec.get("caption", ""))
        md += [f"## {ftitle}", ""]
        body.append(f"<h2 id='{html.escape(f.name)}'>{html.escape(ftitle)}</h2>")
        if f.path is None:
            note = not_drawn_text(f, output_dir)
            md += [f"*{note}*", ""]
            body.append(f"<p class='note'>{inline_html(note)}</p>")
            continue
        md += [f"![{f.name}]({f.name}.png)", ""] + ([cap, ""] if cap else [])
        body.append(f"<figure><img src='{html.escape(f.name)}.png' alt='{html.escape(f.name)}'>"
                    + (f"<figcaption>{inline_html(cap)}</figcaption>" if cap else "")
                    + "</figure>")
    page_html = _document(title, body, "<a href='../index.html'>&larr; all papers</a>")
    stats = {"figures": len(figures), "drawn": drawn, "rows": 0 if t is None else len(t)}
    return "\n".join(md) + "\n", page_html, stats


def build_pages(pages: Mapping[str, Mapping[str, Any]], results_root: str | Path,
                recordings_root: str | Path, out: str | Path,
                table: pd.DataFrame | None = None, output_dir: str | Path | None = None,
                searchpath: Sequence[str] = ()) -> list[Path]:
    """Write one Markdown + HTML page per paper, ``index.{md,html}`` and the full table.

    ``output_dir``: the run folder the commands in the not-drawn notes should name.
    Returns the Markdown pages written.
    """
    out = Path(out)
    written = []
    md_index = ["# mechsweep paper-reproduction report", ""]
    html_index = ["<h1>mechsweep: paper-reproduction report</h1>",
                  "<p>One page per paper of IJMC Vol. 08 No. 02 (2007): the paper-vs-ours "
                  "table and the figures redrawn from the stored results.</p>"]
    if table is not None and len(table):
        md_index += [summary_counts(table).replace("\n", "  \n"), "",
                     "[Full paper table](paper_table.md)", ""]
        html_index += [_counts_html(table),
                       "<p><a href='paper_table.html'>Full paper table</a> "
                       "(<a href='paper_table.md'>Markdown</a>, paper_table.parquet)</p>"]
    else:
        note = ("No paper table yet: run the main job "
                f"(`{run_command('paper', output_dir)}`).")
        md_index += [f"*{note}*", ""]
        html_index.append(f"<p class='note'>{inline_html(note)}</p>")
    html_index.append("<h2>Papers</h2><ul>")
    for key, page in pages.items():
        pdir = out / key
        pdir.mkdir(parents=True, exist_ok=True)
        md, page_html, st = _page(key, page, Path(results_root), Path(recordings_root), pdir,
                                  table, output_dir, tuple(searchpath))
        (pdir / "index.md").write_text(md)
        (pdir / "index.html").write_text(page_html)
        written.append(pdir / "index.md")
        title = str(page.get("title", key))
        info = f"{st['drawn']} of {st['figures']} figures drawn, {st['rows']} paper rows"
        md_index.append(f"- [{title}]({key}/index.md): {info}")
        html_index.append(f"<li><a href='{html.escape(key)}/index.html'>{html.escape(title)}"
                          f"</a> &mdash; {html.escape(info)}</li>")
    html_index.append("</ul>")
    html_index.append(_legend_html())
    out.mkdir(parents=True, exist_ok=True)
    (out / "index.md").write_text("\n".join(md_index) + "\n")
    (out / "index.html").write_text(_document("mechsweep report", html_index))
    if table is not None and len(table):  # in the pages' study order, then the others
        order = {s: i for i, s in enumerate(
            s for page in pages.values() for s in page.get("studies") or [])}
        full = table.iloc[table["study"].map(lambda s: order.get(s, len(order)))
                          .argsort(kind="stable")]
        (out / "paper_table.html").write_text(_document(
            "Paper vs ours", ["<h1>Paper vs ours</h1>", _counts_html(full),
                              paper_table_html(full), _legend_html()],
            "<a href='index.html'>&larr; all papers</a>", wide=True))
    return written


def _argv(argv: Sequence[str]) -> list[str]:
    """Hydra-style ``key=value`` arguments as options: output_dir=X -> --output-dir X."""
    out: list[str] = []
    for a in argv:
        if not a.startswith("-") and "=" in a:
            key, val = a.split("=", 1)
            if key not in ("output_dir", "pages"):
                raise SystemExit(f"mechsweep report: unknown argument {key!r} "
                                 "(allowed: output_dir=DIR, pages=FILE)")
            out += [f"--{key.replace('_', '-')}", val]
        else:
            out.append(a)
    return out


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m pipeline report``: build DIR/report/ from the stored results of DIR."""
    import argparse
    import sys

    import yaml

    ap = argparse.ArgumentParser(
        prog="mechsweep report",
        description="Rebuild the report pages of a run: output_dir=DIR (or --output-dir DIR).")
    ap.add_argument("--output-dir", type=Path, default=Path("outputs"),
                    help="the run's output_dir (results/, recordings/ below it)")
    ap.add_argument("--pages", type=Path, default=conf_dir() / "report" / "pages.yaml")
    a = ap.parse_args(_argv(list(sys.argv[1:] if argv is None else argv)))
    pages = yaml.safe_load(a.pages.read_text())["pages"]
    out = a.output_dir / "report"
    tpath = out / "paper_table.parquet"
    table = pd.read_parquet(tpath) if tpath.exists() else None
    written = build_pages(pages, a.output_dir / "results", a.output_dir / "recordings", out,
                          table, output_dir=a.output_dir)
    for w in written:
        print(f"wrote {w}")
    print(f"wrote {out / 'index.html'}")
    return 0
