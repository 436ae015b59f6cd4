"""compact: many small parts become few large ones; no reader sees a row twice or missing,
and a compaction stopped at any step loses nothing and is finished by the next one."""

import shutil
from dataclasses import replace

import pandas as pd
import pytest

from pipeline import compact as cp
from pipeline import store
from pipeline.execute import ExecOptions, execute
from pipeline.sweep import Study, expand


class Crash(BaseException):
    """Stands for the process dying at this point (not caught by the code under test)."""


def _opts(out, **kw):
    return ExecOptions(results_root=out / "results", recordings_root=out / "rec",
                       progress=False, backend="sequential", record=False, flush_every=1,
                       **kw)


def _sweep(out, **kw):
    cases = expand(Study("s", "demo", cases=[{"label": "boom", "mode": "raise"}],
                         grid={"x": [0.5, 1.0, 1.5, 2.0, 2.5, 3.0], "n": [4, 6]}))
    execute(cases, _opts(out, **kw))
    return cases


def _dirs(out):
    return cp.datasets(out / "results", "demo")


def _snapshot(out):
    """What every reader sees, in a canonical order."""
    root = out / "results"
    key = ["case_id", "started_at"]
    res = store.load_results("demo", root, latest=False).sort_values(key)
    plain = {d: pd.read_parquet(d) for d in _dirs(out)}  # any Parquet reader of the folder
    return {
        "all": res.drop(columns=["worker_pid"]).reset_index(drop=True),
        "latest": store.load_results("demo", root).sort_values("case_id")
        .reset_index(drop=True),
        "status": store.stored_status("demo", root, "1"),
        "series": store.load_series("demo", root=root).sort_values(
            ["case_id", "series", "component", "timeline_value"]).reset_index(drop=True),
        "table": store.load_table("demo", "front", root).reset_index(drop=True),
        "plain": {str(d.relative_to(out)): len(t) for d, t in plain.items()},
        "plain_ids": {str(d.relative_to(out)): sorted(zip(t["case_id"], t["started_at"],
                                                                  strict=True))
                      for d, t in plain.items()},
    }


def _same(a, b):
    for k in ("all", "latest", "series", "table"):
        pd.testing.assert_frame_equal(a[k], b[k], check_like=False)
    assert a["status"] == b["status"]
    assert a["plain"] == b["plain"] and a["plain_ids"] == b["plain_ids"]


def _n_parts(out):
    return {str(d.relative_to(out)): len(store._parts_in(d)) for d in _dirs(out)}


def test_compact_merges_parts_and_every_reader_sees_the_same_rows(out):
    cases = _sweep(out)
    execute(cases, replace(_opts(out), force=True))  # every case twice: reruns are kept
    before, parts = _snapshot(out), _n_parts(out)
    assert set(parts) == {"results/demo/v1", "series/demo/v1", "tables/demo/front/v1"}
    assert min(parts.values()) > 10
    done = cp.compact(out / "results", "demo")
    assert all(c.exchanged for c in done)
    assert _n_parts(out) == dict.fromkeys(parts, 1)
    assert len(before["all"]) == 2 * 13
    _same(before, _snapshot(out))
    # the merged part names its sources and sorts where its first source was
    d = out / "results" / "demo" / "v1"
    (merged,) = store._parts_in(d)
    assert len(store.read_metadata("demo", out / "results")[0]["compacted_from"]) == \
        parts["results/demo/v1"]
    assert not list(d.parent.glob(".v1.compact-*"))  # nothing left behind
    # resume still skips every stored case, and new parts go beside the merged one
    s = execute(cases, _opts(out))
    assert s.n_run == 0 and s.skipped == 13
    _sweep(out, force=True)
    assert len(store.load_results("demo", out / "results", latest=False)) == 3 * 13
    assert cp.compact(out / "results", "demo")[0].parts_after == 1


def test_compact_cli(out, capsys):
    _sweep(out)
    assert cp.main(["--task", "demo", "--output-dir", str(out)]) == 0
    text = capsys.readouterr().out
    assert "results/demo/v1: " in text and "-> 1 part(s)" in text
    assert cp.main(["--task", "nope", "--output-dir", str(out)]) == 2
    assert "no stored datasets of task 'nope'" in capsys.readouterr().err
    assert cp.main(["--output-dir", str(out), "--target-mb", "0"]) == 2
    from pipeline.__main__ import SUBCOMMANDS

    assert SUBCOMMANDS["compact"] == ("pipeline.compact", "main")


