"""Report: paper table kinds and verdicts, merge, number formatting, pages and figures."""

import subprocess
import sys

import pandas as pd
import pytest
import yaml

from pipeline.execute import ExecOptions, execute
from pipeline.figures import FIGURE_KINDS, conf_dir
from pipeline.report import (
    SHORT_COLUMNS,
    PaperRowError,
    build_pages,
    compare,
    draw_figure,
    format_quantity,
    format_table,
    paper_table,
    save_paper_table,
    summary_counts,
)
from pipeline.sweep import PaperRow, Study, expand
from tests.conftest import ROOT


def test_compare_semantics():
    assert compare(1.0, 1.0 + 1e-10, 1e-9, None)
    assert not compare(1.0, 1.1, 0.05, None)
    assert compare(0.0, 0.01, None, 0.01) and not compare(0.0, 0.0101, None, 0.01)
    assert compare(True, True, None, None) and not compare(True, False, None, None)
    assert not compare(1.0, None, 1.0, 1.0) and not compare(1.0, float("nan"), 1.0, 1.0)


def _study(*rows):
    """A demo study (y = a x^2 with a = 2, so x = 1 gives y = 2 m) with the given rows."""
    paper = [PaperRow(study="s", case="one", column="y", unit="m", **r) for r in rows]
    return Study("s", "demo", cases=[{"label": "one", "x": 1.0}], paper=paper)


def _table(study, tmp_path):
    cases = expand(study)
    root = tmp_path / "results"
    summary = execute(cases, ExecOptions(results_root=root, recordings_root=tmp_path / "rec",
                                         progress=False, backend="sequential", record=False))
    return paper_table([study], cases, summary.rows, root)


def test_kinds_and_verdicts(tmp_path):
    s = _study(
        {"paper": 2.1, "rtol": 0.1, "kind": "prediction", "source": "fig. 1"},
        {"paper": 3.0, "rtol": 0.1, "kind": "prediction", "source": "fig. 1"},
        {"paper": 2.0, "rtol": 1e-9, "kind": "calibrated", "source": "eq. 2", "note": "a"},
        {"paper": 2.5, "rtol": 1e-9, "kind": "calibrated", "source": "eq. 2"},
        {"paper": 2.0, "rtol": 1e-12, "kind": "by_construction", "source": "eq. 3"},
        {"paper": 2.05, "rtol": 0.05, "kind": "prediction",
         "source": "Not in the paper: our closed form"},
    )
    t = _table(s, tmp_path)
    assert list(t["verdict"]) == ["match", "miss", "calibrated", "miss", "by construction",
                                  "consistent"]
    # `within` is the tolerance check of prediction / qualitative rows only
    assert list(t["within"]) == [True, False, None, None, None, True]
    text = summary_counts(t)
    assert "prediction 3, calibrated 2, by_construction 1" in text
    assert "match 1, consistent 1, calibrated 1, by construction 1, miss 2" in text
    # the calibrated row that holds and the "not in the paper" row are not matched predictions
    assert "predictions matched (prediction + qualitative rows on values the paper states): " \
        "1 of 2" in text
    short = format_table(t, SHORT_COLUMNS)
    assert "verdict" in short and "consistent" in short


@pytest.mark.parametrize("row", [
    {"paper": 2.0, "rtol": 0.3, "kind": "prediction"},
    {"paper": 2.0, "atol": 0.6, "kind": "qualitative"},
    {"paper": 2.0, "rtol": 0.3, "kind": "prediction", "note": "no reason given"},
])
def test_widened_prediction_rejected(row, tmp_path):
    with pytest.raises(PaperRowError, match=r"case 'one', column 'y' .*> 0.25"):
        _table(_study(row), tmp_path)


def test_wide_row_allowed_with_reason_or_other_kind(tmp_path):
    t = _table(_study(
        {"paper": 2.0, "rtol": 0.3, "kind": "prediction",
         "note": "reason: read off fig. 3 to +-30 % (axis 0-10 m, 2 px per 0.1 m)"},
        {"paper": 1.0, "rtol": 2.0, "kind": "calibrated", "note": "fitted: a"},
        {"paper": 0.0, "atol": 5.0, "kind": "qualitative"},  # zero: no relative rule
    ), tmp_path)
    assert list(t["verdict"]) == ["match", "calibrated", "match"]


