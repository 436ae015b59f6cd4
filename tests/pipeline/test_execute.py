"""Execution: failures recorded, resume/force, parallel == sequential, vectorised == per case."""

from dataclasses import replace

import numpy as np
import pandas as pd
import pytest

from pipeline.execute import ExecOptions, execute
from pipeline.record import read_recording, recording_path
from pipeline.store import load_results, read_metadata, stored_case_ids
from pipeline.sweep import Study, expand
from tests.pipeline.demo_task import run


def _opts(out, **kw):
    return ExecOptions(results_root=out / "results", recordings_root=out / "recordings",
                       progress=False, **kw)


def _cases(**grid):
    return expand(Study("s", "demo", cases=[{"label": "boom", "mode": "raise"},
                                            {"label": "slow", "mode": "not_converged"}],
                        grid=grid or {"x": {"start": -2.0, "stop": 2.0, "num": 9}}))


def test_failure_is_recorded_and_sweep_goes_on(out):
    cases = _cases()
    s = execute(cases, _opts(out, backend="sequential"))
    assert s.counts["failed"] == 1 and s.counts["not_converged"] == 1 and s.counts["ok"] == 9
    df = load_results("demo", out / "results")
    assert len(df) == len(cases)
    boom = df[df.label == "boom"].iloc[0]
    assert boom.status == "failed" and "RuntimeError: demo failure on purpose" in boom.message
    assert pd.isna(boom.y)
    ok = df[df.status == "ok"]
    np.testing.assert_allclose(ok.y, ok.a * ok.x**2)


def test_resume_skips_and_force_recomputes(out):
    cases = _cases()
    execute(cases[:5], _opts(out, backend="sequential"))
    s = execute(cases, _opts(out, backend="sequential"))
    assert s.skipped == 5 and s.n_run == len(cases) - 5
    s = execute(cases, _opts(out, backend="sequential"))
    assert s.n_run == 0 and s.skipped == len(cases)
    s = execute(cases, _opts(out, backend="sequential", force=True))
    assert s.n_run == len(cases)
    assert len(load_results("demo", out / "results")) == len(cases)
    assert len(load_results("demo", out / "results", latest=False)) == 2 * len(cases)


@pytest.mark.parametrize("backend", ["loky", "threading"])
def test_parallel_equals_sequential(out, backend):
    cases = _cases()
    execute(cases, _opts(out / "seq", backend="sequential"))
    execute(cases, _opts(out / "par", backend=backend, n_jobs=2, flush_every=3))
    cols = ["case_id", "status", "y", "residual", "x", "a"]
    a = load_results("demo", out / "seq" / "results")[cols].sort_values("case_id")
    b = load_results("demo", out / "par" / "results")[cols].sort_values("case_id")
    pd.testing.assert_frame_equal(a.reset_index(drop=True), b.reset_index(drop=True))
    assert len(list((out / "par" / "results" / "demo" / "v1").glob("part-*.parquet"))) > 1


def test_vectorized_mode_same_rows(out):
    cases = _cases()
    execute(cases, _opts(out / "a", backend="sequential"))
    execute(cases, _opts(out / "b", backend="sequential", mode="vectorized", batch_cases=4))
    cols = ["case_id", "status", "y"]
    a = load_results("demo", out / "a" / "results")[cols].sort_values("case_id")
    b = load_results("demo", out / "b" / "results")[cols].sort_values("case_id")
    pd.testing.assert_frame_equal(a.reset_index(drop=True), b.reset_index(drop=True))


def test_schema_metadata_units_roles_provenance(out):
    execute(_cases(x=[1.0]), _opts(out, backend="sequential"))
    meta = read_metadata("demo", out / "results")[0]
    assert meta["units"]["x"] == "m" and meta["units"]["y"] == "m"
    assert meta["units"]["wall_time_s"] == "s"
    assert meta["roles"]["x"] == "param" and meta["roles"]["y"] == "output"
    assert meta["roles"]["status"] == "meta"
    assert {"code_version", "numpy_version", "scipy_version", "host"} <= set(meta["provenance"])
    df = load_results("demo", out / "results")
    assert df.attrs["units"]["y"] == "m"


def test_recording_roundtrip(out):
    cases = _cases(x=[1.5])
    execute(cases, _opts(out, backend="sequential"))
    case = [c for c in cases if c.label == "x=1.5"][0]
    rec = read_recording(recording_path("demo", case.case_id, out / "recordings"))
    res = run(case.params)
    for name, s in res.series.items():
        got = rec[name]
        np.testing.assert_allclose(got["values"], s.values, rtol=1e-6)  # Points3D are float32
        np.testing.assert_allclose(got[s.axis], s.x, atol=1e-9)


def test_record_off_writes_no_recordings(out):
    execute(_cases(x=[1.0]), _opts(out, backend="sequential", record=False))
    assert not list((out / "recordings").rglob("*.rrd"))
    assert stored_case_ids("demo", out / "results")


def test_bad_options_rejected(out):
    with pytest.raises(ValueError, match="parallel.backend"):
        _opts(out, backend="slurm").checked()
    with pytest.raises(ValueError, match="parallel.n_jobs"):
        _opts(out, n_jobs=0).checked()
    with pytest.raises(ValueError, match="parallel.mode"):
        replace(_opts(out), mode="gpu").checked()