def test_target_size_keeps_runs_in_order(out):
    _sweep(out)
    d = out / "results" / "demo" / "v1"
    parts = store._parts_in(d)
    size = parts[0].stat().st_size
    groups = cp._groups(parts, int(size * 3.5))
    assert groups and all(2 <= len(g) <= 3 for g in groups)
    flat = [p for g in groups for p in g]
    assert flat == sorted(flat) and set(flat) <= set(parts)
    before = _snapshot(out)
    cp.compact_dataset(d, int(size * 3.5))
    assert 1 < len(store._parts_in(d)) < len(parts)
    _same(before, _snapshot(out))


def test_crash_before_the_exchange_changes_nothing_and_is_cleaned_up(out, monkeypatch):
    _sweep(out)
    before, parts = _snapshot(out), _n_parts(out)

    def crash(a, b):
        raise Crash

    monkeypatch.setattr(cp, "exchange", crash)
    with pytest.raises(Crash):
        cp.compact(out / "results", "demo")
    d = out / "results" / "demo" / "v1"
    assert list(d.parent.glob(".v1.compact-*"))  # the unfinished build, hidden
    assert _n_parts(out) == parts
    _same(before, _snapshot(out))
    monkeypatch.undo()
    cp.compact(out / "results", "demo")
    assert not list(d.parent.glob(".v1.compact-*"))
    _same(before, _snapshot(out))


def test_crash_after_the_exchange_keeps_a_part_written_meanwhile(out, monkeypatch):
    cases = _sweep(out)
    d = out / "results" / "demo" / "v1"
    first = _snapshot(out)
    real = shutil.rmtree
    calls = []

    def crash(path, *a, **kw):
        calls.append(path)
        raise Crash

    monkeypatch.setattr(cp.shutil, "rmtree", crash)
    with pytest.raises(Crash):
        cp.compact_dataset(d)
    monkeypatch.setattr(cp.shutil, "rmtree", real)
    assert len(store._parts_in(d)) == 1  # exchanged: the dataset is complete
    _same(first, _snapshot(out))
    (left,) = [p for p in d.parent.glob(".v1.compact-*") if p.is_dir()]
    # a writer that put a part into the old folder (no lock on this file system)
    new = _sweep(out / "other", force=True)
    part = store._parts_in(out / "other" / "results" / "demo" / "v1")[0]
    shutil.copy(part, left / part.name)
    n = len(store.load_results("demo", out / "results", latest=False))
    cp.compact_dataset(d)  # recovers first: the straggler moves in, the old folder goes
    assert not list(d.parent.glob(".v1.compact-*"))
    got = store.load_results("demo", out / "results", latest=False)
    assert len(got) == n + len(pd.read_parquet(part)) and len(new) == len(cases)


def test_fallback_without_exchange_and_a_crash_between_rename_and_removal(out, monkeypatch):
    _sweep(out)
    d = out / "results" / "demo" / "v1"
    before, n = _snapshot(out), len(store._parts_in(d))

    def unsupported(a, b):
        raise OSError(22, "Invalid argument")

    real_unlink = type(d).unlink

    def crash_on_source(self, *a, **kw):
        if self.parent == d:
            raise Crash
        return real_unlink(self, *a, **kw)

    monkeypatch.setattr(cp, "exchange", unsupported)
    monkeypatch.setattr(type(d), "unlink", crash_on_source)
    with pytest.raises(Crash):
        cp.compact_dataset(d)
    monkeypatch.setattr(type(d), "unlink", real_unlink)
    # merged part and all its sources side by side: mechsweep's readers still exact
    assert len(store._parts_in(d)) == n + 1 > 2
    got = store.load_results("demo", out / "results", latest=False).sort_values(
        ["case_id", "started_at"]).drop(columns=["worker_pid"]).reset_index(drop=True)
    pd.testing.assert_frame_equal(got, before["all"])
    assert store.stored_status("demo", out / "results", "1") == before["status"]
    c = cp.compact_dataset(d)  # recovery removes the sources the merged part holds
    assert len(store._parts_in(d)) == 1 and c.parts_before == 1
    _same(before, _snapshot(out))
    monkeypatch.undo()


