"""The command line, end to end: python -m pipeline in a subprocess."""

import os
import signal
import subprocess
import sys
import time

import pandas as pd

from pipeline.store import load_results
from tests.conftest import DEMO_CONF, ROOT


def cli(out, *args, timeout=120):
    flags = [a for a in args if a.startswith("-")]
    overrides = [a for a in args if not a.startswith("-")]
    cmd = [sys.executable, "-m", "pipeline", *flags, f"output_dir={out}",
           f"hydra.searchpath=[file://{DEMO_CONF}]", "progress=false", *overrides]
    return subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=timeout,
                          env=os.environ.copy())


def test_experiment_runs_prints_table_and_fails_on_failed_case(out):
    r = cli(out, "experiment=demo_exp")
    assert r.returncode == 1, r.stderr
    assert "Paper vs ours" in r.stdout and "demo_paper" in r.stdout
    assert "failed=1" in r.stdout and "1 case(s) with status in ['failed', 'timeout']" in r.stderr
    df = load_results("demo", out / "results")
    assert len(df) == 3 + 5 - 1  # x=1.0 appears in cases and grid
    assert (out / "report" / "paper_table.md").read_text().count("demo_paper") == 2
    r = cli(out, "experiment=demo_exp", "fail_on=[]")
    assert r.returncode == 0 and "skipped 7 already stored" in r.stdout


def test_bad_value_fails_before_any_case(out):
    r = cli(out, "task=demo", "+grid.x=[1.0,99.0]")
    assert r.returncode == 2
    assert "demo.x = 99.0 m" in r.stderr and "[-10.0, 10.0]" in r.stderr
    assert not (out / "results").exists()


def test_unknown_field_fails_before_any_case(out):
    r = cli(out, "task=demo", "+task.xx=1.0")
    assert r.returncode == 2 and "unknown field 'demo.xx'" in r.stderr
    assert "did you mean 'x'" in r.stderr
    assert not (out / "results").exists()


def test_unknown_task(out):
    r = cli(out, "task=nope")
    assert r.returncode != 0 and "task/nope" in (r.stderr + r.stdout)


def test_multirun_joblib_launcher_equals_inprocess_grid(out):
    r = cli(out / "m", "-m", "task=demo", "task.x=0.0,1.0,2.0", "hydra/launcher=joblib",
            "hydra.launcher.n_jobs=2")
    assert r.returncode == 0, r.stderr
    r = cli(out / "g", "task=demo", "+grid.x=[0.0,1.0,2.0]", "parallel=threads")
    assert r.returncode == 0, r.stderr
    cols = ["case_id", "x", "y", "status"]
    a = load_results("demo", out / "m" / "results")[cols].sort_values("case_id")
    b = load_results("demo", out / "g" / "results")[cols].sort_values("case_id")
    assert len(a) == 3
    pd.testing.assert_frame_equal(a.reset_index(drop=True), b.reset_index(drop=True))


def test_kill_minus_9_loses_nothing_stored(out):
    args = ["task=demo", "task.mode=sleep", "task.sleep_s=0.25", "+grid.x={start:0,stop:1,num:16}",
            "parallel=sequential", "record=false", "flush_every=1"]
    cmd = [sys.executable, "-m", "pipeline", f"output_dir={out}",
           f"hydra.searchpath=[file://{DEMO_CONF}]", "progress=false", *args]
    p = subprocess.Popen(cmd, cwd=ROOT, env=os.environ.copy(), stdout=subprocess.DEVNULL,
                         stderr=subprocess.DEVNULL, start_new_session=True)
    deadline = time.time() + 60
    d = out / "results" / "demo"
    while time.time() < deadline and len(list(d.glob("**/part-*.parquet"))) < 3:
        time.sleep(0.05)
    os.killpg(p.pid, signal.SIGKILL)
    p.wait()
    stored = load_results("demo", out / "results")
    assert 3 <= len(stored) < 16
    assert (stored.status == "ok").all()
    r = cli(out, *args)
    assert r.returncode == 0, r.stderr
    assert f"ran {16 - len(stored)} case(s)" in r.stdout
    assert f"skipped {len(stored)} already stored" in r.stdout
    assert len(load_results("demo", out / "results")) == 16


def test_a_run_says_which_datasets_it_compacted(out):
    """compact_min_parts: a run that leaves a dataset with that many small parts merges
    them and says so; null leaves them."""
    args = ["task=demo", "+grid.x={start:0,stop:1,num:6}", "parallel=sequential",
            "record=false", "flush_every=1"]
    r = cli(out / "a", *args, "compact_min_parts=5")
    assert r.returncode == 0, r.stderr
    assert "mechsweep: compacted 3 dataset(s) in " in r.stdout
    for d in ("results/demo/v1", "series/demo/v1", "tables/demo/front/v1"):
        assert f"{d} 6 -> 1" in r.stdout
    assert len(list((out / "a" / "results").glob("**/part-*.parquet"))) == 1
    r = cli(out / "b", *args, "compact_min_parts=null")
    assert r.returncode == 0, r.stderr
    assert "compacted" not in r.stdout
    assert len(list((out / "b" / "results").glob("**/part-*.parquet"))) == 6
    pd.testing.assert_frame_equal(
        load_results("demo", out / "a" / "results")[["case_id", "x", "y", "status"]],
        load_results("demo", out / "b" / "results")[["case_id", "x", "y", "status"]])
