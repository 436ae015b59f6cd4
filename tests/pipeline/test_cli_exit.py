"""Exit codes of runs and multiruns under every launcher, the one multirun summary."""

import importlib.util
import json
from types import SimpleNamespace

import pytest

from pipeline.app import STATUS_NAMES, aggregate, exit_code, format_multirun
from pipeline.store import load_results
from tests.pipeline.test_app import cli


def _sweep_summary(out):
    (path,) = (out / "hydra" / "multirun").glob("*/mechsweep_summary.json")
    return json.loads(path.read_text())


@pytest.mark.parametrize("launcher", ["basic", "joblib"])
def test_multirun_rejected_job_makes_exit_code_2(out, launcher):
    r = cli(out, "-m", "task=demo", "task.x=1.0,99.0", f"hydra/launcher={launcher}")
    assert r.returncode == 2, r.stdout + r.stderr
    assert r.stdout.count("mechsweep: multirun of 2 job(s)") == 1
    assert "1 job(s) exited non-zero; exit code 2" in r.stdout
    s = _sweep_summary(out)
    assert s["code"] == 2 and s["jobs"] == 2 and s["counts"]["ok"] == 1
    assert [j["code"] for j in s["job_summaries"]] == [0, 2]
    assert "demo.x = 99.0" in s["job_summaries"][1]["error"]


def test_multirun_joblib_honours_fail_on(out):
    args = ["-m", "task=demo", "task.mode=ok,raise,not_converged", "hydra/launcher=joblib",
            "record=false"]
    r = cli(out / "a", *args)
    assert r.returncode == 1, r.stdout + r.stderr
    assert "ran 3 case(s) (ok=1, not_converged=1, failed=1)" in r.stdout
    r = cli(out / "b", *args, "fail_on=[]")
    assert r.returncode == 0, r.stdout + r.stderr
    r = cli(out / "c", *args, "fail_on=[not_converged]")
    assert r.returncode == 1 and _sweep_summary(out / "c")["bad"] == 1
    r = cli(out / "d", *args, "fail_on=[infeasible]")
    assert r.returncode == 0


def test_multirun_all_ok_exits_0_with_summary(out):
    r = cli(out, "-m", "task=demo", "task.x=0.0,1.0", "hydra/launcher=joblib",
            "hydra.launcher.n_jobs=2")
    assert r.returncode == 0, r.stderr
    assert "ran 2 case(s) (ok=2); skipped 0 already stored; 0 job(s) exited non-zero; " \
           "exit code 0" in r.stdout
    assert len(load_results("demo", out / "results")) == 2


@pytest.mark.slow
@pytest.mark.skipif(importlib.util.find_spec("hydra_plugins.hydra_submitit_launcher") is None,
                    reason="hydra-submitit-launcher not installed (pip install "
                           "hydra-submitit-launcher)")
def test_multirun_submitit_local_exit_code(out):
    r = cli(out, "-m", "task=demo", "task.x=1.0,99.0", "hydra/launcher=submitit_local",
            timeout=600)
    assert r.returncode == 2, r.stdout + r.stderr
    assert _sweep_summary(out)["counts"]["ok"] == 1


def test_exit_code_counts_stored_statuses_of_covered_cases():
    s = SimpleNamespace(counts={"ok": 2, "failed": 0}, interrupted=False,
                        stored_counts={"ok": 3, "failed": 1})
    assert exit_code(s, {"failed"}) == (1, 1)
    assert exit_code(s, set()) == (0, 0)
    s.interrupted = True
    assert exit_code(s, {"failed"})[0] == 130
    plain = SimpleNamespace(counts={"ok": 2}, interrupted=False, stored_counts={})
    assert exit_code(plain, {"failed"}) == (0, 0)


def test_aggregate_takes_largest_code_and_sums_counts():
    jobs = [{"num": 0, "code": 0, "counts": {"ok": 2}, "stored_counts": {"failed": 1},
             "n_run": 2, "skipped": 1, "overrides": ["task.x=1"]},
            {"num": 1, "code": 2, "error": "bad x", "overrides": ["task.x=99"]},
            {"num": 2, "code": 1, "counts": {"ok": 1, "failed": 1}, "n_run": 2, "bad": 1}]
    total = aggregate(jobs)
    assert total["code"] == 2 and total["failed_jobs"] == 2 and total["n_run"] == 4
    assert total["counts"] == {"ok": 3, "failed": 1} and total["stored_counts"] == {"failed": 1}
    text = format_multirun(jobs, total)
    assert "#1 task.x=99: exit 2, error: bad x" in text
    assert "skipped 1 already stored (failed=1)" in text


def test_resumed_run_fails_on_stored_failed_case(out):
    r = cli(out, "experiment=demo_exp")
    assert r.returncode == 1
    r = cli(out, "experiment=demo_exp")
    assert "ran 0 case(s)" in r.stdout and "(ok=6, failed=1)" in r.stdout
    assert r.returncode == 1, "a stored failed case still fails the run"


def test_retry_recomputes_only_listed_statuses(out):
    args = ["task=demo", "+grid.mode=[ok,raise,not_converged]", "record=false"]
    assert cli(out, *args).returncode == 1
    r = cli(out, *args, "retry=[failed]")
    assert "ran 1 case(s)" in r.stdout and "skipped 2 already stored" in r.stdout, r.stdout
    r = cli(out, *args, "retry=[failed,not_converged]", "fail_on=[]")
    assert r.returncode == 0 and "ran 2 case(s)" in r.stdout


def test_retry_statuses_come_from_the_one_list():
    assert set(STATUS_NAMES) == {"ok", "failed", "not_converged", "infeasible", "timeout"}
