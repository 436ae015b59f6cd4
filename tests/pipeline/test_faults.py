"""Per-case time limits (status timeout) and worker loss as a case failure (issue 14)."""

import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest

from pipeline import record
from pipeline.app import options_from_config, run
from pipeline.execute import ExecOptions, execute
from pipeline.pool import death_text
from pipeline.store import load_results
from pipeline.sweep import Study, SweepError, expand
from tests.conftest import DEMO_CONF, ROOT
from tests.pipeline.test_cli_strict import composed

psutil = pytest.importorskip("psutil")


def _opts(out, **kw):
    kw.setdefault("record", False)
    return ExecOptions(results_root=out / "results", recordings_root=out / "recordings",
                       progress=False, **kw)


def _cases(*special, xs=(0.0, 0.5, 1.5)):
    return expand(Study("s", "demo", cases=[dict(c) for c in special],
                        grid={"x": list(xs)}))


def _by_label(out):
    df = load_results("demo", out / "results")
    return {r.label: r for r in df.itertuples()}


def _check_ok(rows, labels):
    for lab in labels:
        r = rows[lab]
        assert r.status == "ok", (lab, r.status, r.message)
        np.testing.assert_allclose(r.y, r.a * r.x**2)


# -- time limit ----------------------------------------------------------------------------

@pytest.mark.parametrize("backend,n_jobs", [("loky", 2), ("sequential", 1)])
def test_case_past_its_limit_is_timeout_and_the_sweep_goes_on(out, backend, n_jobs):
    cases = _cases({"label": "slow", "mode": "sleep", "sleep_s": 30.0, "x": 3.0})
    s = execute(cases, _opts(out, backend=backend, n_jobs=n_jobs, case_timeout_s=1.0))
    assert s.counts["timeout"] == 1 and s.counts["ok"] == 3
    rows = _by_label(out)
    slow = rows["slow"]
    assert slow.status == "timeout"
    assert slow.message == "timeout: case exceeded case_timeout_s = 1 s (worker terminated)"
    assert slow.wall_time_s == 1.0 and np.isnan(slow.y)
    _check_ok(rows, ["x=0", "x=0.5", "x=1.5"])
    if backend == "sequential":  # the cases ran in a child process, not in this one
        assert {r.worker_pid for r in rows.values() if r.status == "ok"} != {os.getpid()}


def test_retry_timeout_recomputes_and_resume_skips_it(out):
    cases = _cases({"label": "slow", "mode": "sleep", "sleep_s": 2.0, "x": 3.0}, xs=(0.5,))
    execute(cases, _opts(out, backend="sequential", case_timeout_s=0.5))
    assert _by_label(out)["slow"].status == "timeout"
    s = execute(cases, _opts(out, backend="sequential", case_timeout_s=20.0))
    assert s.n_run == 0 and s.stored_counts == {"timeout": 1, "ok": 1}
    s = execute(cases, _opts(out, backend="sequential", case_timeout_s=20.0,
                             retry=("timeout",)))
    assert s.n_run == 1 and s.counts["ok"] == 1 and s.skipped == 1
    assert _by_label(out)["slow"].status == "ok"


@pytest.mark.slow
def test_vectorized_batch_timeout_falls_back_to_single_cases(out):
    cases = _cases({"label": "slow", "mode": "sleep", "sleep_s": 30.0, "x": 3.0})
    s = execute(cases, _opts(out, backend="loky", n_jobs=1, mode="vectorized",
                             case_timeout_s=1.0))
    assert s.counts["timeout"] == 1 and s.counts["ok"] == 3
    rows = _by_label(out)
    assert rows["slow"].status == "timeout"
    _check_ok(rows, ["x=0", "x=0.5", "x=1.5"])


def test_worker_stuck_in_compiled_code_is_killed_and_replaced(out):
    # one worker: the cases after the stuck one can only run on its replacement
    cases = _cases({"label": "spin", "mode": "spin", "x": 3.0})
    s = execute(cases, _opts(out, backend="loky", n_jobs=1, case_timeout_s=1.0))
    rows = _by_label(out)
    assert rows["spin"].status == "timeout" and s.counts["ok"] == 3
    _check_ok(rows, ["x=0", "x=0.5", "x=1.5"])