def test_dask_backend_equals_sequential(out):
    pytest.importorskip("distributed")
    cases = _cases(x=[0.5, 1.0, 1.5, 2.0])
    execute(cases, _opts(out / "seq", backend="sequential"))
    s = execute(cases, _opts(out / "dask", backend="dask", n_jobs=2, record=False))
    assert s.counts["failed"] == 1 and s.counts["ok"] == 4
    cols = ["case_id", "status", "y"]
    a = load_results("demo", out / "seq" / "results")[cols].sort_values("case_id")
    b = load_results("demo", out / "dask" / "results")[cols].sort_values("case_id")
    pd.testing.assert_frame_equal(a.reset_index(drop=True), b.reset_index(drop=True))


def test_tables_stored_as_rows_latest_run_only(out):
    from pipeline.store import load_table

    cases = _cases(x=[1.0, 2.0])
    execute(cases, _opts(out, backend="loky", n_jobs=2))
    execute(cases, _opts(out, backend="sequential", force=True))
    t = load_table("demo", "front", out / "results")
    ok = [c for c in cases if c.params.mode == "ok" or c.label.startswith("slow")]
    assert len(t) == 3 * len(ok)
    assert list(t.columns[:2]) == ["case_id", "row"]
    row = t[(t.case_id == cases[-1].case_id) & (t.row == 2)].iloc[0]
    assert row.yk == 2.0 * cases[-1].params.a * cases[-1].params.x ** 2
    assert t.attrs["units"]["yk"] == "m"
    assert set(load_results("demo", out / "results").case_id) >= set(t.case_id)


# ------------------------------------------------ the writer thread (cases run in this process)

def _writer_threads():
    import threading

    return [t for t in threading.enumerate() if t.name.startswith("mechsweep-writer")]


def test_interrupted_vectorised_run_keeps_every_batch_done(out, monkeypatch):
    from tests.pipeline import demo_task

    real = demo_task.run

    def run(p, ctx=None):
        if p.x > 1.0:
            raise KeyboardInterrupt
        return real(p)

    monkeypatch.setattr(demo_task, "run", run)
    cases = expand(Study("s", "demo", grid={"x": [0.1 * (i + 1) for i in range(16)]}))
    s = execute(cases, _opts(out, backend="sequential", mode="vectorized", batch_cases=3,
                             record=False, flush_every=1))
    assert s.interrupted and s.n_run == 9  # three whole batches before x = 1.0 + 0.1
    df = load_results("demo", out / "results")
    assert sorted(df.x.round(6)) == [round(0.1 * (i + 1), 6) for i in range(9)]
    from pipeline.store import load_series

    series = load_series("demo", root=out / "results")
    assert set(series.case_id) == set(df.case_id)
    assert not list(out.rglob("*.tmp")) and not _writer_threads()


def test_unexpected_writer_thread_error_is_raised(out, monkeypatch):
    from pipeline import store

    real, calls = store.write_rows, []

    def write_rows(*a, **k):
        calls.append(1)
        if len(calls) == 2:  # the second flush runs on the writer thread
            raise RuntimeError("a bug in the writer")
        return real(*a, **k)

    monkeypatch.setattr(store, "write_rows", write_rows)
    cases = expand(Study("s", "demo", grid={"x": [0.1 * (i + 1) for i in range(9)]}))
    with pytest.raises(RuntimeError, match="a bug in the writer"):
        execute(cases, _opts(out, backend="sequential", mode="vectorized", batch_cases=3,
                             record=False, flush_every=1))
    assert not _writer_threads()


def test_writer_thread_stores_what_the_synchronous_writer_stores(tmp_path, monkeypatch):
    from pipeline import execute as ex

    cases = expand(Study("s", "demo", grid={"x": [0.25 * (i + 1) for i in range(8)],
                                            "n": [3, 7]}))
    opts = {"backend": "sequential", "mode": "vectorized", "batch_cases": 3, "record": False,
            "flush_every": 1}
    execute(cases, _opts(tmp_path / "a", **opts))
    init = ex._Writer.__init__
    monkeypatch.setattr(ex._Writer, "__init__",
                        lambda self, o, s, background=False: init(self, o, s, False))
    execute(cases, _opts(tmp_path / "b", **opts))
    from pipeline.store import load_series

    key = ["case_id", "series", "component", "timeline_value"]
    a, b = (load_series("demo", root=tmp_path / d / "results").drop(columns="started_at")
            .sort_values(key).reset_index(drop=True) for d in "ab")
    pd.testing.assert_frame_equal(a, b)
    ra, rb = (load_results("demo", tmp_path / d / "results").drop(
        columns=["started_at", "wall_time_s"]).sort_values("case_id").reset_index(drop=True)
        for d in "ab")
    pd.testing.assert_frame_equal(ra, rb)


def test_the_writer_threads_gil_switch_interval_is_restored(out, monkeypatch):
    """A sequential run lowers the GIL switch interval while its writer thread lives (so
    the writer gets the GIL back sooner), and restores the caller's after."""
    import sys

    from pipeline import execute as ex

    seen = []
    real = ex._Writer.add

    def add(self, finished):  # noqa: ANN001
        seen.append(sys.getswitchinterval())
        return real(self, finished)

    monkeypatch.setattr(ex._Writer, "add", add)
    old = sys.getswitchinterval()
    execute(_cases(), _opts(out, backend="sequential"))
    assert seen and max(seen) == ex.WRITER_SWITCH_S < old
    assert sys.getswitchinterval() == old
