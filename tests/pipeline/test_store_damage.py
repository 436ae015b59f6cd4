"""A store that survives damage: quarantined parts, write errors, retry, resume by status,
two writers into one folder."""

import errno
import hashlib
import os
import shutil
import subprocess
import sys
import threading
from pathlib import Path

import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq
import pytest

from pipeline import store
from pipeline.execute import ExecOptions, execute
from pipeline.regress import Tolerances, regress
from pipeline.store import StoreError, dataset_dir, load_results
from pipeline.sweep import Study, expand


def _opts(out, **kw):
    kw.setdefault("backend", "sequential")
    kw.setdefault("record", False)
    return ExecOptions(results_root=out / "results", recordings_root=out / "recordings",
                       progress=False, **kw)


def _cases(n=6):
    return expand(Study("s", "demo", cases=[{"label": "boom", "mode": "raise"},
                                            {"label": "slow", "mode": "not_converged"}],
                        grid={"x": [0.25 * (i + 1) for i in range(n)]}))


def _digest(root: Path) -> dict[str, str]:
    return {str(p.relative_to(root)): hashlib.sha256(p.read_bytes()).hexdigest()
            for p in sorted(root.rglob("*.parquet"))}


def _v1(out):
    return dataset_dir("demo", "1", out / "results")


