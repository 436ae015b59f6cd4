"""Benchmark of the cam tasks: prints ``name: ratio`` lines, each a wall time divided by a
baseline measured in the same process (solve_ivp DOP853 on a linear oscillator covering the
same number of contact periods as one revolution at 176 rpm, without events).
``five_dof_lift_176rpm`` is the fig. 2 model over one lift event (its stiffest element, the
roller on its stem at ~11 kHz, sets the step)."""

from __future__ import annotations

import math
import time

import numpy as np
from scipy.integrate import solve_ivp

from tasks.cam.follower import CamFollowerParams, run_speed
from tasks.cam.indexing import CamIndexingParams
from tasks.cam.indexing import run as run_indexing


def _best(fn, repeat: int = 3) -> float:
    out = []
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        out.append(time.perf_counter() - t)
    return min(out)


def baseline() -> None:
    w = math.sqrt(1e7 / 0.383)
    solve_ivp(lambda t, z: [z[1], -w * w * z[0]], (0.0, 60 / 176), [1e-6, 0.0],
              method="DOP853", rtol=1e-7, atol=1e-12,
              t_eval=np.arange(0.0, 60 / 176, 5e-5), max_step=0.5 * 2 * math.pi / w)


def main() -> None:
    base = _best(baseline)
    p = CamFollowerParams()
    print(f"follower_rev_176rpm: {_best(lambda: run_speed(p, 176.0)) / base:.2f}")
    print(f"follower_lift_250rpm_jumps: {_best(lambda: run_speed(p, 250.0, True)) / base:.2f}")
    p5 = CamFollowerParams(model="five_dof_gap")
    print(f"five_dof_lift_176rpm: {_best(lambda: run_speed(p5, 176.0, True), 1) / base:.2f}")
    q = CamIndexingParams(n_cycles=1)
    print(f"indexing_cycle_1500rpm: {_best(lambda: run_indexing(q), 1) / base:.2f}")


if __name__ == "__main__":
    main()
