"""Case creation and batch assembly, the code before the rewrite vs now (issue 14, e2e
throughput). Run: python tests/benchmarks/bench_case_rows.py [--n 200000] [--rounds 3]

Prints `name: value` lines, all measured in this one process in CPU time
(``time.process_time``, best of ``--rounds`` interleaved rounds: robust on a shared
machine). ``before`` is the code of commit ``BASE`` (pipeline/sweep.py, store.py and
execute.py read with ``git show`` and loaded beside the current modules), ``now`` the
working tree; ratios are before / now (> 1: now is quicker):

(a) making the cases of the benchmark's 200,000-case ``hydraulic_relief`` Q_u grid the way
    ``execute`` does (``Sweep.iterate`` with a drop callback that keeps every case, the
    cases gathered in batches of 10,000, each let go of whole): us per case; the case ids
    and labels of both are asserted equal;
(b) preparing the sweep (``expand_all``: axis validation, cross-field checks of every
    point): us per case;
(c) ``BatchFinished.build`` of one 10,000-case batch of it (rows table, tidy series block),
    with the series stored and not, both with the garbage collector paused as
    ``execute.run_batch`` now builds a batch (``before_gc_on``: the code before as it ran,
    collector on; a batch's results are alive then, so collections walk them): us per
    case; rows and series tables asserted equal;
(d) the series block alone (``SeriesBlock``, collector paused): us per case.
"""

from __future__ import annotations

import argparse
import contextlib
import subprocess
import sys
import time
import types
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

BASE = "6a27404"  # the code before the case-creation / batch-assembly rewrite
Q = (-0.003, 0.007)  # m^3/s, the wide grid of bench_scale.py
BATCH = 10_000


def _load_base(name: str, **globals_: object) -> types.ModuleType:
    """pipeline/<name>.py at BASE as a module of its own (``globals_`` replace its names)."""
    src = subprocess.run(["git", "-C", str(ROOT), "show", f"{BASE}:pipeline/{name}.py"],
                         capture_output=True, text=True, check=True).stdout
    mod = types.ModuleType(f"_base_{name}")
    mod.__file__ = str(ROOT / "pipeline" / f"{name}.py")  # (paths relative to the repo)
    sys.modules[mod.__name__] = mod  # (dataclasses look their module up)
    exec(compile(src, f"{BASE}:pipeline/{name}.py", "exec"), mod.__dict__)  # noqa: S102
    for k, v in globals_.items():
        setattr(mod, k, v)
    return mod


def _best(fn, rounds: int) -> float:
    best = float("inf")
    for _ in range(rounds):
        t0 = time.process_time()
        fn()
        best = min(best, time.process_time() - t0)
    return best


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--n", type=int, default=200_000, help="cases of the grid")
    ap.add_argument("--rounds", type=int, default=3)
    a = ap.parse_args()
    from pipeline import execute as now_ex
    from pipeline import store as now_store
    from pipeline import sweep as now_sweep
    from tasks import registry
    from tasks.result import RunContext

    old_sweep = _load_base("sweep")
    old_store = _load_base("store")
    old_ex = _load_base("execute", store=old_store)
    n = a.n
    grid = {"Q_u": {"start": Q[0], "stop": Q[1], "num": n}}

    def study(mod):
        return mod.Study("bench", "hydraulic_relief", grid=grid)

    registry.get("hydraulic_relief")  # (the task's import, not timed)
    sweeps = {}

    def prepare(mod):
        def go():
            sweeps[mod] = mod.expand_all([study(mod)], max_cases=n)
        return go

    def make(mod):
        def go():  # as execute gathers them: batches of BATCH cases, each let go of whole
            batch: list = []
            for c in sweeps[mod].iterate(lambda cid, task, ver: False):
                batch.append(c)
                if len(batch) == BATCH:
                    batch = []
        return go

    t = {}
    for _ in range(a.rounds):  # interleaved: both see the same machine
        for key, mod in (("before", old_sweep), ("now", now_sweep)):
            t[("prep", key)] = min(t.get(("prep", key), 1e9), _best(prepare(mod), 1))
            t[("make", key)] = min(t.get(("make", key), 1e9), _best(make(mod), 1))
    got = [(c.case_id, c.label) for c in sweeps[now_sweep].iterate(lambda *x: False)]
    ref = [(c.case_id, c.label) for c in sweeps[old_sweep].iterate(lambda *x: False)]
    assert got == ref, "case ids or labels differ"
    for what, name in (("make", "make_cases"), ("prep", "prepare_sweep")):
        _report(name, t[(what, "before")], t[(what, "now")], n)

    # (c), (d): one batch of the sweep's cases, computed once
    cases = list(sweeps[now_sweep])[:BATCH]
    spec = registry.get("hydraulic_relief")
    results = spec.run_batch([c.params for c in cases], RunContext())
    started = time.time()
    reps = 3 * a.rounds  # (a batch builds in ~0.1 s: more rounds, interleaved)
    for series in (True, False):
        tag = "series_on" if series else "series_off"
        built = {}
        for _ in range(reps):
            for key, mod, pause in (("before", old_ex, True), ("now", now_ex, True),
                                    ("before_gc_on", old_ex, False)):
                opts = mod.ExecOptions(record=False, store_series=series, progress=False)

                def build(mod=mod, opts=opts, key=key, built=built, pause=pause):
                    # (paused as execute.run_batch builds a batch now; before_gc_on: as the
                    # code before did, the collector on)
                    with now_ex.paused_gc() if pause else contextlib.nullcontext():
                        built[key] = mod.BatchFinished.build(cases, results, started, 1e-4,
                                                             opts)
                t[(tag, key)] = min(t.get((tag, key), 1e9), _best(build, 1))
        old, new = built["before"], built["now"]
        assert new.rows.equals(old.rows), "rows differ"
        if series:
            assert new.series.table().equals(old.series.table()), "series differ"
        _report(f"batch_build_{tag}", t[(tag, "before")], t[(tag, "now")], BATCH)
        b = t[(tag, "before_gc_on")] * 1e6 / BATCH
        print(f"batch_build_{tag}_us_per_case_before_gc_on: {b:.2f}")
        print(f"batch_build_{tag}_before_gc_on_vs_now_ratio: "
              f"{t[(tag, 'before_gc_on')] / t[(tag, 'now')]:.3f}")
    items = [(c.case_id, started, r.series) for c, r in zip(cases, results, strict=True)]
    for _ in range(reps):
        for key, mod in (("before", old_store), ("now", now_store)):
            with now_ex.paused_gc():
                took = _best(lambda mod=mod: mod.SeriesBlock(items), 1)
            t[("block", key)] = min(t.get(("block", key), 1e9), took)
    _report("series_block", t[("block", "before")], t[("block", "now")], BATCH)


def _report(name: str, before: float, now: float, n: int) -> None:
    """us per case before and now, and their ratio."""
    b, w = before * 1e6 / n, now * 1e6 / n
    print(f"{name}_us_per_case_before: {b:.2f}")
    print(f"{name}_us_per_case_now: {w:.2f}")
    print(f"{name}_before_vs_now_ratio: {b / w:.3f}")


if __name__ == "__main__":
    main()
