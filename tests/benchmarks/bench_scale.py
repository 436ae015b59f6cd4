"""Scale benchmarks (issue 14). Run: python tests/benchmarks/bench_scale.py [--quick] [--million]

Prints `name: value` lines. Each sweep size runs in a fresh child process (the pipeline as a
user runs it: expand the grid, skip stored cases, run, store; ``parallel=vectorized``
settings: sequential, batches of 10,000, ``record=false``); ratios compare figures measured
by this one script:

(a) peak RSS (VmHWM) of the sweep process, vectorised ``hydraulic_relief`` over a Q_u grid,
    200,000 cases vs 20,000 (target ratio <= 1.5); with ``--million`` also 1,000,000. Two
    grids: ``alike`` (Q_u 0.5-1.5 l/s, every case about the same work, so every 10,000-case
    batch is alike and the ratio shows what grows with the number of cases) and ``wide``
    (-3 to 7 l/s: 20,000 cases are two batches of average cases, 200,000 are twenty batches
    of which the heaviest sets the peak);
(b) end-to-end throughput of the 200,000-case wide sweep (child process start to last row
    stored), time series stored or not, as a fraction of the bare ``run_batch`` throughput on
    the same cases in the same batches, timed here as the pipeline runs a batch (garbage
    collector paused; ``bare_..._gc_on_s``: with it on, for comparison) (target >= 0.5);
    also with ``write_overlap=false`` (a batch computes only once the one before is
    written: less memory), and its peak RSS against the 20,000-case wide sweep's; the same
    in CPU time (the sweep's main thread, its critical path, and the whole process: less
    sensitive to a loaded machine than wall time);
(c) a no-op resume of 100,000 stored cases in 500 parts (the whole ``execute`` call, and the
    stored-status read alone; target < 2 s);
(d) ``load_results`` of 3 columns on those 100,000 rows in 500 parts, before and after
    ``compact`` (target < 0.5 s): the median of 5 reads in a row (``_first_``: the first).
    That store is made with ``compact_min_parts=null``: by default a run merges the parts
    of a dataset it leaves with 64 small parts or more at its end (with ``--million``:
    ``end_of_run_compact_1M_s``).

``--quick`` runs every step at 1/100 of the size (a smoke run: the figures mean nothing).
"""

from __future__ import annotations

import argparse
import contextlib
import os
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

BATCH = 10_000  # conf/parallel/vectorized.yaml batch_cases


WIDE = (-0.003, 0.007)  # m^3/s: backflow to cavitation; cases differ much in solver steps
NARROW = (0.0005, 0.0015)  # m^3/s: VLP open, cases alike (every batch the same work)


def _study(n: int, q: tuple[float, float] = WIDE):
    from pipeline.sweep import Study

    return Study("bench", "hydraulic_relief",
                 grid={"Q_u": {"start": q[0], "stop": q[1], "num": n}})


def _opts(root: Path, **kw):
    from pipeline.execute import ExecOptions

    base = dict(results_root=root / "results", recordings_root=root / "recordings",
                record=False, progress=False, backend="sequential", mode="vectorized",
                batch_cases=BATCH, n_jobs=1)
    return ExecOptions(**{**base, **kw})


def _vm_hwm_mb() -> float:
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith("VmHWM:"):
            return int(line.split()[1]) / 1024
    import resource

    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


def child(n: int, out: Path, store_series: bool, q: tuple[float, float],
          overlap: bool = True) -> None:
    """The sweep process: expand, run, store n cases; prints its peak RSS and counts."""
    from pipeline.execute import execute
    from pipeline.sweep import expand_all

    s = execute(expand_all([_study(n, q)], max_cases=max(n, 1)),
                _opts(out, store_series=store_series, write_overlap=overlap))
    print(f"peak_rss_mb: {_vm_hwm_mb():.1f}")
    print(f"n_run: {s.n_run}")
    print(f"main_thread_cpu_s: {time.thread_time():.3f}")  # (since the process started)
    print(f"process_cpu_s: {sum(os.times()[:2]):.3f}")  # every thread, user + system
    print(f"compact_s: {s.compact_s:.3f}")  # the end-of-run compaction (compact_min_parts)
    print(f"compacted: {sum(c.parts_before for c in s.compacted)} -> "
          f"{sum(c.parts_after for c in s.compacted)}")


CPU: dict[str, tuple[float, float]] = {}  # (main thread, process) CPU s of the last child
LAST: dict[str, str] = {}  # every figure the last child printed


