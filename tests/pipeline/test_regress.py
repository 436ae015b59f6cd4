"""Regression comparison: injected changes caught, re-runs and reordering are not drifts."""

import pytest

from pipeline.execute import ExecOptions, execute
from pipeline.regress import Tolerances, main, regress
from pipeline.sweep import Study, expand


def _run(out, **params):
    cases = expand(Study("s", "demo", params=params,
                         cases=[{"label": "boom", "mode": "raise"}],
                         grid={"x": [0.5, 1.0, 1.5]}))
    execute(cases, ExecOptions(results_root=out, progress=False, record=False,
                               backend="sequential", force=True))
    return cases


def _rewrite(df, res, new):
    """Store edited task rows under ``new``, with the per-case tables of ``res`` unchanged."""
    import shutil

    from pipeline.store import write_part

    write_part("demo", df.to_dict("records"), df.attrs["units"], df.attrs["roles"], {}, new)
    shutil.copytree(res.parent / "tables", new.parent / "tables")


@pytest.fixture
def blessed(tmp_path):
    res, base = tmp_path / "res" / "results", tmp_path / "base"
    _run(res)
    table, _ = regress(res, base, Tolerances(), bless=True, calib=1.0)
    assert list(table.kind) == ["no baseline", "no baseline"]  # the task and its table
    assert list(table.task) == ["demo", "demo/front"]
    assert (base / "demo.front.parquet").exists()
    return res, base


def test_rerun_and_reorder_are_not_drifts(blessed, tmp_path):
    res, base = blessed
    _run(res)  # a second run appends rows: latest per case is compared
    table, _ = regress(res, base, Tolerances(), calib=1.0)
    assert table.empty
    other = tmp_path / "other" / "results"
    cases = _run(other)
    rev = tmp_path / "rev" / "results"
    execute(list(reversed(cases)), ExecOptions(results_root=rev, progress=False,
                                               record=False, backend="sequential"))
    assert regress(rev, base, Tolerances(), calib=1.0)[0].empty


def test_injected_parameter_change_caught_with_case_and_column(blessed, tmp_path):
    res, base = blessed
    # same case ids, different physics: a "code change" simulated by editing stored output
    import pandas as pd

    from pipeline.store import load_results

    df = load_results("demo", res)
    df.loc[df.label == "x=1", "y"] *= 1.001
    new = tmp_path / "new" / "results"
    _rewrite(df, res, new)
    table, _ = regress(new, base, Tolerances(), calib=1.0)
    assert len(table) == 1
    row = table.iloc[0]
    assert row.column == "y" and row.label == "x=1" and row.kind == "value"
    assert row.new == pytest.approx(row.baseline * 1.001)
    assert isinstance(df, pd.DataFrame)


def test_changed_param_gives_missing_and_extra_cases(blessed, tmp_path):
    _, base = blessed
    _run(tmp_path / "new" / "results", a=2.5)
    table, _ = regress(tmp_path / "new" / "results", base, Tolerances(), calib=1.0)
    kinds = set(table.kind)
    assert kinds == {"missing case", "extra case"}
    cases, entries = table[table.task == "demo"], table[table.task == "demo/front"]
    assert (cases.kind == "missing case").sum() == 4 and (cases.kind == "extra case").sum() == 4
    # three ok cases with three table rows each (the raising case has no table)
    assert (entries.kind == "missing case").sum() == 9 and (entries.kind == "extra case").sum() == 9


def test_tolerance_boundary(blessed, tmp_path):
    res, base = blessed
    from pipeline.store import load_results

    df = load_results("demo", res)
    y0 = float(df.loc[df.label == "x=1", "y"].iloc[0])
    df.loc[df.label == "x=1", "y"] = y0 + 0.01
    new = tmp_path / "new" / "results"
    _rewrite(df, res, new)
    at = Tolerances(tasks={"demo": {"columns": {"y": {"atol": 0.0100001}}}})
    below = Tolerances(tasks={"demo": {"columns": {"y": {"atol": 0.0099999}}}})
    rel = Tolerances(tasks={"demo": {"columns": {"y": {"rtol": 0.0100001 / y0}}}})
    assert regress(new, base, at, calib=1.0)[0].empty
    assert regress(new, base, rel, calib=1.0)[0].empty
    t = regress(new, base, below, calib=1.0)[0]
    assert list(t.column) == ["y"]