def test_paper_table_merges_newest_wins(tmp_path):
    row = {"study": "s", "case": "c", "column": "y", "paper": 1.0, "ours": 1.0}
    save_paper_table(pd.DataFrame([row]), tmp_path)
    save_paper_table(pd.DataFrame([{**row, "ours": 2.0}, {**row, "case": "d"}]), tmp_path)
    t = pd.read_parquet(tmp_path / "paper_table.parquet")
    assert len(t) == 2 and t.set_index("case").loc["c", "ours"] == "2.0"
    assert set(t["verdict"]) == {"unclassified"}  # rows without a kind (older tables)


@pytest.mark.parametrize("value, unit, text", [
    (23000000.66079004, "Pa", "23 MPa"),
    ("23000000.66079004", "Pa", "23 MPa"),  # as the parquet table stores it
    (51330.0, "N", "51.33 kN"),
    (0.0018221, "N", "1.822 mN"),
    (9.3e-05, "m", "93 µm"),
    (0.7392, "m", "0.7392 m"),
    (0.0014000083, "m^3/s", "0.0014 m^3/s"),
    (999960.0, "Pa", "1 MPa"),
    (0.0, "Pa", "0 Pa"),
    (3.002, "deg", "3.002 deg"),
    (0.1816, "1", "0.1816"),
    ("True", "", "True"),
    ("infeasible", "", "infeasible"),
    (None, "m", "-"),
    (float("nan"), "m", "-"),
])
def test_format_quantity(value, unit, text):
    assert format_quantity(value, unit) == text


def _run_demo(out):
    cases = expand(Study("s", "demo", cases=[{"label": "one", "x": 1.0}],
                         grid={"x": [0.5, 1.5, 2.0], "a": [1.0, 2.0]}))
    execute(cases, ExecOptions(results_root=out / "results", recordings_root=out / "recordings",
                               progress=False, backend="sequential"))


def test_pages_with_every_figure_kind(tmp_path):
    out = tmp_path / "outputs"
    _run_demo(out)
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
         "where": {"a": 99.0}, "experiment": "demo_exp"},
        {"name": "onepoint", "kind": "lines", "task": "demo", "x": "x", "y": "y",
         "hue": "x", "experiment": "demo_sweep"},
        {"name": "flat", "kind": "heatmap", "task": "demo", "x": "x", "y": "a", "value": "y",
         "where": {"a": 1.0}, "experiment": "demo_sweep"},
        {"name": "norec", "kind": "series", "task": "demo", "labels": ["nope"],
         "series": ["out/y"]},
        {"name": "other", "kind": "lines", "task": "nothing_stored", "x": "x", "y": "y",
         "experiment": "other_exp"},
    ]
    table = pd.DataFrame([{"study": "s", "case": "one", "column": "y", "unit": "Pa",
                           "paper": "2000000.0", "ours": "2000000.66079", "diff": 0.66079,
                           "rel_diff": 3.3e-7, "tolerance": "rtol 0.1", "kind": "calibrated",
                           "verdict": "calibrated", "within": None,
                           "source": "`fig. 2`", "note": "fitted: a"}])
    build_pages({"demo": {"title": "Demo", "studies": ["s"], "figures": figs,
                          "intro": "Run `python -m pipeline experiment=demo_exp` first."}},
                out / "results", out / "recordings", out / "report", table,
                output_dir=out)
    page = (out / "report" / "demo" / "index.md").read_text()
    html = (out / "report" / "demo" / "index.html").read_text()
    for n in "lbhstp":
        png = out / "report" / "demo" / f"{n}.png"
        assert png.exists() and png.stat().st_size > 5000
        assert f"({n}.png)" in page and f"src='{n}.png'" in html
    for n, exp in [("none", "demo_exp"), ("onepoint", "demo_sweep"), ("flat", "demo_sweep"),
                   ("norec", "paper"), ("other", "other_exp")]:
        assert not (out / "report" / "demo" / f"{n}.png").exists()
        for text in (page, html):  # the note is in both, with the command producing it
            assert f"No results yet for figure {n}:" in text
        cmd = "python -m pipeline" + ("" if exp == "paper" else f" experiment={exp}")
        assert f"<code>{cmd} output_dir={out}</code>" in html
    assert "fewer than two points on every line" in html
    assert "does not span two values on both axes" in html
    assert "no results of task nothing_stored are stored" in html
    assert "Paper vs ours" in page and "Paper vs ours" in html
    # numbers to 4 significant digits with units; no raw floats, no literal backticks
    full = (out / "report" / "paper_table.html").read_text()
    assert "2 MPa" in html and "+3.3e-05 %" in html and "0.6608 Pa" in full
    assert "2000000.66079" not in html + full
    assert "`" not in html and "<code>python -m pipeline experiment=demo_exp</code>" in html
    index = (out / "report" / "index.html").read_text()
    assert "href='demo/index.html'" in index and "6 of 11 figures drawn" in index
    assert "by kind: calibrated 1" in index and "href='paper_table.html'" in index
    assert "- [Demo](demo/index.md)" in (out / "report" / "index.md").read_text()


