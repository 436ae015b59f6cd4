"""Pipeline benchmarks (issue: pipeline core). Run: python tests/benchmarks/bench_pipeline.py

Prints `name: value` lines, all measured in this process:
(a) pipeline overhead per case on a 1000-case sweep of the cheapest case (scipy root on the
    simplified hydraulic system), recording on and off, as a ratio to the bare task calls,
    best of three interleaved rounds, in wall and in CPU time (``_cpu_`` lines: robust on a
    shared machine); with recordings on (target <= 2 ms per case) also including the
    writer's once-per-process import spread over the cases (``..._incl_import``: rerun's
    native module, ~10 ms; blueprints are built when first viewed, so a sweep imports no
    more, which ``rerun_package_imported_by_sweeps: 0`` checks); the cost of recordings
    alone (on minus off, per case) and on / off;
    the recording writer alone vs the former way (a RecordingStream per case, blueprint
    built and embedded per case), a ratio that holds on a loaded machine;
(b) memory of a process writing recordings: RSS after 200 and after 2,000 recordings of
    12-series cases (flat means no leak), and the .tmp-* files left behind (must be 0);
(c) parallel efficiency of 2 loky workers vs 1 on 200 heavier cases (small pseudo-time step),
    beside the machine's own ceiling: the same bare task calls in one process alone against
    two processes at once (two vCPUs that share a core cannot reach 1.0). In this process
    the pool's fork server starts inside the timed two-worker run (cold: it imports numpy,
    the pipeline and the task before the first worker forks); ``..._cli`` is the same
    comparison through ``python -m pipeline`` (sequential vs loky, the run time each
    prints), where the fork server is started at entry and imports while Hydra composes.
"""

from __future__ import annotations

import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))

import numpy as np  # noqa: E402

from pipeline import record  # noqa: E402
from pipeline.execute import ExecOptions, execute  # noqa: E402
from pipeline.sweep import Study, expand  # noqa: E402
from tasks import registry  # noqa: E402
from tasks.result import Series  # noqa: E402


def _opts(root: Path, **kw) -> ExecOptions:
    return ExecOptions(results_root=root / "results", recordings_root=root / "recordings",
                       progress=False, **kw)


def bare(cases) -> float:
    spec = registry.get(cases[0].task)
    t0 = time.perf_counter()
    for c in cases:
        spec.run(c.params)
    return time.perf_counter() - t0


def rss_mb() -> float:
    """Resident set size of this process, MB (Linux /proc)."""
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) / 1024.0
    return float("nan")


def recording_memory(root: Path, n: int = 2000) -> tuple[float, float, int]:
    """RSS (MB) after 200 and after n recordings of a 12-series case, and .tmp files left."""
    t = np.linspace(0.0, 1.0, 400)
    series = {f"g{i % 4}/s{i}": Series(t, np.c_[np.sin(i * t), np.cos(i * t)],
                                       ("m", "N", "rad")[i % 3], labels=("a", "b"))
              for i in range(12)}
    props = {"task": "bench", "label": "", "status": "ok", "message": ""}
    after_200 = 0.0
    for k in range(n):
        record.write_recording("bench", f"case{k:05d}", series, props, root=root)
        if k == 199:
            after_200 = rss_mb()
    return after_200, rss_mb(), len(list(root.rglob(".tmp-*")))


def stream_reference(cases, results, root: Path) -> float:
    """Seconds to write the same recordings the former way (reference for a loaded machine):
    one RecordingStream per case saving to a file with its blueprint built and embedded."""
    import rerun as rr

    t0 = time.perf_counter()
    for c, r in zip(cases, results, strict=True):
        path = root / f"{c.case_id}.rrd"
        rec = rr.RecordingStream(record.app_id(c.task), recording_id=c.case_id,
                                 send_properties=False)
        rec.save(path, default_blueprint=record.build_blueprint(r.series))
        rec.log("case", rr.TextDocument(f"task: {c.task}"), static=True)
        for name, s in r.series.items():
            idx = [rr.TimeColumn(s.axis, sequence=np.rint(s.x).astype(np.int64))
                   if s.axis != "t" else rr.TimeColumn("t", duration=s.x)]
            rec.send_columns(name, indexes=idx, columns=rr.Scalars.columns(scalars=s.values))
        rec.flush()
        rec.disconnect()
        del rec
    return time.perf_counter() - t0


def _bare_chunk(cases) -> float:  # noqa: ANN001 - module level, so a process can run it
    return bare(cases)


