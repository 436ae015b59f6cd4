"""An interrupted run (Ctrl-C) keeps what it computed and says how much it did not reach."""

from dataclasses import replace

import pytest

from pipeline.app import _job, aggregate, format_multirun, print_summary
from pipeline.execute import ExecOptions, execute
from pipeline.store import stored_case_ids
from pipeline.sweep import Study, expand_all
from tasks import registry

N = 30


def _opts(out, **kw):
    return ExecOptions(results_root=out / "results", recordings_root=out / "recordings",
                       progress=False, record=False, **kw)


def _sweep():
    return expand_all([Study("s", "demo", grid={"x": {"start": -3.0, "stop": 3.0, "num": N}})])


@pytest.fixture
def ctrl_c_after(monkeypatch):
    """Make the demo task raise KeyboardInterrupt (as Ctrl-C does) on its (k+1)-th case."""
    real_get = registry.get
    spec = real_get("demo")

    def arm(k: int) -> None:
        done = [0]

        def run(p, ctx=None):
            if done[0] >= k:
                raise KeyboardInterrupt
            done[0] += 1
            return spec.run(p) if ctx is None else spec.run(p, ctx)

        fake = replace(spec, run=run, run_batch=None)
        monkeypatch.setattr(registry, "get", lambda name: fake if name == "demo"
                            else real_get(name))
    return arm


def test_interrupted_run_counts_what_it_did_not_reach(out, ctrl_c_after, capsys):
    execute(list(_sweep())[:10], _opts(out, backend="sequential"))  # 10 stored before
    ctrl_c_after(5)
    s = execute(_sweep(), _opts(out, backend="sequential", batch_cases=1, flush_every=1))
    assert s.interrupted
    assert (s.skipped, s.n_run, s.not_reached) == (10, 5, N - 15)
    assert len(stored_case_ids("demo", out / "results")) == 15  # nothing computed is lost
    print_summary(s, None)
    line = capsys.readouterr().out
    assert f"INTERRUPTED: {N - 15} case(s) of the sweep not reached" in line


def test_resume_after_interrupt_runs_exactly_the_rest(out, ctrl_c_after):
    ctrl_c_after(7)
    first = execute(_sweep(), _opts(out, backend="sequential", batch_cases=1, flush_every=1))
    assert first.interrupted and first.not_reached == N - 7
    ctrl_c_after(10**6)
    s = execute(_sweep(), _opts(out, backend="sequential"))
    assert not s.interrupted and (s.skipped, s.n_run) == (7, N - 7)
    assert s.not_reached == 0
    assert len(stored_case_ids("demo", out / "results")) == N


def test_duplicate_entries_are_not_counted_as_unreached(out, ctrl_c_after):
    study = Study("s", "demo", cases=[{"label": "a", "x": 1.0}, {"label": "b", "x": 1.0}],
                  grid={"x": {"start": 2.0, "stop": 3.0, "num": 4}})
    sweep = expand_all([study])
    ctrl_c_after(10**6)
    s = execute(sweep, _opts(out, backend="sequential"))
    assert s.n_run + s.duplicates == len(sweep) and s.not_reached == 0


def test_multirun_summary_names_unreached_cases():
    jobs = [dict(_job(code=130, n_run=5, interrupted=True, not_reached=12), num=0),
            dict(_job(code=0, n_run=3), num=1)]
    total = aggregate(jobs)
    assert total["not_reached"] == 12 and total["code"] == 130
    assert "12 case(s) not reached (interrupted)" in format_multirun(jobs, total)
