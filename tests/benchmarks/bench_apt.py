"""APT benchmarks (issue 5). Run: python tests/benchmarks/bench_apt.py

Prints `name: value` lines, each ratio measured against a baseline run in this process:
(a) apt_static: the vectorised run_batch over the 41 x 25 regulation grid vs a loop of run();
(b) apt_trolley: the plain-float ODE right-hand side vs the numpy-vectorised one (per call);
(c) apt_trolley: Radau (default) vs BDF and LSODA on the fig. 15-16 case (wall time, and the
    left-wheel load amplitude difference to a tight-tolerance reference).
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))

from tasks.apt import static as st  # noqa: E402
from tasks.apt.trolley import AptTrolleyParams, build_model, equilibrium, run  # noqa: E402


def _timed(f, repeat: int = 1) -> float:
    t0 = time.perf_counter()
    for _ in range(repeat):
        f()
    return (time.perf_counter() - t0) / repeat


def main() -> None:
    grid = [st.AptStaticParams(v=v, alpha_deg=a) for v in np.arange(0.0, 20.01, 0.5)
            for a in np.arange(0.0, 6.01, 0.25)]
    t_loop = _timed(lambda: [st.run(p) for p in grid])
    t_batch = _timed(lambda: st.run_batch(grid))
    print(f"static_grid_cases: {len(grid)}")
    print(f"static_loop_over_batch_ratio: {t_loop / t_batch:.2f}")

    p = AptTrolleyParams(profile="sine_left", sideslip_deg=0.0)
    m = build_model(p)
    q, m.u_end, _ = equilibrium(m)
    y = np.concatenate([q, np.full(9, 0.01), [0.0]])
    n = 2000
    t_vec = _timed(lambda: m.rhs(1.0, y), n)
    t_fast = _timed(lambda: m.rhs_fast(1.0, y), n)
    print(f"trolley_rhs_fast_us: {1e6 * t_fast:.1f}")
    print(f"trolley_rhs_vectorised_over_fast_ratio: {t_vec / t_fast:.2f}")

    short = {"profile": "sine_left", "sideslip_deg": 0.0, "t_settle": 3.0, "n_periods": 2}
    ref = run(AptTrolleyParams(rtol=1e-9, **short)).scalars["Fz_left_amp"]
    base = None
    for method in ("Radau", "BDF", "LSODA"):
        t0 = time.perf_counter()
        r = run(AptTrolleyParams(method=method, **short))
        dt = time.perf_counter() - t0
        base = base or dt
        err = abs(r.scalars["Fz_left_amp"] - ref) / ref
        print(f"trolley_{method.lower()}_over_radau_time_ratio: {dt / base:.2f}")
        print(f"trolley_{method.lower()}_Fz_amp_rel_error: {err:.2e}")


if __name__ == "__main__":
    main()