def machine_ceiling(cases) -> float:  # noqa: ANN001
    """Per-process efficiency the machine allows: the bare task calls of ``cases`` alone,
    over the same calls in each of two processes running at once (no pipeline involved;
    1.0 on two independent cores, lower where the two CPUs share a core or memory)."""
    from concurrent.futures import ProcessPoolExecutor

    with ProcessPoolExecutor(2) as ex:
        list(ex.map(_bare_chunk, [cases[:2], cases[:2]]))  # workers started and warm
        alone = min(ex.submit(_bare_chunk, cases).result() for _ in range(2))
        together = max(ex.map(_bare_chunk, [cases, cases]))
    return alone / together


def overheads(cases, rounds: int = 3) -> tuple[dict[str, float], dict[str, float], int]:  # noqa: ANN001
    """Wall and CPU times (s) of the bare task calls and of sequential runs with recordings
    off and on, each the best of ``rounds`` interleaved runs (a busy neighbour inflates
    single runs; CPU time much less so); ``on_first`` is this process's first run with
    recordings on, ``on`` the best later one; and the .tmp-* files left."""
    walls: dict[str, list[float]] = {"bare": [], "off": [], "on": [], "on_first": []}
    cpus: dict[str, list[float]] = {k: [] for k in walls}
    with tempfile.TemporaryDirectory() as d:
        for r in range(rounds):
            c0 = time.process_time()
            walls["bare"].append(bare(cases))
            cpus["bare"].append(time.process_time() - c0)
            for rec in (False, True):
                c0 = time.process_time()
                s = execute(cases, _opts(Path(d) / f"r{r}-{int(rec)}", backend="sequential",
                                         record=rec))
                key = ("on_first" if not walls["on_first"] else "on") if rec else "off"
                walls[key].append(s.wall_time_s)
                cpus[key].append(time.process_time() - c0)
        left = len(list(Path(d).rglob(".tmp-*")))
    return ({k: min(v) for k, v in walls.items()}, {k: min(v) for k, v in cpus.items()},
            left)


