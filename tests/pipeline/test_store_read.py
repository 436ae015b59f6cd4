"""load_results reads only the columns and rows asked for, with the latest-row semantics."""

from __future__ import annotations

import pyarrow.compute as pc
import pytest

from pipeline.execute import ExecOptions, execute
from pipeline.store import load_results
from pipeline.sweep import Study, expand


def _run(root, modes, force=False):
    study = Study("s", "demo", grid={"x": [1.0, 2.0, 3.0], "mode": modes})
    execute(expand(study), ExecOptions(results_root=root / "results", record=False,
                                       recordings_root=root / "rec", progress=False,
                                       backend="sequential", force=force))
    return root / "results"


def test_columns_and_filters_select_what_a_full_read_selects(tmp_path):
    res = _run(tmp_path, ["ok", "raise"])
    full = load_results("demo", res)
    some = load_results("demo", res, columns=["case_id", "y"])
    assert list(some.columns) == ["case_id", "y"]
    assert sorted(some.case_id) == sorted(full.case_id)
    ok = load_results("demo", res, columns=["x", "y"], filters=[("status", "==", "ok")])
    want = full[full.status == "ok"].sort_values("x")
    assert list(ok.sort_values("x")["y"]) == list(want["y"])
    expr = load_results("demo", res, filters=pc.field("x") > 1.5)
    assert sorted(expr.x) == sorted(full.x[full.x > 1.5])
    assert load_results("demo", res, columns=["y"]).attrs["units"]["y"] == "m"
    with pytest.raises(KeyError, match="nope"):
        load_results("demo", res, columns=["nope"])


def test_filter_never_returns_an_older_row_in_place_of_the_latest(tmp_path):
    res = _run(tmp_path, ["ok"])
    first = load_results("demo", res)
    res = _run(tmp_path, ["ok"], force=True)  # same cases again: newer rows
    latest = load_results("demo", res, filters=[("status", "==", "ok")])
    assert len(latest) == len(first) == 3
    assert (latest.set_index("case_id").started_at
            > first.set_index("case_id").started_at).all()
    assert len(load_results("demo", res, latest=False, filters=[("status", "==", "ok")])) == 6


def test_a_case_whose_latest_row_fails_the_filter_is_not_returned(tmp_path):
    import pandas as pd

    from pipeline.store import write_part

    res = _run(tmp_path, ["ok"])
    rows = load_results("demo", res)
    newer = rows.iloc[[0]].copy()
    newer["status"] = "failed"
    newer["started_at"] = newer["started_at"] + pd.Timedelta(seconds=5)
    write_part("demo", newer.to_dict("records"), rows.attrs["units"], rows.attrs["roles"],
               {}, root=res)
    ok = load_results("demo", res, filters=[("status", "==", "ok")])
    assert rows.case_id.iloc[0] not in set(ok.case_id) and len(ok) == 2
    assert len(load_results("demo", res)) == 3  # the case is still there, as failed


def test_a_results_folder_that_does_not_exist_is_an_error_not_an_empty_frame(tmp_path):
    """A mistyped root (or the task and the folder swapped) must not read as "no rows"; a
    task with nothing stored in a real results folder does give an empty frame."""
    from pipeline.store import load_series, load_table

    res = _run(tmp_path, ["ok"])
    assert len(load_results("demo", res)) == 3
    assert len(load_results("other_task", res)) == 0  # real folder, nothing stored
    wrong = tmp_path / "reslts"
    for call in (lambda: load_results("demo", wrong), lambda: load_series("demo", root=wrong),
                 lambda: load_table("demo", "front", wrong),
                 lambda: load_results(str(res), "demo")):  # swapped
        with pytest.raises(FileNotFoundError, match="no such results folder"):
            call()
