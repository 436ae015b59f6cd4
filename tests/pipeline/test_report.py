"""Report: paper table merge, figures drawn from stored results and recordings."""

import pandas as pd

from pipeline.execute import ExecOptions, execute
from pipeline.report import build_pages, compare, save_paper_table
from pipeline.sweep import Study, expand


def test_compare_semantics():
    assert compare(1.0, 1.0 + 1e-10, 1e-9, None)
    assert not compare(1.0, 1.1, 0.05, None)
    assert compare(0.0, 0.01, None, 0.01) and not compare(0.0, 0.0101, None, 0.01)
    assert compare(True, True, None, None) and not compare(True, False, None, None)
    assert not compare(1.0, None, 1.0, 1.0) and not compare(1.0, float("nan"), 1.0, 1.0)


def test_paper_table_merges_newest_wins(tmp_path):
    row = {"study": "s", "case": "c", "column": "y", "paper": 1.0, "ours": 1.0}
    save_paper_table(pd.DataFrame([row]), tmp_path)
    save_paper_table(pd.DataFrame([{**row, "ours": 2.0}, {**row, "case": "d"}]), tmp_path)
    t = pd.read_parquet(tmp_path / "paper_table.parquet")
    assert len(t) == 2 and t.set_index("case").loc["c", "ours"] == "2.0"


def test_pages_with_every_figure_kind(tmp_path):
    out = tmp_path / "outputs"
    cases = expand(Study("s", "demo", cases=[{"label": "one", "x": 1.0}],
                         grid={"x": [0.5, 1.5, 2.0], "a": [1.0, 2.0]}))
    execute(cases, ExecOptions(results_root=out / "results", recordings_root=out / "recordings",
                               progress=False, backend="sequential"))
    figs = [
        {"name": "l", "kind": "lines", "task": "demo", "x": "x", "y": "y", "hue": "a"},
        {"name": "b", "kind": "bar", "task": "demo", "x": "a", "y": "y", "agg": "mean",
         "status": "any"},
        {"name": "h", "kind": "heatmap", "task": "demo", "x": "x", "y": "a", "value": "y"},
        {"name": "s", "kind": "series", "task": "demo", "labels": ["one"],
         "series": ["out/y", "out/both"]},
        {"name": "t", "kind": "scatter", "task": "demo", "table": "front", "x": "k", "y": "yk",
         "hue": "x"},
        {"name": "p", "kind": "path3d", "task": "demo", "labels": ["one"], "series": "path"},
        {"name": "none", "kind": "lines", "task": "demo", "x": "x", "y": "y",
         "where": {"a": 99.0}},
    ]
    table = pd.DataFrame([{"study": "s", "case": "one", "column": "y", "unit": "m",
                           "paper": 2.0, "ours": 2.0, "diff": 0.0, "rel_diff": 0.0,
                           "tolerance": "exact", "within": True, "source": "", "note": ""}])
    build_pages({"demo": {"title": "Demo", "studies": ["s"], "figures": figs}},
                out / "results", out / "recordings", out / "report", table)
    page = (out / "report" / "demo" / "index.md").read_text()
    for n in "lbhstp":
        png = out / "report" / "demo" / f"{n}.png"
        assert png.exists() and png.stat().st_size > 5000
        assert f"({n}.png)" in page
    assert "no results yet" in page and "Paper vs ours" in page
    assert (out / "report" / "demo" / "index.html").exists()
