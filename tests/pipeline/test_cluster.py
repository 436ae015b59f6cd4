"""A real Dask cluster: scheduler and workers as separate processes, as a user starts them.

The worker-loss test kills a whole worker (nanny and worker process, SIGKILL) while it holds
a case; the scheduler must move its cases to the other worker and every case must be stored
exactly once with status ok.
"""

from __future__ import annotations

import os
import signal
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

import pandas as pd
import pytest

pytest.importorskip("distributed")

from pipeline import backends  # noqa: E402
from pipeline.execute import ExecOptions, execute  # noqa: E402
from pipeline.store import load_results  # noqa: E402
from pipeline.sweep import Study, expand  # noqa: E402
from tests.pipeline.test_backends import _numeric_like  # noqa: E402


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _start(args: list[str], cwd: Path, log: Path) -> subprocess.Popen:
    # Own session: killing the group takes the nanny and its worker process at once.
    with open(log, "wb") as fh:
        return subprocess.Popen([sys.executable, "-m", "dask", *args], cwd=cwd, stdout=fh,
                                stderr=subprocess.STDOUT, start_new_session=True)


def _kill(p: subprocess.Popen) -> None:
    with_group = True
    try:
        os.killpg(p.pid, signal.SIGKILL)
    except ProcessLookupError:
        with_group = False
    if with_group or p.poll() is None:
        p.wait(timeout=10)


@pytest.fixture(scope="module")
def cluster(tmp_path_factory: pytest.TempPathFactory):
    """(address, [worker processes]): a scheduler and two single-thread workers (shared by
    the tests of this module; the worker-loss test, last, kills one)."""
    from distributed import Client

    tmp_path = tmp_path_factory.mktemp("cluster")
    port = _free_port()
    address = f"tcp://127.0.0.1:{port}"
    procs = [_start(["scheduler", "--host", "127.0.0.1", "--port", str(port),
                     "--no-dashboard"], tmp_path, tmp_path / "scheduler.log")]
    try:
        workers = [_start(["worker", address, "--nthreads", "1", "--host", "127.0.0.1",
                           "--no-dashboard", "--name", f"w{i}", "--local-directory",
                           str(tmp_path / f"w{i}")], tmp_path, tmp_path / f"w{i}.log")
                   for i in range(2)]
        procs += workers
        with Client(address, timeout=30) as c:
            c.wait_for_workers(2, timeout=60)
        yield address, workers
    finally:
        for p in reversed(procs):
            _kill(p)


def _opts(out: Path, **kw) -> ExecOptions:
    return ExecOptions(results_root=out / "results", recordings_root=out / "recordings",
                       progress=False, record=False, backend="dask", n_jobs=2, **kw)


@pytest.mark.slow
def test_cluster_rows_equal_sequential(cluster, out):
    cases = expand(Study("s", "demo", cases=[{"label": "boom", "mode": "raise"}],
                         grid={"x": {"start": -2.0, "stop": 2.0, "num": 7}}))
    execute(cases, ExecOptions(results_root=out / "seq", progress=False, record=False,
                               backend="sequential"))
    execute(cases, _opts(out / "dask", dask_address=cluster[0]))
    cols = ["case_id", "status", "message", "y", "residual", "iterations"]
    a = load_results("demo", out / "seq")[cols].sort_values("case_id", ignore_index=True)
    b = load_results("demo", out / "dask" / "results")[cols].sort_values("case_id",
                                                                          ignore_index=True)
    for col in cols:  # exact, a float column read back as object compares as float
        pd.testing.assert_series_equal(*_numeric_like(a[col], b[col]), check_exact=True)
    assert (load_results("demo", out / "dask" / "results").worker_pid != os.getpid()).all()


def test_worker_killed_mid_sweep_loses_no_case(cluster, out, capfd):
    from distributed import Client

    address, workers = cluster
    cases = expand(Study("s", "demo", params={"mode": "sleep", "sleep_s": 0.3},
                         grid={"x": {"start": -2.0, "stop": 2.0, "num": 40}}))
    assert len(cases) == 40
    victim = workers[1]
    held: list[str] = []

    def kill_when_busy() -> None:
        with Client(address, timeout=30) as c:
            t_end = time.monotonic() + 120
            busy_since = None
            while time.monotonic() < t_end:
                info = c.scheduler_info(n_workers=-1)["workers"]
                mine = [a for a, w in info.items() if w.get("name") == "w1"]
                keys = c.processing(workers=mine).get(mine[0], []) if mine else []
                if keys:
                    busy_since = busy_since or time.monotonic()
                    if time.monotonic() - busy_since > 1.0:  # a few cases in
                        held.extend(str(k) for k in keys)
                        os.killpg(victim.pid, signal.SIGKILL)
                        return
                time.sleep(0.05)

    killer = threading.Thread(target=kill_when_busy, daemon=True)
    killer.start()
    s = execute(cases, _opts(out, dask_address=address))
    killer.join(timeout=10)
    assert held, "the worker was not killed while it held a case"
    assert victim.wait(timeout=10) == -signal.SIGKILL
    assert s.counts["ok"] == 40 and s.n_run == 40 and not s.interrupted
    df = load_results("demo", out / "results", latest=False)
    assert len(df) == 40 and df.case_id.nunique() == 40
    assert set(df.status) == {"ok"}
    assert sorted(df.case_id) == sorted(c.case_id for c in cases)
    err = capfd.readouterr().err  # quiet client: no INFO line of distributed
    assert " INFO " not in err and "distributed.client" not in err, err