def test_reader_that_listed_before_a_compaction_reads_again(out, monkeypatch):
    _sweep(out)
    before = _snapshot(out)
    real = store._open
    state = {"done": False}

    def open_after_compaction(path, *a, **kw):
        if not state["done"]:  # the listing is made; now a compaction commits
            state["done"] = True
            cp.compact(out / "results", "demo")
        return real(path, *a, **kw)

    monkeypatch.setattr(store, "_open", open_after_compaction)
    got = store.load_results("demo", out / "results", latest=False).sort_values(
        ["case_id", "started_at"]).drop(columns=["worker_pid"]).reset_index(drop=True)
    assert state["done"]
    pd.testing.assert_frame_equal(got, before["all"])


# ---------------------------------------------------------------- at the end of a run

def test_a_run_compacts_the_datasets_it_filled_with_small_parts(out, monkeypatch):
    cases = _sweep(out, compact_min_parts=None)
    assert _n_parts(out)["results/demo/v1"] == 13  # never: nothing merged
    seen = {}
    real = cp.compact_dataset

    def spy(d, *a, **kw):  # what every reader saw just before the first compaction
        seen.setdefault("before", _snapshot(out))
        seen.setdefault("parts", _n_parts(out))
        return real(d, *a, **kw)

    monkeypatch.setattr(cp, "compact_dataset", spy)
    s = execute(cases, replace(_opts(out), force=True, compact_min_parts=20))
    parts = seen["parts"]
    due = {k for k, n in parts.items() if n >= 20}
    assert "results/demo/v1" in due
    assert {str(c.dataset.relative_to(out)) for c in s.compacted} == due
    assert all(c.parts_before == parts[str(c.dataset.relative_to(out))] and c.parts_after == 1
               for c in s.compacted)
    assert _n_parts(out) == {k: 1 if k in due else n for k, n in parts.items()}
    _same(seen["before"], _snapshot(out))  # every reader sees the same rows, once each
    assert not list(out.rglob(".v1.compact-*")) and not s.compact_notes
    assert s.compact_s > 0


def test_run_end_compaction_leaves_a_dataset_another_process_is_compacting(out):
    import fcntl
    import os

    cases = _sweep(out, compact_min_parts=None)
    d = out / "results" / "demo" / "v1"
    fd = os.open(cp.compaction_lock_path(d), os.O_RDWR | os.O_CREAT)
    fcntl.flock(fd, fcntl.LOCK_EX)  # as another compaction holds it
    try:
        s = execute(cases, replace(_opts(out), force=True, compact_min_parts=20))
    finally:
        os.close(fd)
    assert len(store._parts_in(d)) == 26
    assert d not in {c.dataset for c in s.compacted}
    assert s.compact_notes == [f"{d}: another process is compacting it"]
    assert len(store._parts_in(out / "series" / "demo" / "v1")) == 1  # the others were
    assert len(store.load_results("demo", out / "results", latest=False)) == 26


def test_a_running_compaction_is_never_recovered_as_an_interrupted_one(out, monkeypatch):
    """While one compaction merges, another (say, at the end of a run) neither removes its
    working folder nor merges the same parts; one that waits finds nothing left to do."""
    import threading

    _sweep(out)
    d = out / "results" / "demo" / "v1"
    before = _snapshot(out)
    inside, go = threading.Event(), threading.Event()
    real = cp._merge

    def slow(group, dest):
        inside.set()
        assert go.wait(30)
        return real(group, dest)

    monkeypatch.setattr(cp, "_merge", slow)
    first = threading.Thread(target=cp.compact_dataset, args=(d,))
    first.start()
    assert inside.wait(30)
    with pytest.raises(cp.BusyError, match="another process is compacting it"):
        cp.compact_dataset(d, wait=False)
    assert list(d.parent.glob(".v1.compact-*"))  # its working folder is still there
    waited: list = []
    second = threading.Thread(target=lambda: waited.append(cp.compact_dataset(d)))
    second.start()
    go.set()
    first.join(30)
    second.join(30)
    assert waited[0].parts_before == 1 == waited[0].parts_after
    assert len(store._parts_in(d)) == 1
    _same(before, _snapshot(out))