def run_child(n: int, out: Path, store_series: bool = True,
              q: tuple[float, float] = WIDE, overlap: bool = True) -> tuple[float, float]:
    """(peak RSS MB, wall s from process start to exit) of a fresh sweep process; its CPU
    times go to ``CPU["last"]``."""
    t0 = time.perf_counter()
    r = subprocess.run([sys.executable, __file__, "--child", str(n), "--out", str(out),
                        "--series", str(int(store_series)), "--q", str(q[0]), str(q[1]),
                        "--overlap", str(int(overlap))],
                       capture_output=True, text=True,
                       cwd=ROOT, check=False)
    wall = time.perf_counter() - t0
    if r.returncode:
        raise SystemExit(f"child sweep of {n} cases failed:\n{r.stderr}")
    vals = dict(line.split(": ") for line in r.stdout.splitlines() if ": " in line)
    assert int(vals["n_run"]) == n, vals
    CPU["last"] = (float(vals["main_thread_cpu_s"]), float(vals["process_cpu_s"]))
    LAST.clear()
    LAST.update(vals)
    return float(vals["peak_rss_mb"]), wall


def bare_batches(n: int, q: tuple[float, float] = WIDE, pause_gc: bool = True) -> float:
    """Seconds of the task's run_batch alone on the sweep's cases, in the sweep's batches;
    with ``pause_gc`` as the pipeline runs a batch (garbage collector paused, see
    ``pipeline.execute.paused_gc``), else with the collector as it is."""
    from pipeline.execute import paused_gc
    from pipeline.sweep import expand_all
    from tasks import registry
    from tasks.result import RunContext

    spec = registry.get("hydraulic_relief")
    params = [c.params for c in expand_all([_study(n, q)], max_cases=max(n, 1))]
    t = cpu = 0.0
    for i in range(0, n, BATCH):
        with paused_gc() if pause_gc else contextlib.nullcontext():
            t0, c0 = time.perf_counter(), time.thread_time()
            spec.run_batch(params[i:i + BATCH], RunContext())  # type: ignore[misc]
            t += time.perf_counter() - t0
            cpu += time.thread_time() - c0
    CPU["bare"] = (cpu, cpu)
    return t


READS = 5  # load_results is timed this many times in a row; the median is reported


def _timed_reads(read: Callable[[], Any]) -> tuple[tuple[float, float], Any]:
    """(first, median of READS) seconds of ``read()``, and its last result."""
    times, got = [], None
    for _ in range(READS):
        t0 = time.perf_counter()
        got = read()
        times.append(time.perf_counter() - t0)
    return (times[0], statistics.median(times)), got


