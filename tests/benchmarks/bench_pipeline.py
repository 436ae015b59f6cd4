"""Pipeline benchmarks (issue: pipeline core). Run: python tests/benchmarks/bench_pipeline.py

Prints `name: value` lines, all measured in this process:
(a) pipeline overhead per case on a 1000-case sweep of the cheapest case (scipy root on the
    simplified hydraulic system), recording on and off, as a ratio to the bare task calls,
    best of two interleaved rounds; with recordings on both in the process's first such run
    (``..._incl_import``: it pays the imports, rerun's for the blueprint, once per process)
    and in a later one (target <= 2 ms per case); the cost of recordings alone (on minus
    off, per case) and on / off;
    the recording writer alone vs the former way (a RecordingStream per case, blueprint
    built and embedded per case), a ratio that holds on a loaded machine;
(b) memory of a process writing recordings: RSS after 200 and after 2,000 recordings of
    12-series cases (flat means no leak), and the .tmp-* files left behind (must be 0);
(c) parallel efficiency of 2 loky workers vs 1 on 200 heavier cases (small pseudo-time step),
    beside the machine's own ceiling: the same bare task calls in one process alone against
    two processes at once (two vCPUs that share a core cannot reach 1.0).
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


def overheads(cases, rounds: int = 2) -> dict[str, float]:  # noqa: ANN001
    """Wall times (s) of the bare task calls and of sequential runs with recordings off and
    on, each the best of ``rounds`` interleaved runs (a busy neighbour inflates single
    runs); ``on_first`` is this process's first run with recordings on, which pays the
    once-per-process imports (the writer's rerun_bindings, rerun for the blueprint) and
    caches; ``tmp_left`` the .tmp-* files left."""
    walls: dict[str, list[float]] = {"bare": [], "off": [], "on": []}
    first = None
    with tempfile.TemporaryDirectory() as d:
        for r in range(rounds):
            walls["bare"].append(bare(cases))
            for rec in (False, True):
                s = execute(cases, _opts(Path(d) / f"r{r}-{int(rec)}", backend="sequential",
                                         record=rec))
                if rec and first is None:
                    first = s.wall_time_s
                else:
                    walls["on" if rec else "off"].append(s.wall_time_s)
        left = len(list(Path(d).rglob(".tmp-*")))
    out = {k: min(v) for k, v in walls.items()}
    return {**out, "on_first": first, "tmp_left": left}


def main() -> None:
    cheap = expand(Study("bench", "hydraulic_relief", params={"solver": "newton_hybr"},
                         grid={"Q_u": {"start": -0.002, "stop": 0.005, "num": 1000}}))
    assert "rerun" not in sys.modules and "rerun_bindings" not in sys.modules
    w = overheads(cheap)
    n = len(cheap)
    print(f"cheap_case_bare_ms: {1e3 * w['bare'] / n:.3f}")
    for key, name in (("off", "off"), ("on", "on"), ("on_first", "on_incl_import")):
        print(f"overhead_per_case_ms_record_{name}: {1e3 * (w[key] - w['bare']) / n:.3f}")
    print(f"pipeline_vs_bare_ratio_record_off: {w['off'] / w['bare']:.2f}")
    print(f"pipeline_vs_bare_ratio_record_on: {w['on'] / w['bare']:.2f}")
    print(f"recording_once_per_process_s: {w['on_first'] - w['on']:.3f}")
    print(f"recording_overhead_ms_per_case: {1e3 * (w['on'] - w['off']) / n:.3f}")
    print(f"pipeline_record_on_vs_off_ratio: {w['on'] / w['off']:.2f}")
    print(f"recording_tmp_files_left: {w['tmp_left']}")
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


if __name__ == "__main__":
    main()
