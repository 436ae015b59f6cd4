"""Benchmarks of the hydraulic solvers (run as a script; prints `name: value` lines).

    python tests/benchmarks/bench_hydraulics.py [--quick]

1. Q_u grid of hydraulic_relief (201 cases, -3..7 l/s): pseudo-dynamic vs scipy brentq and
   scipy.optimize.root (hybr, lm): wall time and residual evaluations per case, as ratios.
2. run_batch (one numpy array) vs a per-case loop, on 10,000 Q_u cases; the per-case loop
   (sequential, and joblib loky with 2 workers) is timed on a subsample and scaled.
3. The valve map of hydraulic_circuit (20 x 21 x 11): success rate of each solver, mean
   residual evaluations where all succeed, and run_batch vs per-case (subsample, scaled).
All baselines run in the same process; no absolute time is asserted anywhere.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np
from joblib import Parallel, delayed

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))

from tasks.hydraulics.circuit import CircuitParams  # noqa: E402
from tasks.hydraulics.circuit import run as circuit_run  # noqa: E402
from tasks.hydraulics.circuit import run_batch as circuit_batch  # noqa: E402
from tasks.hydraulics.relief import ReliefParams, brentq_solve, run, run_batch  # noqa: E402


def line(name: str, value: float | str) -> None:
    print(f"{name}: {value:.4g}" if isinstance(value, float) else f"{name}: {value}",
          flush=True)


def timed(fn, *args):
    t = time.perf_counter()
    out = fn(*args)
    return out, time.perf_counter() - t


def bench_qu_grid() -> None:
    qs = np.linspace(-3e-3, 7e-3, 201)
    cost: dict[str, tuple[float, float]] = {}
    for solver in ("pseudo_dynamic", "pseudo_transient", "newton_hybr", "newton_lm"):
        ps = [ReliefParams(Q_u=float(q), solver=solver) for q in qs]
        rs, t = timed(lambda ps=ps: [run(p) for p in ps])
        assert all(r.status == "ok" for r in rs), solver
        cost[solver] = (t / len(ps), float(np.mean([r.nfev for r in rs])))
    ps = [ReliefParams(Q_u=float(q)) for q in qs]
    out, t = timed(lambda: [brentq_solve(p, xtol=1e-6) for p in ps])
    cost["brentq"] = (t / len(ps), float(np.mean([n for _, n in out])))
    for k, (tc, nf) in cost.items():
        line(f"qu_grid.{k}.time_per_case_s", tc)
        line(f"qu_grid.{k}.nfev_per_case", nf)
    pd_t, pd_n = cost["pseudo_dynamic"]
    for k in ("brentq", "newton_hybr", "newton_lm", "pseudo_transient"):
        line(f"qu_grid.pseudo_dynamic_vs_{k}.time_ratio", pd_t / cost[k][0])
        line(f"qu_grid.pseudo_dynamic_vs_{k}.nfev_ratio", pd_n / cost[k][1])


def bench_relief_batch(n: int, n_sub: int) -> None:
    qs = np.linspace(-3e-3, 7e-3, n)
    ps = [ReliefParams(Q_u=float(q)) for q in qs]
    rb, t_batch = timed(run_batch, ps)
    rng = np.random.default_rng(0)
    sub = [ps[i] for i in rng.choice(n, n_sub, replace=False)]
    _, t_loop = timed(lambda: [run(p) for p in sub])
    _, t_job = timed(lambda: Parallel(n_jobs=2, backend="loky")(delayed(run)(p) for p in sub))
    t_loop *= n / n_sub
    t_job *= n / n_sub
    line("relief_batch.cases", n)
    line("relief_batch.batch_time_s", t_batch)
    line("relief_batch.per_case_loop_time_s_scaled", t_loop)
    line("relief_batch.per_case_joblib2_time_s_scaled", t_job)
    line("relief_batch.speedup_vs_loop", t_loop / t_batch)
    line("relief_batch.speedup_vs_joblib2", t_job / t_batch)
    line("relief_batch.ok_fraction", float(np.mean([r.status == "ok" for r in rb])))


def valve_map(solver: str) -> list[CircuitParams]:
    return [CircuitParams(Q_n1=float(q), XSV=float(x), a_St=float(a), solver=solver)
            for q in np.linspace(1.25e-4, 2.5e-3, 20) for x in np.linspace(-5e-4, 5e-4, 21)
            for a in np.linspace(0.0, 1.0, 11)]


def bench_valve_map(n_sub: int) -> None:
    solvers = ("pseudo_dynamic", "pseudo_transient", "newton_hybr", "newton_lm")
    results = {}
    rng = np.random.default_rng(1)
    for s in solvers:
        ps = valve_map(s)
        rs, t_batch = timed(circuit_batch, ps)
        results[s] = rs
        sub = [ps[i] for i in rng.choice(len(ps), n_sub, replace=False)]
        _, t_loop = timed(lambda sub=sub: [circuit_run(p) for p in sub])
        t_loop *= len(ps) / n_sub
        ok = np.array([r.status == "ok" for r in rs])
        line(f"valve_map.{s}.cases", len(ps))
        line(f"valve_map.{s}.success_rate", float(ok.mean()))
        line(f"valve_map.{s}.batch_time_s", t_batch)
        line(f"valve_map.{s}.per_case_loop_time_s_scaled", t_loop)
        line(f"valve_map.{s}.speedup_vs_loop", t_loop / t_batch)
    all_ok = np.all([[r.status == "ok" for r in results[s]] for s in solvers], axis=0)
    line("valve_map.all_solvers_ok_fraction", float(all_ok.mean()))
    nfev = {s: np.array([r.nfev for r in results[s]], dtype=float) for s in solvers}
    njev = {s: np.array([r.scalars["njev"] for r in results[s]], dtype=float) for s in solvers}
    for s in solvers:
        line(f"valve_map.{s}.mean_nfev_where_all_ok", float(nfev[s][all_ok].mean()))
        line(f"valve_map.{s}.mean_njev_where_all_ok", float(njev[s][all_ok].mean()))
    for newton in ("newton_hybr", "newton_lm"):
        ok_n = np.array([r.status == "ok" for r in results[newton]])
        ok_p = np.array([r.status == "ok" for r in results["pseudo_transient"]])
        both = ok_n & ok_p
        ratio = nfev["pseudo_transient"][both] / nfev[newton][both]
        line(f"valve_map.pseudo_transient_vs_{newton}.mean_nfev_ratio",
             float(nfev["pseudo_transient"][both].mean() / nfev[newton][both].mean()))
        line(f"valve_map.pseudo_transient_vs_{newton}.max_case_nfev_ratio", float(ratio.max()))
    # the explicit method: failures explained by the step budget?
    pd = results["pseudo_dynamic"]
    bad = [r for r in pd if r.status != "ok"]
    line("valve_map.pseudo_dynamic.not_ok", len(bad))
    if bad:
        line("valve_map.pseudo_dynamic.not_ok_example", bad[0].message)
    line("valve_map.pseudo_dynamic.max_steps_used",
         float(max(r.iterations or 0 for r in pd)))


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true", help="smaller samples")
    ap.add_argument("--skip-map", action="store_true", help="skip the valve map part")
    a = ap.parse_args()
    bench_qu_grid()
    bench_relief_batch(10_000, 200 if a.quick else 1000)
    if not a.skip_map:
        bench_valve_map(20 if a.quick else 60)


if __name__ == "__main__":
    main()