def test_draw_figure_none_when_selection_empty(tmp_path):
    out = tmp_path / "outputs"
    _run_demo(out)
    spec = {"name": "x", "kind": "lines", "task": "demo", "x": "x", "y": "y",
            "where": {"a": 99.0}}
    assert draw_figure(spec, out / "results", out / "recordings", tmp_path / "x.png") is None
    assert not (tmp_path / "x.png").exists()


def test_every_figure_names_an_experiment_that_runs_its_study():
    pages = yaml.safe_load((conf_dir() / "report" / "pages.yaml").read_text())["pages"]
    for key, page in pages.items():
        for spec in page["figures"]:
            where = f"{key}/{spec['name']}"
            assert spec.get("kind", "lines") in FIGURE_KINDS, where
            exp = conf_dir() / "experiment" / f"{spec['experiment']}.yaml"
            assert exp.exists(), where
            studies = {d.split(":")[-1].strip() for d in exp.read_text().splitlines()
                       if d.strip().startswith("- /study@")}
            if "study" in spec:
                assert spec["study"] in studies, where
            if spec.get("labels"):  # the labelled cases are in a study of that experiment
                labels = set()
                for st in studies:
                    cfg = yaml.safe_load((conf_dir() / "study" / f"{st}.yaml").read_text())
                    labels |= {c.get("label") for c in cfg.get("cases") or []}
                assert set(spec["labels"]) <= labels, where


def test_report_cli_accepts_output_dir_override(tmp_path):
    out = tmp_path / "run"
    _run_demo(out)
    pages = tmp_path / "pages.yaml"
    pages.write_text(yaml.safe_dump({"pages": {"demo": {"title": "Demo", "figures": [
        {"name": "l", "kind": "lines", "task": "demo", "x": "x", "y": "y", "hue": "a"},
        {"name": "gone", "kind": "lines", "task": "nothing", "x": "x", "y": "y",
         "experiment": "other"}]}}}))
    for args in ([f"output_dir={out}", f"pages={pages}"],
                 ["--output-dir", str(out), "--pages", str(pages)]):
        r = subprocess.run([sys.executable, "-m", "pipeline", "report", *args], cwd=ROOT,
                           capture_output=True, text=True, timeout=120)
        assert r.returncode == 0, r.stderr
        assert (out / "report" / "index.html").exists()
        assert (out / "report" / "demo" / "l.png").exists()
        assert f"python -m pipeline experiment=other output_dir={out}" in \
            (out / "report" / "demo" / "index.html").read_text()
    r = subprocess.run([sys.executable, "-m", "pipeline", "report", "outdir=x"], cwd=ROOT,
                       capture_output=True, text=True, timeout=60)
    assert r.returncode != 0 and "unknown argument 'outdir'" in r.stderr


def test_study_case_ids_compose_the_study_file_without_the_app():
    from pipeline.figures import study_case_ids
    from tests.conftest import DEMO_CONF

    study = Study("demo_paper", "demo", params={"a": 3.0},
                  cases=[{"label": "x1", "x": 1.0}, {"label": "x2", "x": 2.0},
                         {"label": "boom", "mode": "raise"}],
                  grid={"x": {"start": -1.0, "stop": 1.0, "num": 5}})
    ids = study_case_ids("demo_paper", (str(DEMO_CONF),))
    assert ids == {c.case_id for c in expand(study)} and len(ids) == 7
    r = subprocess.run([sys.executable, "-c", "import sys, pipeline.report; "
                        "print('pipeline.app' in sys.modules)"], cwd=ROOT,
                       capture_output=True, text=True, timeout=60)
    assert r.stdout.strip() == "False", r.stderr  # no import cycle with the app
