"""Pipeline benchmarks (issue: pipeline core). Run: python tests/benchmarks/bench_pipeline.py

Prints `name: value` lines, all measured in this process:
(a) pipeline overhead per case on a 1000-case sweep of the cheapest case (scipy root on the
    simplified hydraulic system), recording on and off, as a ratio to the bare task calls;
(b) parallel efficiency of 2 loky workers vs 1 on 200 heavier cases (small pseudo-time step).
"""

from __future__ import annotations

import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))

from pipeline.execute import ExecOptions, execute  # noqa: E402
from pipeline.sweep import Study, expand  # noqa: E402
from tasks import registry  # noqa: E402


def _opts(root: Path, **kw) -> ExecOptions:
    return ExecOptions(results_root=root / "results", recordings_root=root / "recordings",
                       progress=False, **kw)


def bare(cases) -> float:
    spec = registry.get(cases[0].task)
    t0 = time.perf_counter()
    for c in cases:
        spec.run(c.params)
    return time.perf_counter() - t0


def main() -> None:
    cheap = expand(Study("bench", "hydraulic_relief", params={"solver": "newton_hybr"},
                         grid={"Q_u": {"start": -0.002, "stop": 0.005, "num": 1000}}))
    t_bare = bare(cheap)
    print(f"cheap_case_bare_ms: {1e3 * t_bare / len(cheap):.3f}")
    with tempfile.TemporaryDirectory() as d:
        for rec in (False, True):
            root = Path(d) / f"rec{int(rec)}"
            s = execute(cheap, _opts(root, backend="sequential", record=rec))
            per = (s.wall_time_s - t_bare) / len(cheap)
            print(f"overhead_per_case_ms_record_{'on' if rec else 'off'}: {1e3 * per:.3f}")
            print(f"pipeline_vs_bare_ratio_record_{'on' if rec else 'off'}: "
                  f"{s.wall_time_s / t_bare:.2f}")
    heavy = expand(Study("bench", "hydraulic_relief",
                         params={"solver": "pseudo_dynamic", "dt": 1.0e-4},
                         grid={"Q_u": {"start": -0.002, "stop": 0.005, "num": 200}}))
    with tempfile.TemporaryDirectory() as d:
        s1 = execute(heavy, _opts(Path(d) / "w1", backend="sequential", record=False))
        s2 = execute(heavy, _opts(Path(d) / "w2", backend="loky", n_jobs=2, record=False))
    print(f"heavy_case_ms: {1e3 * s1.wall_time_s / len(heavy):.2f}")
    print(f"speedup_2_workers_vs_1: {s1.wall_time_s / s2.wall_time_s:.2f}")
    print(f"parallel_efficiency_2_workers: {s1.wall_time_s / s2.wall_time_s / 2:.2f}")


if __name__ == "__main__":
    main()
