"""Help pages, --cfg job, describe, and one Hydra run folder per run."""

import os
import re
import subprocess
import sys

import yaml

from tests.conftest import DEMO_CONF, ROOT
from tests.pipeline.test_app import cli

SUBCOMMANDS = ("regress", "nightly", "report", "describe", "compact")


def pipeline(*args, timeout=120):
    return subprocess.run([sys.executable, "-m", "pipeline", *args], cwd=ROOT,
                          capture_output=True, text=True, timeout=timeout,
                          env=os.environ.copy())


def test_hydra_help_works():
    r = pipeline("--hydra-help")
    assert r.returncode == 0, r.stderr
    assert "Hydra (" in r.stdout and "--hydra-help" in r.stdout


def test_help_names_mechsweep_and_subcommands():
    r = pipeline("--help")
    assert r.returncode == 0, r.stderr
    assert r.stdout.startswith("mechsweep: ")
    for sub in SUBCOMMANDS:
        assert f"python -m pipeline {sub}" in r.stdout
    assert "experiment: " in r.stdout and "max_cases: 1000000" in r.stdout


def test_cfg_job_without_arguments_shows_paper_studies():
    r = pipeline("--cfg", "job")
    assert r.returncode == 0, r.stderr
    cfg = yaml.safe_load(r.stdout)
    assert "hydraulic_relief_paper" in cfg["studies"] and "robot_design_paper" in cfg["studies"]


def test_describe_lists_tasks_and_fields():
    r = pipeline("describe")
    assert r.returncode == 0, r.stderr
    assert re.search(r"^\s+hydraulic_relief\s+v\d", r.stdout, re.M)
    r = pipeline("describe", "task=hydraulic_relief")
    assert r.returncode == 0, r.stderr
    lines = r.stdout.splitlines()
    assert lines[1].split() == ["field", "default", "unit", "range", "doc"]
    from tasks import registry

    rows = registry.get("hydraulic_relief").params.describe()
    assert len(lines) == 2 + len(rows)
    q = next(ln for ln in lines if ln.startswith("Q_u "))
    row = next(r for r in rows if r["field"] == "Q_u")
    for k in ("default", "unit", "range", "doc"):
        assert row[k] in q
    r = pipeline("describe", "task=nope")
    assert r.returncode == 2 and "nope" in r.stderr


def test_unknown_subcommand_module_is_a_clear_error(monkeypatch):
    from pipeline import __main__ as m

    monkeypatch.setitem(m.SUBCOMMANDS, "ghost", ("pipeline.no_such_module", "main"))
    assert m._subcommand("ghost", []) == 2


def test_two_runs_started_together_get_their_own_run_folders(out):
    cmd = [sys.executable, "-m", "pipeline", f"output_dir={out}",
           f"hydra.searchpath=[file://{DEMO_CONF}]", "progress=false", "task=demo",
           "record=false"]
    procs = [subprocess.Popen([*cmd, f"task.x={x}"], cwd=ROOT, env=os.environ.copy(),
                              stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
             for x in (1.0, 2.0, 3.0)]
    for p in procs:
        assert p.wait(timeout=120) == 0, p.stderr.read()
    runs = sorted((out / "hydra" / "runs").iterdir())
    assert len(runs) == 3
    # date_time-with-microseconds_pid-token
    assert all(re.fullmatch(r"\d{4}-\d\d-\d\d_\d\d-\d\d-\d\d-\d{6}_\d+-[0-9a-f]{4}", d.name)
               for d in runs)
    xs = set()
    for d in runs:
        over = yaml.safe_load((d / ".hydra" / "overrides.yaml").read_text())
        xs |= {o for o in over if o.startswith("task.x=")}
        assert (d / "mechsweep_job.json").exists()
    assert xs == {"task.x=1.0", "task.x=2.0", "task.x=3.0"}


def test_run_token_differs_between_configs():
    from hydra import compose, initialize_config_dir

    from pipeline.app import CONF_DIR

    dirs = set()
    with initialize_config_dir(config_dir=CONF_DIR, version_base="1.3"):
        for _ in range(3):
            cfg = compose(config_name="config", overrides=["task=hydraulic_relief"],
                          return_hydra_config=True)
            dirs.add(str(cfg.hydra.run.dir))
    assert len(dirs) == 3


def test_single_run_exit_code_via_callback(out):
    r = cli(out, "task=demo", "task.mode=raise", "record=false")
    assert r.returncode == 1 and "failed=1" in r.stdout
    r = cli(out, "task=demo", "task.mode=not_converged", "fail_on=[not_converged]")
    assert r.returncode == 1