def test_status_compared_exactly_and_schema_change(blessed, tmp_path):
    res, base = blessed
    from pipeline.store import load_results

    df = load_results("demo", res)
    df.loc[df.label == "x=0.5", "status"] = "not_converged"
    df["z_new"] = 1.0
    df.attrs["roles"]["z_new"] = "output"
    new = tmp_path / "new" / "results"
    _rewrite(df, res, new)
    t = regress(new, base, Tolerances(), calib=1.0)[0]
    assert set(zip(t.kind, t.column, strict=True)) == {("value", "status"),
                                                       ("column added", "z_new")}


def test_cli_exit_codes_and_report(blessed, tmp_path):
    res, base = blessed
    rep = tmp_path / "rep"
    assert main(["--results", str(res), "--baselines", str(base), "--report", str(rep),
                 "--tolerances", str(tmp_path / "none.yaml")]) == 0
    _run(tmp_path / "new" / "results", a=2.5)
    assert main(["--results", str(tmp_path / "new" / "results"), "--baselines", str(base),
                 "--report", str(rep), "--tolerances", str(tmp_path / "none.yaml")]) == 1
    assert "missing case" in (rep / "drift.md").read_text()
    assert (rep / "drift.parquet").exists()
    assert main(["--results", str(tmp_path / "new" / "results"), "--baselines", str(base),
                 "--report", str(rep), "--bless", "--tolerances",
                 str(tmp_path / "none.yaml")]) == 0
    assert main(["--results", str(tmp_path / "new" / "results"), "--baselines", str(base),
                 "--report", str(rep), "--tolerances", str(tmp_path / "none.yaml")]) == 0


def test_equal_infinities_are_not_drifts(blessed, tmp_path):
    res, base = blessed
    from pipeline.store import load_results

    df = load_results("demo", res)
    df["y"] = float("inf")
    inf = tmp_path / "inf" / "results"
    _rewrite(df, res, inf)
    regress(inf, base, Tolerances(), bless=True, calib=1.0)
    assert regress(inf, base, Tolerances(), calib=1.0)[0].empty
    df["y"] = -float("inf")
    neg = tmp_path / "neg" / "results"
    _rewrite(df, res, neg)
    assert set(regress(neg, base, Tolerances(), calib=1.0)[0].column) == {"y"}


def test_per_case_table_change_caught_with_entry_and_column(blessed, tmp_path):
    """A table entry (e.g. one Pareto design) drifting is caught as case#row and column."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    from pipeline.store import dataset_dir, load_table

    res, base = blessed
    assert regress(res, base, Tolerances(), calib=1.0)[0].empty
    df = load_table("demo", "front", res)
    row = df[(df.row == 2)].iloc[0]
    df.loc[(df.case_id == row.case_id) & (df.row == 2), "yk"] *= 1.01
    d = dataset_dir("demo", "1", res, "tables", "front")
    meta = pq.read_schema(next(d.glob("part-*.parquet"))).metadata  # a mechsweep part
    for p in d.glob("part-*.parquet"):
        p.unlink()
    t = pa.Table.from_pandas(df, preserve_index=False)
    t = t.replace_schema_metadata({**t.schema.metadata, b"mechsweep": meta[b"mechsweep"]})
    pq.write_table(t, d / "part-x.parquet")
    table, _ = regress(res, base, Tolerances(), calib=1.0)
    assert len(table) == 1
    hit = table.iloc[0]
    assert hit.task == "demo/front" and hit.column == "yk" and hit.kind == "value"
    assert hit.case_id == f"{row.case_id}#2"
    assert hit.new == pytest.approx(hit.baseline * 1.01)
    for p in d.glob("part-*.parquet"):  # the table gone from the results is a drift too
        p.unlink()
    kinds = regress(res, base, Tolerances(), calib=1.0)[0].kind.tolist()
    assert kinds == ["table missing from results"]


def test_missing_baselines_folder_is_a_one_line_error(tmp_path, capsys):
    """An installed package has no tests/baselines: say so instead of 'no baseline' drifts."""
    from pipeline import nightly

    missing = tmp_path / "nowhere"
    assert main(["--results", str(tmp_path), "--baselines", str(missing)]) == 2
    assert nightly.main(["--baselines", str(missing)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 2 and all("--baselines DIR" in line and str(missing) in line
                                 for line in err)