@pytest.mark.parametrize("value", [0, -1, "x", 0.0, float("inf")])
def test_bad_case_timeout_is_a_one_line_error_naming_the_field(value):
    with pytest.raises((SweepError, ValueError)) as err:
        options_from_config({**composed("task=demo"), "case_timeout_s": value})
    text = str(err.value)
    assert "case_timeout_s" in text and "\n" not in text
    with pytest.raises(ValueError, match=r"^case_timeout_s = .*> 0"):
        ExecOptions(case_timeout_s=value).checked()


@pytest.mark.parametrize("backend", ["threading", "dask"])
def test_limit_with_a_thread_or_dask_backend_is_refused_before_any_work(out, backend):
    with pytest.raises(ValueError) as err:
        execute(_cases(), _opts(out, backend=backend, n_jobs=2, case_timeout_s=5.0))
    text = str(err.value)
    assert "case_timeout_s" in text and backend in text and "\n" not in text
    assert all(b in text for b in ("sequential", "loky", "multiprocessing"))
    assert not (out / "results").exists()


def test_study_limit_overrides_the_top_level_one(out):
    cfg = composed("task=demo", f"output_dir={out}", "progress=false", "record=false",
                   "parallel=sequential", "case_timeout_s=30")
    cfg["studies"] = {"quick": {"task": "demo", "case_timeout_s": 0.5,
                                "cases": [{"label": "slow", "mode": "sleep", "sleep_s": 20.0},
                                          {"label": "fine", "x": 2.0}]}}
    job = run(cfg, {})
    assert job["counts"]["timeout"] == 1 and job["counts"]["ok"] == 1, job
    rows = _by_label(out)
    assert rows["slow"].message.startswith("timeout: case exceeded case_timeout_s = 0.5 s")
    cfg["studies"]["quick"]["case_timeout_s"] = "x"
    job = run(cfg, {})
    assert job["code"] == 2 and "studies.quick.case_timeout_s = 'x'" in job["error"]


# -- worker loss ---------------------------------------------------------------------------

@pytest.mark.parametrize("backend", ["loky", "multiprocessing"])
def test_case_that_kills_its_worker_is_failed_and_resume_does_not_abort(out, backend):
    cases = _cases({"label": "kill", "mode": "kill", "x": 3.0},
                   {"label": "exit", "mode": "exit", "x": 4.0})
    s = execute(cases, _opts(out, backend=backend, n_jobs=2))
    assert s.counts["failed"] == 2 and s.counts["ok"] == 3
    rows = _by_label(out)
    assert rows["kill"].message.startswith("worker died (signal SIGKILL)")
    assert rows["exit"].message.startswith("worker died (exit code 3)")
    assert "recomputed once" in rows["kill"].message
    _check_ok(rows, ["x=0", "x=0.5", "x=1.5"])
    s = execute(cases, _opts(out, backend=backend, n_jobs=2))  # plain resume
    assert s.n_run == 0 and s.stored_counts == {"failed": 2, "ok": 3}
    s = execute(cases, _opts(out, backend=backend, n_jobs=2, retry=("failed",)))
    assert s.n_run == 2 and s.counts["failed"] == 2  # recomputed, failed again, no abort


def test_worker_killed_from_outside_loses_no_case(out):
    """kill -9 of one busy worker mid-sweep: its case is recomputed, every case stored ok once."""
    me = psutil.Process()
    killed: list[int] = []

    def killer():
        deadline = time.time() + 60
        while time.time() < deadline:
            workers = [p for p in me.children(recursive=True) if p.ppid() != me.pid]
            if len(workers) >= 2 and (out / "results").exists():  # a first row is stored
                time.sleep(0.4)  # both workers are inside 1 s cases, back to back
                workers[0].kill()
                killed.append(workers[0].pid)
                return
            time.sleep(0.05)

    cases = expand(Study("s", "demo", params={"mode": "sleep", "sleep_s": 1.0},
                         grid={"x": [0.0, 0.5, 1.0, 1.5, 2.0, 2.5]}))
    thread = threading.Thread(target=killer, daemon=True)
    thread.start()
    s = execute(cases, _opts(out, backend="loky", n_jobs=2))
    thread.join(5)
    assert killed, "no worker was found to kill"
    assert s.counts["ok"] == len(cases) == 6
    df = load_results("demo", out / "results", latest=False)
    assert len(df) == 6 and df.case_id.is_unique


def test_death_text():
    assert death_text(-9) == "signal SIGKILL" and death_text(3) == "exit code 3"
    assert death_text(-15) == "signal SIGTERM"