def test_unreachable_scheduler_is_one_line_error_within_seconds(out):
    address = f"tcp://127.0.0.1:{_free_port()}"  # nothing listens there
    cases = expand(Study("s", "demo", grid={"x": [0.0, 1.0]}))
    backends._import_distributed()  # import time is not connect time
    t0 = time.monotonic()
    with pytest.raises(backends.BackendError) as err:
        execute(cases, _opts(out, dask_address=address))
    assert time.monotonic() - t0 < backends.CONNECT_TIMEOUT_S + 5.0
    msg = str(err.value)
    assert "\n" not in msg and "parallel.dask_address" in msg and address in msg
    assert err.value.__cause__ is None and err.value.__suppress_context__
    assert not (out / "results").exists()


@pytest.mark.parametrize("bad", ["scheduler", "http://h:8786", "tcp://h", "tcp://h:0"])
def test_bad_address_names_the_field(bad):
    with pytest.raises(ValueError, match="parallel.dask_address"):
        backends.check_address(bad)


@pytest.mark.slow
def test_local_cluster_is_quiet(out, capfd, monkeypatch):
    """Without an address a LocalCluster runs the cases; distributed prints no INFO line
    (captured at file-descriptor level, so worker processes count too)."""
    monkeypatch.delenv(backends.VERBOSE_ENV, raising=False)
    cases = expand(Study("s", "demo", grid={"x": [0.0, 1.0, 2.0]}))
    s = execute(cases, _opts(out))
    assert s.counts["ok"] == 3
    err = capfd.readouterr().err
    assert " INFO " not in err and "distributed." not in err, err


@pytest.mark.slow
def test_local_cluster_logs_when_asked(tmp_path):
    """MECHSWEEP_DASK_VERBOSE=1 brings distributed's INFO logs back (fresh process)."""
    script = tmp_path / "run.py"
    script.write_text(
        "from pathlib import Path\n"
        "from pipeline.execute import ExecOptions, execute\n"
        "from pipeline.sweep import Study, expand\n"
        "if __name__ == '__main__':  # worker processes re-import this file\n"
        "    cases = expand(Study('s', 'demo', grid={'x': [0.0, 1.0, 2.0]}))\n"
        f"    s = execute(cases, ExecOptions(backend='dask', n_jobs=2, record=False, "
        f"progress=False, force=True, results_root=Path({str(tmp_path / 'r')!r})))\n"
        "    print('OK', s.counts['ok'])\n")
    for verbose in ("", "1"):
        r = subprocess.run([sys.executable, str(script)], capture_output=True, text=True,
                           timeout=300, env={**os.environ, backends.VERBOSE_ENV: verbose})
        assert r.returncode == 0 and "OK 3" in r.stdout, r.stderr
        assert (" INFO " in r.stderr) == bool(verbose), r.stderr


@pytest.mark.parametrize("preset", ["slurm", "slurm_local"])
def test_launcher_presets_compose_on_the_plugin_schema(preset):
    pytest.importorskip("hydra_plugins.hydra_submitit_launcher")
    from hydra import compose, initialize_config_dir

    from pipeline.app import CONF_DIR

    with initialize_config_dir(config_dir=CONF_DIR, version_base="1.3"):
        cfg = compose(config_name="config", return_hydra_config=True,
                      overrides=[f"hydra/launcher={preset}", "task=hydraulic_relief",
                                 "hydra.launcher.timeout_min=30"])
    launcher = cfg.hydra.launcher
    kind = "SlurmLauncher" if preset == "slurm" else "LocalLauncher"
    assert launcher._target_.endswith(kind)
    assert launcher.timeout_min == 30 and launcher.cpus_per_task == 2 and launcher.mem_gb == 4
    if preset == "slurm":
        assert launcher.partition is None and launcher.array_parallelism == 64
    with (pytest.raises(Exception, match="timeout_min"),  # the plugin schema types the fields
          initialize_config_dir(config_dir=CONF_DIR, version_base="1.3")):
            compose(config_name="config", overrides=[f"hydra/launcher={preset}",
                                                      "hydra.launcher.timeout_min=soon"])


@pytest.mark.slow
def test_multirun_through_submitit_local_stores_every_job(out):
    """The Slurm code path without Slurm: hydra/launcher=slurm_local runs each job as a
    submitit subprocess; both jobs' cases land in the one store."""
    pytest.importorskip("hydra_plugins.hydra_submitit_launcher")
    from tests.conftest import ROOT

    r = subprocess.run([sys.executable, "-m", "pipeline", "-m", "hydra/launcher=slurm_local",
                        "task=hydraulic_relief", "task.Q_u=0.0,0.001", f"output_dir={out}",
                        "progress=false",
                        "record=false", "parallel=sequential"],
                       cwd=ROOT, capture_output=True, text=True, timeout=300,
                       env=os.environ.copy())
    assert r.returncode == 0, r.stderr
    df = load_results("hydraulic_relief", out / "results", latest=False)
    assert sorted(df.Q_u) == [0.0, 0.001] and set(df.status) == {"ok"}
    assert df.worker_pid.nunique() == 2  # one submitit process per job