def resume_and_reads(n: int, parts: int, tmp: Path) -> None:
    """(c) and (d) on n stored cases in ``parts`` part files."""
    from pipeline import compact, store
    from pipeline.execute import execute
    from pipeline.sweep import expand_all

    out = tmp / "stored"
    per = max(1, n // parts)  # one part per batch
    s = execute(expand_all([_study(n)], max_cases=n),  # (left in 500 parts: measured so)
                _opts(out, batch_cases=per, flush_every=per, store_series=False,
                      compact_min_parts=None))
    assert s.n_run == n
    root = out / "results"
    got = len(list(root.rglob("part-*.parquet")))
    print(f"stored_cases: {n}")
    print(f"stored_parts: {got}")
    t0 = time.perf_counter()
    s = execute(expand_all([_study(n)], max_cases=n), _opts(out, store_series=False))
    t_resume = time.perf_counter() - t0
    assert s.n_run == 0 and s.skipped == n
    t0 = time.perf_counter()
    st = store.stored_status("hydraulic_relief", root, "2")
    t_status = time.perf_counter() - t0
    assert len(st) == n
    cols = ["Q_u", "p_C1", "status"]
    t_before, df = _timed_reads(lambda: store.load_results("hydraulic_relief", root,
                                                           columns=cols))
    assert len(df) == n
    t0 = time.perf_counter()
    compact.compact(root, "hydraulic_relief")
    t_compact = time.perf_counter() - t0
    t_after, df2 = _timed_reads(lambda: store.load_results("hydraulic_relief", root,
                                                          columns=cols))
    assert df2.equals(df)
    t0 = time.perf_counter()
    s = execute(expand_all([_study(n)], max_cases=n), _opts(out, store_series=False))
    t_resume_after = time.perf_counter() - t0
    assert s.skipped == n
    k = _k(n)
    print(f"noop_resume_{k}_s: {t_resume:.3f}")
    print(f"resume_stored_status_{k}_{got}parts_s: {t_status:.3f}")
    print(f"load_results_3cols_{k}_{got}parts_first_s: {t_before[0]:.3f}")
    print(f"load_results_3cols_{k}_{got}parts_s: {t_before[1]:.3f}")  # median of READS
    print(f"compact_{k}_{got}parts_s: {t_compact:.3f}")
    print(f"parts_after_compact: {len(list(root.rglob('part-*.parquet')))}")
    print(f"load_results_3cols_{k}_after_compact_s: {t_after[1]:.3f}")
    print(f"noop_resume_{k}_after_compact_s: {t_resume_after:.3f}")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true", help="1/100 of the sizes (smoke run)")
    ap.add_argument("--million", action="store_true", help="also 1,000,000 cases")
    ap.add_argument("--child", type=int, help=argparse.SUPPRESS)
    ap.add_argument("--out", type=Path, help=argparse.SUPPRESS)
    ap.add_argument("--series", type=int, default=1, help=argparse.SUPPRESS)
    ap.add_argument("--q", type=float, nargs=2, default=WIDE, help=argparse.SUPPRESS)
    ap.add_argument("--overlap", type=int, default=1, help=argparse.SUPPRESS)
    a = ap.parse_args()
    if a.child is not None:
        child(a.child, a.out, bool(a.series), tuple(a.q), bool(a.overlap))
        return
    scale = 100 if a.quick else 1
    small, big, stored = 20_000 // scale, 200_000 // scale, 100_000 // scale
    with tempfile.TemporaryDirectory(prefix="scale-bench-") as d:
        tmp = Path(d)
        for name, q in (("alike", NARROW), ("wide", WIDE)):
            rss_small, _ = run_child(small, tmp / "small", q=q)
            rss_big, wall_big = run_child(big, tmp / "big", q=q)
            cpu_big = CPU["last"]
            shutil_rm(tmp / "small")
            shutil_rm(tmp / "big")
            print(f"peak_rss_mb_{_k(small)}_{name}: {rss_small:.1f}")
            print(f"peak_rss_mb_{_k(big)}_{name}: {rss_big:.1f}")
            print(f"peak_rss_{_k(big)}_vs_{_k(small)}_{name}_ratio: {rss_big / rss_small:.3f}")
            if name == "alike":
                rss_alike = rss_small
        # throughput: the wide grid, with and without the time series stored
        t_bare = bare_batches(big)  # as the pipeline runs a batch: the fair reference
        cpu_bare = CPU["bare"][0]
        print(f"bare_run_batch_{_k(big)}_s: {t_bare:.2f}")
        print(f"bare_run_batch_{_k(big)}_cpu_s: {cpu_bare:.2f}")
        print(f"bare_run_batch_{_k(big)}_gc_on_s: {bare_batches(big, pause_gc=False):.2f}")
        print(f"e2e_{_k(big)}_series_on_s: {wall_big:.2f}")
        print(f"e2e_vs_bare_throughput_ratio_series_on: {t_bare / wall_big:.3f}")
        _, wall_off = run_child(big, tmp / "big", store_series=False)
        cpu_off = CPU["last"]
        shutil_rm(tmp / "big")
        print(f"e2e_{_k(big)}_series_off_s: {wall_off:.2f}")
        print(f"e2e_vs_bare_throughput_ratio_series_off: {t_bare / wall_off:.3f}")
        # CPU time (less sensitive to a loaded machine): the sweep's main thread (the
        # critical path: process start, expansion, batches, rows; the writer thread has
        # the other core) and the whole process, against the bare batches' CPU time
        for tag, (main_cpu, proc_cpu) in (("series_on", cpu_big), ("series_off", cpu_off)):
            print(f"e2e_{_k(big)}_{tag}_main_thread_cpu_s: {main_cpu:.2f}")
            print(f"e2e_{_k(big)}_{tag}_process_cpu_s: {proc_cpu:.2f}")
            print(f"e2e_vs_bare_main_thread_cpu_ratio_{tag}: {cpu_bare / main_cpu:.3f}")
        rss_ov, wall_ov = run_child(big, tmp / "big", overlap=False)  # write_overlap=false
        shutil_rm(tmp / "big")
        print(f"e2e_{_k(big)}_series_on_no_overlap_s: {wall_ov:.2f}")
        print(f"e2e_vs_bare_throughput_ratio_series_on_no_overlap: {t_bare / wall_ov:.3f}")
        print(f"peak_rss_{_k(big)}_no_overlap_vs_{_k(small)}_wide_ratio: "
              f"{rss_ov / rss_small:.3f}")
        if a.million:
            n = 1_000_000 // scale
            rss_m, wall_m = run_child(n, tmp / "million", q=NARROW)
            print(f"peak_rss_mb_{_k(n)}_alike: {rss_m:.1f}")
            print(f"peak_rss_{_k(n)}_vs_{_k(small)}_alike_ratio: {rss_m / rss_alike:.3f}")
            print(f"e2e_{_k(n)}_s: {wall_m:.2f}")
            print(f"# {_k(n)}: parts {LAST['compacted']} merged at the end of the run")
            print(f"end_of_run_compact_{_k(n)}_s: {float(LAST['compact_s']):.2f}")
            shutil_rm(tmp / "million")
        resume_and_reads(stored, 500 // (5 if a.quick else 1), tmp)


def _k(n: int) -> str:
    return f"{n // 1000}k" if n >= 1000 and n % 1000 == 0 else str(n)


def shutil_rm(p: Path) -> None:
    import shutil

    shutil.rmtree(p, ignore_errors=True)


if __name__ == "__main__":
    main()