# -- temporary files -----------------------------------------------------------------------

def _dead_pid() -> int:
    p = subprocess.Popen([sys.executable, "-c", "pass"])
    p.wait()
    return p.pid


def test_stale_temp_files_of_dead_writers_are_removed_live_ones_kept(tmp_path):
    host, shost = record._HOST, record._STORE_HOST
    dead, live = _dead_pid(), os.getpid()
    rec = tmp_path / "recordings" / "demo"
    staging = tmp_path / "results" / "demo" / ".staging"
    tstaging = tmp_path / "tables" / "demo" / "front" / ".staging"
    version = tmp_path / "results" / "demo" / "v1"
    for d in (rec, staging, tstaging, version):
        d.mkdir(parents=True)
    gone = [rec / f".tmp-{dead}-abcd0123@{host}@case.rrd",
            staging / f"part-20261215T000000-{shost}-{dead}-0123456789abcdef.parquet.tmp",
            tstaging / f"part-20261215T000000-{shost}-{dead}-0123456789abcdef.parquet.tmp",
            tmp_path / "results" / f".probe-part-20261215T000000-{shost}-{dead}-01ab.parquet"]
    kept = [rec / f".tmp-{live}-abcd0123@{host}@case.rrd",
            staging / f"part-20261215T000000-{shost}-{live}-0123456789abcdef.parquet.tmp",
            rec / f".tmp-{dead}-abcd0123@otherhost@case.rrd",  # another host's: by age only
            rec / "case.rrd", version / "part-x.parquet",
            version / f"part-20261215T000000-{shost}-{dead}-0123456789abcdef.parquet",
            tmp_path / "results" / f".probe-part-20261215T000000-{shost}-{live}-01ab.parquet"]
    for p in gone + kept:
        p.write_bytes(b"x")
    removed = record.clean_stale_temps([tmp_path / "results", tmp_path / "tables",
                                        tmp_path / "recordings"])
    assert sorted(removed) == sorted(gone)
    assert all(p.exists() for p in kept)
    old = time.time() - 2 * record.STALE_TMP_S
    os.utime(kept[2], (old, old))
    assert record.clean_stale_temps([tmp_path / "recordings"]) == [kept[2]]


# -- kill -9 of the main process -----------------------------------------------------------

def _descendants(pid: int) -> list:
    try:
        return psutil.Process(pid).children(recursive=True)
    except psutil.NoSuchProcess:
        return []


@pytest.mark.slow
def test_kill_9_of_the_main_process_leaves_no_worker_and_no_temp_file(out):
    cmd = [sys.executable, "-m", "pipeline", f"output_dir={out}",
           f"hydra.searchpath=[file://{DEMO_CONF}]", "progress=false", "task=demo",
           "task.mode=sleep", "task.sleep_s=30", "+grid.x=[0,1,2,3]", "parallel.n_jobs=2",
           "case_timeout_s=60"]
    main = subprocess.Popen(cmd, cwd=ROOT, env=os.environ.copy(),
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        deadline = time.time() + 60
        workers: list = []
        while time.time() < deadline:  # the fork server and two workers
            workers = _descendants(main.pid)
            if len(workers) >= 3:
                break
            time.sleep(0.2)
        assert len(workers) >= 3, workers
        time.sleep(1.0)  # the workers are inside their sleeping cases
        workers = _descendants(main.pid)
        main.send_signal(signal.SIGKILL)
        main.wait(10)
        gone, alive = psutil.wait_procs(workers, timeout=5)
        assert not alive, f"workers outlived the main process: {alive}"
    finally:
        if main.poll() is None:
            main.kill()
        for p in _descendants(main.pid):
            p.kill()
    # a temporary file a killed writer left behind is gone after the next run
    rec = out / "recordings" / "demo"
    rec.mkdir(parents=True, exist_ok=True)
    leftover = rec / f".tmp-{workers[-1].pid}-abcd0123@{record._HOST}@x.rrd"
    leftover.write_bytes(b"half")
    r = subprocess.run([sys.executable, "-m", "pipeline", f"output_dir={out}",
                        f"hydra.searchpath=[file://{DEMO_CONF}]", "progress=false",
                        "task=demo", "+grid.x=[0,1]"], cwd=ROOT, env=os.environ.copy(),
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    temps = [p for p in Path(out).rglob(".tmp-*")] + list(Path(out).rglob("*.tmp"))
    assert temps == []