def test_a_merge_streams_its_sources_in_row_groups(out, monkeypatch):
    """With MERGE_ROWS = 4 the 13 one-row parts become one part of row groups of 4, 4, 4
    and 1 rows (memory: one row group), and every reader sees what it saw before."""
    import pyarrow.parquet as pq

    monkeypatch.setattr(cp, "MERGE_ROWS", 4)
    _sweep(out)
    before = _snapshot(out)
    cp.compact(out / "results", "demo")
    (merged,) = store._parts_in(out / "results" / "demo" / "v1")
    md = pq.read_metadata(merged)
    assert [md.row_group(i).num_rows for i in range(md.num_row_groups)] == [4, 4, 4, 1]
    _same(before, _snapshot(out))


def test_a_merge_unifies_the_sources_schemas(tmp_path, monkeypatch):
    """Sources with different columns: the merged part has all of them, in order, null
    where a source had none (the old parts' rows unchanged), in one or several row groups."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    a = pa.table({"case_id": ["a1", "a2"], "x": [1.0, 2.0], "note": ["p", "q"]})
    b = pa.table({"case_id": ["b1"], "x": [3.0], "y": pa.array([7], pa.int64())})
    pq.write_table(a, tmp_path / "part-1.parquet")
    pq.write_table(b, tmp_path / "part-2.parquet")
    for rows in (131072, 1):
        monkeypatch.setattr(cp, "MERGE_ROWS", rows)
        dest = tmp_path / f"merged-{rows}.parquet"
        assert cp._merge([tmp_path / "part-1.parquet", tmp_path / "part-2.parquet"], dest) == 3
        got = pq.read_table(dest)
        assert got.column_names == ["case_id", "x", "note", "y"]
        assert got.to_pydict() == {"case_id": ["a1", "a2", "b1"], "x": [1.0, 2.0, 3.0],
                                   "note": ["p", "q", None], "y": [None, None, 7]}
        assert pq.read_metadata(dest).num_row_groups == (1 if rows > 3 else 2)
        assert store._meta(got.schema)["compacted_from"] == ["part-1.parquet", "part-2.parquet"]


def test_a_run_leaves_parts_that_cost_more_to_read_than_to_open(out, monkeypatch):
    """Only parts under AUTO_SMALL_BYTES count towards compact_min_parts: with the limit
    below every part's size, 13 parts stay 13 however low compact_min_parts is."""
    cases = _sweep(out, compact_min_parts=None)
    first = _n_parts(out)
    sizes = [p.stat().st_size for d in _dirs(out) for p in store._parts_in(d)]
    monkeypatch.setattr(cp, "AUTO_SMALL_BYTES", min(sizes))
    s = execute(cases, replace(_opts(out), force=True, compact_min_parts=2))
    assert not s.compacted and not s.compact_notes
    assert _n_parts(out) == {k: 2 * n for k, n in first.items()}
    monkeypatch.setattr(cp, "AUTO_SMALL_BYTES", max(sizes) + 1)
    s = execute(cases, replace(_opts(out), force=True, compact_min_parts=2))
    assert _n_parts(out)["results/demo/v1"] == 1


def test_ctrl_c_during_the_end_of_run_compaction_stops_it_and_loses_nothing(out, monkeypatch):
    cases = _sweep(out, compact_min_parts=None)
    real = cp._merge
    calls = []

    def interrupted(group, dest):  # Ctrl-C in the middle of the first merge
        calls.append(dest)
        raise KeyboardInterrupt

    monkeypatch.setattr(cp, "_merge", interrupted)
    s = execute(cases, replace(_opts(out), force=True, compact_min_parts=20))
    assert len(calls) == 1 and not s.compacted and not s.interrupted
    assert len(s.compact_notes) == 1 and "compaction interrupted (no row lost" in s.compact_notes[0]
    assert len(store.load_results("demo", out / "results", latest=False)) == 26
    monkeypatch.setattr(cp, "_merge", real)
    before = _snapshot(out)
    assert all(c.parts_after == 1 for c in cp.compact(out / "results", "demo"))
    assert not list(out.rglob(".v1.compact-*"))  # the stopped one's folder recovered
    _same(before, _snapshot(out))