def main() -> None:
    cheap = expand(Study("bench", "hydraulic_relief", params={"solver": "newton_hybr"},
                         grid={"Q_u": {"start": -0.002, "stop": 0.005, "num": 1000}}))
    assert "rerun" not in sys.modules and "rerun_bindings" not in sys.modules
    c0, t0 = time.process_time(), time.perf_counter()
    record.warm()  # what the writer imports, once per process (a worker does it at start)
    t_import, c_import = time.perf_counter() - t0, time.process_time() - c0
    w, cpu, left = overheads(cheap)
    n = len(cheap)
    late = "rerun" in sys.modules  # rerun's Python package imported by the sweeps after all
    print(f"recording_import_once_per_process_s: {t_import:.3f}")
    print(f"rerun_package_imported_by_sweeps: {int(late)}")
    # once-per-process cost spread over the cases; if the sweeps imported rerun, the first
    # record-on run paid it: use that run
    w["incl"] = w["on_first"] if late else min(w["on"], w["on_first"]) + t_import
    cpu["incl"] = cpu["on_first"] if late else min(cpu["on"], cpu["on_first"]) + c_import
    w["on"], cpu["on"] = min(w["on"], w["on_first"]), min(cpu["on"], cpu["on_first"])
    print(f"cheap_case_bare_ms: {1e3 * w['bare'] / n:.3f}")
    for key, name in (("off", "off"), ("on", "on"), ("incl", "on_incl_import")):
        print(f"overhead_per_case_ms_record_{name}: {1e3 * (w[key] - w['bare']) / n:.3f}")
        print(f"overhead_per_case_cpu_ms_record_{name}: "
              f"{1e3 * (cpu[key] - cpu['bare']) / n:.3f}")
    print(f"pipeline_vs_bare_ratio_record_off: {w['off'] / w['bare']:.2f}")
    print(f"pipeline_vs_bare_ratio_record_on: {w['on'] / w['bare']:.2f}")
    print(f"recording_overhead_ms_per_case: {1e3 * (w['on'] - w['off']) / n:.3f}")
    print(f"recording_overhead_cpu_ms_per_case: {1e3 * (cpu['on'] - cpu['off']) / n:.3f}")
    print(f"pipeline_record_on_vs_off_ratio: {w['on'] / w['off']:.2f}")
    print(f"recording_tmp_files_left: {left}")
    sub = cheap[:200]
    results = [registry.get(c.task).run(c.params) for c in sub]
    with tempfile.TemporaryDirectory() as d:
        t0 = time.perf_counter()
        for c, r in zip(sub, results, strict=True):
            record.write_recording(c.task, c.case_id, r.series, {"task": c.task}, root=d)
        t_new = time.perf_counter() - t0
        t_ref = stream_reference(sub, results, Path(d))
    print(f"recording_write_ms_per_case: {1e3 * t_new / len(sub):.3f}")
    print(f"recording_stream_reference_ms_per_case: {1e3 * t_ref / len(sub):.3f}")
    print(f"recording_write_vs_stream_reference_ratio: {t_new / t_ref:.3f}")
    with tempfile.TemporaryDirectory() as d:
        m200, m2000, left = recording_memory(Path(d))
    print(f"recording_writer_rss_mb_after_200: {m200:.1f}")
    print(f"recording_writer_rss_mb_after_2000: {m2000:.1f}")
    print(f"recording_writer_rss_2000_vs_200_ratio: {m2000 / m200:.3f}")
    print(f"recording_memory_tmp_files_left: {left}")
    heavy = expand(Study("bench", "hydraulic_relief",
                         params={"solver": "pseudo_dynamic", "dt": 1.0e-4},
                         grid={"Q_u": {"start": -0.002, "stop": 0.005, "num": 200}}))
    with tempfile.TemporaryDirectory() as d:
        s1 = execute(heavy, _opts(Path(d) / "w1", backend="sequential", record=False))
        s2 = execute(heavy, _opts(Path(d) / "w2", backend="loky", n_jobs=2, record=False))
    print(f"heavy_case_ms: {1e3 * s1.wall_time_s / len(heavy):.2f}")
    print(f"speedup_2_workers_vs_1: {s1.wall_time_s / s2.wall_time_s:.2f}")
    eff = s1.wall_time_s / s2.wall_time_s / 2
    print(f"parallel_efficiency_2_workers: {eff:.2f}")
    ceiling = machine_ceiling(heavy[:40])
    print(f"machine_two_process_efficiency_ceiling: {ceiling:.2f}")
    print(f"parallel_efficiency_2_workers_vs_machine_ceiling: {eff / ceiling:.2f}")
    with tempfile.TemporaryDirectory() as d:
        cli = {w: cli_run_s(Path(d) / f"cli{w}", w, len(heavy)) for w in (1, 2)}
    (t1, busy1), (t2, busy2) = cli[1], cli[2]
    print(f"cli_run_1_worker_s: {t1:.1f}")
    print(f"cli_run_2_workers_s: {t2:.1f}")
    print(f"parallel_efficiency_2_workers_cli: {t1 / t2 / 2:.2f}")
    # where the rest goes: the workers' time in cases over 2 x the run (1.0: never idle,
    # i.e. no start-up or hand-over cost), and how much slower a case is with both busy
    print(f"worker_busy_fraction_cli_2_workers: {busy2 / (2 * t2):.3f}")
    print(f"case_time_2_workers_vs_1_cli: {busy2 / busy1:.3f}")


def cli_run_s(out: Path, workers: int, n: int) -> tuple[float, float]:
    """The run time (s) that ``python -m pipeline`` reports ("ran N case(s) in X s": its
    execute call, from the stored-status read to the last row stored) for the heavy cases
    with ``parallel=sequential`` (1 worker) or ``parallel=loky`` (2 workers): as a user
    runs it, the fork server started at entry, while Hydra composes the config; and the
    sum of the stored cases' wall times (s)."""
    import re
    import subprocess

    from pipeline.store import load_results

    par = ["parallel=sequential"] if workers == 1 else ["parallel=loky",
                                                       f"parallel.n_jobs={workers}"]
    cmd = [sys.executable, "-m", "pipeline", "task=hydraulic_relief",
           "task.solver=pseudo_dynamic", "task.dt=1e-4",
           f"+grid.Q_u={{start:-0.002,stop:0.005,num:{n}}}", *par, "record=false",
           "store_series=false", "progress=false", f"output_dir={out}"]
    res = subprocess.run(cmd, capture_output=True, text=True, check=True,
                         cwd=Path(__file__).resolve().parents[2])
    m = re.search(r"ran (\d+) case\(s\) in ([0-9.]+) s", res.stdout)
    assert m is not None and int(m.group(1)) == n, res.stdout + res.stderr
    walls = load_results("hydraulic_relief", out / "results", columns=["wall_time_s"])
    return float(m.group(2)), float(walls["wall_time_s"].sum())


if __name__ == "__main__":
    main()