@pytest.mark.parametrize("whole_below", [store.SMALL_PART_BYTES, 0])
def test_truncated_part_is_quarantined_and_its_cases_recomputed(out, tmp_path, whole_below,
                                                                monkeypatch):
    """Both ways a part is opened (read whole into memory when small, else from the path)."""
    monkeypatch.setattr(store, "SMALL_PART_BYTES", whole_below)
    cases = _cases()
    execute(cases[:3], _opts(out, flush_every=1))
    execute(cases[3:], _opts(out))
    parts = sorted(_v1(out).glob("part-*.parquet"))
    bad = parts[0]
    lost = set(pq.read_table(bad, columns=["case_id"]).column(0).to_pylist())
    bad.write_bytes(bad.read_bytes()[: bad.stat().st_size // 2])
    with pytest.warns(RuntimeWarning, match=f"unreadable part file .*{bad.name}.*quarantine"):
        df = load_results("demo", out / "results")
    assert lost and not lost & set(df.case_id) and len(df) == len(cases) - len(lost)
    moved = out / "results" / "demo" / "_quarantine" / "v1" / bad.name
    assert moved.exists() and not bad.exists()
    import pandas as pd  # plain readers no longer see the damaged file

    assert len(pd.read_parquet(_v1(out))) == len(df)
    s = execute(cases, _opts(out))  # resume recomputes exactly the lost cases
    assert s.n_run == len(lost) and s.skipped == len(cases) - len(lost)
    assert len(load_results("demo", out / "results")) == len(cases)
    # regress never crashes on a damaged part either
    base = tmp_path / "base"
    regress(out / "results", base, Tolerances(), bless=True, calib=1.0)
    victim = sorted(_v1(out).glob("part-*.parquet"))[-1]
    victim.write_bytes(b"PAR1 not really")
    with pytest.warns(RuntimeWarning, match="quarantine"):
        table, _ = regress(out / "results", base, Tolerances(), calib=1.0)
    assert set(table.kind) <= {"missing case"} and len(table)


def test_foreign_part_is_quarantined(out):
    cases = _cases(2)
    execute(cases, _opts(out))
    foreign = _v1(out) / "part-foreign.parquet"
    pq.write_table(pa.table({"a": [1, 2]}), foreign)
    with pytest.warns(RuntimeWarning, match="not a mechsweep part"):
        assert len(load_results("demo", out / "results")) == len(cases)
    assert not foreign.exists()
    assert (out / "results" / "demo" / "_quarantine" / "v1" / "part-foreign.parquet").exists()
    assert execute(cases, _opts(out)).n_run == 0


class _FullDisk:
    """The store's Parquet file write, succeeding ``ok`` times, then failing like a full
    disk."""

    def __init__(self, ok: int):
        self.ok, self.calls = ok, 0
        self.real = store._write_file

    def __call__(self, table, where, **kw):
        self.calls += 1
        if self.calls > self.ok:
            where.write(b"PAR1" + b"\0" * 64)  # half a file, then the error
            raise OSError(errno.ENOSPC, "No space left on device")
        return self.real(table, where, **kw)


@pytest.mark.parametrize("ok_writes", [0, 4])
def test_full_disk_stops_the_run_keeping_what_was_written(out, monkeypatch, ok_writes):
    cases = _cases()
    execute(cases[:2], _opts(out))
    before = _digest(out)
    full = _FullDisk(ok_writes)
    monkeypatch.setattr(store, "_write_file", full)
    monkeypatch.setattr("pipeline.execute.time.sleep", lambda s: None)
    with pytest.raises(StoreError, match="No space left on device") as err:
        execute(cases, _opts(out, flush_every=1))
    assert "could not store results" in str(err.value)
    monkeypatch.setattr(store, "_write_file", full.real)
    after = _digest(out)
    assert {k: after[k] for k in before} == before  # nothing already stored touched
    assert not list(out.rglob("*.tmp"))  # no half-written leftovers
    df = load_results("demo", out / "results")
    # each flush writes series, then table, then rows: the rows that made it are whole
    assert len(df) == 2 + (1 if ok_writes == 4 else 0)
    for cid in df.case_id:
        assert len(store.load_series("demo", cid, out / "results")) or cid in {
            c.case_id for c in cases if c.label == "boom"}


@pytest.mark.parametrize("ok_writes", [0, 1, 3, 6])
def test_full_disk_in_a_vectorised_run_stores_only_whole_cases(out, tmp_path, monkeypatch,
                                                              ok_writes):
    from pipeline import execute as ex

    cases = expand(Study("s", "demo", grid={"x": [0.25 * (i + 1) for i in range(8)],
                                            "n": [3, 7]}))
    ref = tmp_path / "ref"
    execute(cases, _opts(ref, mode="vectorized"))
    want = store.load_series("demo", root=ref / "results").drop(columns="started_at")
    monkeypatch.setattr(ex, "SERIES_ROWS", 60)  # several series parts per batch
    full = _FullDisk(ok_writes)
    monkeypatch.setattr(store, "_write_file", full)
    monkeypatch.setattr("pipeline.execute.time.sleep", lambda s: None)
    with pytest.raises(StoreError, match="No space left on device"):
        execute(cases, _opts(out, mode="vectorized", batch_cases=5, flush_every=1))
    monkeypatch.setattr(store, "_write_file", full.real)
    assert not list(out.rglob("*.tmp"))
    df = load_results("demo", out / "results")
    got = store.load_series("demo", root=out / "results")
    for cid in df.case_id:  # a stored row has all its series
        mine = got[got.case_id == cid].drop(columns="started_at").reset_index(drop=True)
        pd.testing.assert_frame_equal(mine, want[want.case_id == cid].reset_index(drop=True))
    s = execute(cases, _opts(out, mode="vectorized", batch_cases=5))  # space again
    assert s.n_run == len(cases) - len(df) and s.skipped == len(df)
    got = store.load_series("demo", root=out / "results").drop(columns="started_at")
    key = ["case_id", "series", "component", "timeline_value"]
    pd.testing.assert_frame_equal(got.sort_values(key).reset_index(drop=True),
                                  want.sort_values(key).reset_index(drop=True))


def _mount(*args: str) -> bool:
    try:
        return subprocess.run(["mount", *args], capture_output=True, timeout=20).returncode == 0
    except (OSError, subprocess.SubprocessError):
        return False


def test_small_tmpfs_full_disk(tmp_path):
    mnt = tmp_path / "small"
    mnt.mkdir()
    if os.geteuid() != 0 or not _mount("-t", "tmpfs", "-o", "size=256k", "tmpfs", str(mnt)):
        pytest.skip("needs root and tmpfs")
    try:
        cases = expand(Study("s", "demo", params={"n": 4000}, grid={"x": [0.5, 1.0, 1.5, 2.0,
                                                                          2.5, 3.0]}))
        with pytest.raises(StoreError, match="No space left on device"):
            execute(cases, _opts(mnt, flush_every=1))
        assert not list(mnt.rglob("*.tmp"))
        df = load_results("demo", mnt / "results")
        for cid in df.case_id:  # every stored row has its series
            assert len(store.load_series("demo", cid, mnt / "results")) == 6 * 4000
    finally:
        subprocess.run(["umount", str(mnt)], capture_output=True, timeout=20)


def test_unwritable_folder_stops_before_any_work(out, tmp_path, monkeypatch):
    ro = tmp_path / "ro"
    ro.mkdir()
    mounted = os.geteuid() == 0 and _mount("-t", "tmpfs", "-o", "ro,size=64k", "tmpfs", str(ro))
    if not mounted:  # root ignores file modes: without a read-only mount, inject the error
        def refuse(self, data):
            raise OSError(errno.EROFS, "Read-only file system")
        monkeypatch.setattr(Path, "write_bytes", refuse)
    try:
        with pytest.raises(StoreError, match=r"results folder .* is not writable: Read-only"):
            execute(_cases(2), ExecOptions(results_root=ro / "results" if not mounted else ro,
                                           recordings_root=out / "rec", progress=False,
                                           backend="sequential"))
        assert not (out / "rec").exists()  # no case ran (it would have written a recording)
    finally:
        if mounted:
            subprocess.run(["umount", str(ro)], capture_output=True, timeout=20)


def test_retry_recomputes_only_the_named_statuses(out, monkeypatch):
    cases = _cases()
    execute(cases, _opts(out))
    s = execute(cases, _opts(out))
    assert s.n_run == 0 and s.stored_counts == {"ok": 6, "failed": 1, "not_converged": 1}
    calls = []
    real = pq.ParquetFile.read
    monkeypatch.setattr(store.pq.ParquetFile, "read",
                        lambda self, columns=None, **kw: calls.append(columns) or real(
                            self, columns=columns, **kw))
    s = execute(cases, _opts(out, retry=("failed",)))
    assert s.n_run == 1 and s.counts["failed"] == 1
    assert s.stored_counts == {"ok": 6, "not_converged": 1}
    assert calls and all(c == ["case_id", "status", "started_at"] for c in calls)  # projection
    s = execute(cases, _opts(out, retry=("failed", "not_converged")))
    assert s.n_run == 2 and s.stored_counts == {"ok": 6}
    with pytest.raises(ValueError, match=r"retry: unknown status\(es\) \['faild'\]"):
        _opts(out, retry=("faild",)).checked()


def _write_many(root: Path, who: str, n: int) -> None:
    for i in range(n):
        store.write_part("demo", [{"case_id": f"{who}-{i}", "task": "demo", "task_version": "1",
                                   "status": "ok"}], {}, {}, {}, root)


def test_two_writers_with_the_same_pid_and_second_lose_nothing(tmp_path, monkeypatch):
    monkeypatch.setattr(store.os, "getpid", lambda: 1)
    monkeypatch.setattr(store.time, "strftime", lambda *a: "20260101T000000")
    root = tmp_path / "results"
    threads = [threading.Thread(target=_write_many, args=(root, w, 50)) for w in "ab"]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert len(list(_v1(tmp_path).glob("part-*.parquet"))) == 100
    assert len(load_results("demo", root, latest=False)) == 100


@pytest.mark.skipif(not shutil.which("unshare") or os.geteuid() != 0,
                    reason="needs unshare and root")
def test_two_writers_in_separate_pid_namespaces(tmp_path):
    root = tmp_path / "results"
    code = ("import os, sys; assert os.getpid() == 1; "
            "from tests.pipeline.test_store_damage import _write_many; "
            "from pathlib import Path; _write_many(Path(sys.argv[1]), sys.argv[2], 50)")
    procs = [subprocess.Popen(["unshare", "--pid", "--fork", sys.executable, "-c", code,
                               str(root), w], cwd=Path(__file__).parents[2])
             for w in "ab"]
    assert [p.wait(timeout=120) for p in procs] == [0, 0]
    assert len(load_results("demo", root, latest=False)) == 100
