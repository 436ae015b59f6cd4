"""The pool's warm start (issue 14, parallel efficiency): the fork server started early,
importing the run's task modules once, so that workers fork with them imported."""

import json
import subprocess
import sys
import textwrap

import pytest

from pipeline import pool
from pipeline.__main__ import _may_use_pool
from tests.conftest import ROOT

pytestmark = pytest.mark.skipif(pool.start_method() != "forkserver",
                                reason="the warm start needs a fork server")

# Run in a fresh interpreter: a fork server is process-wide and starts once, so this
# test process (whose server other tests may have started) cannot show a first start.
PROBE = textwrap.dedent("""
    import json, sys
    from pipeline import pool

    MOD = "tasks.hydraulics.relief"

    def seen(unit):  # in the worker: what the fork server had imported before the fork
        return [{"preloaded": MOD in sys.modules}]

    def fail(*a):
        raise AssertionError(a)

    if __name__ == "__main__":
        first = pool.prestart([MOD]) if sys.argv[1] == "prestart" else None
        again = pool.prestart([MOD]) if sys.argv[1] == "prestart" else None
        rows = list(pool.run_units(iter([[0]]), seen, (), 1, lambda c: None, fail))
        print(json.dumps({"first": first, "again": again, "worker": rows[0][0],
                          "main_has_it": MOD in sys.modules}))
""")


def _probe(tmp_path, mode):
    script = tmp_path / "probe.py"
    script.write_text(PROBE)
    res = subprocess.run([sys.executable, str(script), mode], capture_output=True,
                         text=True, cwd=ROOT, timeout=120)
    assert res.returncode == 0, res.stderr
    return json.loads(res.stdout.strip().splitlines()[-1])


def test_prestart_preloads_the_task_modules_in_the_fork_server(tmp_path):
    got = _probe(tmp_path, "prestart")
    assert got["first"] is True and got["again"] is False  # started once, then a no-op
    assert got["main_has_it"] is False  # imported by the server, not by this process
    assert got["worker"]["preloaded"] is True  # the worker forked with it imported


def test_without_prestart_the_worker_forks_without_the_task_module(tmp_path):
    got = _probe(tmp_path, "plain")  # control: the base preload only
    assert got["worker"]["preloaded"] is False


@pytest.mark.parametrize("args,expected", [
    ([], True),  # the default parallel=loky
    (["experiment=paper"], True),
    (["task=hydraulic_relief", "parallel=loky", "parallel.n_jobs=2"], True),
    (["task=hydraulic_relief", "parallel=sequential"], False),
    (["parallel=vectorized"], False),
    (["parallel=threads"], False),
    (["parallel=dask"], False),
    (["parallel.backend=sequential"], False),
    (["-m", "hydra/launcher=joblib", "task=demo"], False),  # jobs run in other processes
    (["--help"], False),
])
def test_the_entry_prestarts_only_where_a_pool_is_likely(args, expected):
    assert _may_use_pool(args) is expected
