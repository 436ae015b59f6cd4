"""Benchmark of the orbit-transfer solver (issue 4). Run as a script:

    python tests/benchmarks/bench_orbit.py [--quick]

Prints ``name: ratio`` lines, all relative to a baseline measured in the same process
(default control_basis piecewise_linear; n_var = N * 2 * (7 + 3 * 2) NLP variables):
* ``orbit/<case>/N=<n>/wall_ours_over_ipopt``: our barrier method with its defaults
  (sqp_engine="newton": sparse KKT Newton steps; barrier_update="adaptive": Mehrotra
  predictor-corrector weights down to barrier_mu_final, then that subproblem) wall time
  over CasADi+IPOPT's solve time, same transcription and same start
  (``..._with_reference_solve`` adds the unconstrained solve task.run does first;
  ``..._incl_build`` adds CasADi's graph construction to IPOPT's side;
  ``cpu_ours_over_ipopt``: the same in CPU time of the process, steadier on a shared
  machine); ``J_ours_over_ipopt``: cost ratio (goal: 1 to 1e-3); the comment lines give
  our Newton steps and IPOPT's iterations;
* ``wall_<engine>_over_newton``: the same barrier method with a scipy SQP engine (SLSQP,
  trust-constr) solving the subproblems instead of our Newton steps;
* ``segments/K=<k>/<mode>_speedup``: one evaluation of all element maps with exact
  sensitivities, sequential loop time over the mode's time (threads/processes: 2 workers;
  rk4_matrices: the RK4 map as precomputed matrices);
* ``segments/nonlinear/N=32/steps=40/<mode>/workers=<w>_speedup``: the same on the nonlinear
  model (eq. 4), 32 phases x 2 elements x 40 RK4 steps, over the vectorised batch with one
  worker (``vectorized``, what auto runs with one worker); ``..._over_one_worker`` is the
  mode with 2 workers over itself with 1 (the parallel pay-off, goal >= 1.5 on 2 cores).
Cases include the nonlinear model (``nl_*``, started from the linear optimum as task.run
does) and the active limit at 0 -> 38 deg.
Needs casadi for the peer lines (pip install casadi); they are skipped without it.
"""

from __future__ import annotations

import math
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))

from tasks.orbit.barrier import barrier_solve, solve_subproblem  # noqa: E402
from tasks.orbit.task import OrbitParams, TransferProblem, build_problem  # noqa: E402
from tasks.orbit.transcription import ElementIntegrator, ShootingNLP  # noqa: E402
from tasks.result import RunContext  # noqa: E402

try:
    from threadpoolctl import threadpool_limits
except ImportError:  # pragma: no cover
    threadpool_limits = None

ECC = {"model": "ltv", "ref_a_m": 26570e3, "ref_e": 0.7, "rk4_steps": 16}
NL = {"model": "nonlinear"}
CASES = {"circ_tilt30": {}, "circ_tilt35_active": {"incl1_deg": 35.0},
         "circ_tilt38_active": {"incl1_deg": 38.0},
         "ecc_tilt30": ECC, "circ_init": {"start_kind": "point"},
         "nl_circ_tilt30": NL, "nl_circ_tilt35_active": {**NL, "incl1_deg": 35.0},
         "nl_ecc_tilt30": {**NL, "ref_a_m": 26570e3, "ref_e": 0.7, "rk4_steps": 32}}


def start(p: OrbitParams, B: TransferProblem) -> object:
    """The NLP start both solvers get: the blend guess, or on the nonlinear model the
    linear optimum of the same grid (task.run's warm start; not timed)."""
    if p.model != "nonlinear":
        return B.z_blend
    nlp = B.nlp
    lnlp = ShootingNLP(nlp.grid, ElementIntegrator(nlp.grid, linearised=True), nlp.x_init,
                       nlp.x_final, nlp.u_max, nlp.xs, ineq_scale=nlp.ineq_scale,
                       state_var_scale=nlp.state_var_scale)
    return barrier_solve(lnlp, B.z_blend, B.opt).z


def ours(p: OrbitParams) -> tuple[float, float, float, str, float, int]:
    """Wall times (s) of our barrier solve alone and with the task's unconstrained
    reference solve before it, J (N^2 s), status (as in task.run, without replay), the
    solve's CPU time (s, this process; steadier than wall time on a shared machine) and
    its Newton steps.

    The setup both solvers share (build_problem: grid, boundary states, scaled NLP) is
    not timed, as for IPOPT. Best of three runs (the machine may be shared).
    """
    best = (math.inf, math.inf, math.nan, "", math.inf)
    cpu, steps = math.inf, 0
    for _ in range(3):
        B = build_problem(p)
        nlp, opt = B.nlp, B.opt
        z0 = start(p, B)
        t0 = time.perf_counter()
        solve_subproblem(nlp, B.z_blend, 0.0, "none", opt)  # task.run's reference
        t1, c1 = time.perf_counter(), time.process_time()
        br = barrier_solve(nlp, z0, opt)
        t2, c2 = time.perf_counter(), time.process_time()
        cpu = min(cpu, c2 - c1)
        steps = br.n_inner
        if t2 - t1 < best[0]:
            best = (t2 - t1, t2 - t0, nlp.J_of(br.z), br.status, 0.0)
    return best[:4] + (cpu, steps)


def peer(p: OrbitParams) -> tuple[float, float, float, str, float, int]:
    """IPOPT solve and CasADi build wall times (s, best of three), J, status, the
    solve's CPU time (s, best of three) and IPOPT's iterations."""
    from tasks.orbit.peer import solve_ipopt

    best = None
    cpu = math.inf
    for _ in range(3):
        B = build_problem(p)
        r = solve_ipopt(B.nlp, start(p, B))
        cpu = min(cpu, float(r["solve_cpu_s"]))
        if best is None or r["solve_s"] < best["solve_s"]:
            best = r
    return (float(best["solve_s"]), float(best["build_s"]), float(best["J"]),
            str(best["status"]), cpu, int(best["iterations"]))


def segments(K: int, reps: int) -> None:
    p = OrbitParams(n_phases=K, n_elements=1, **ECC)
    times = {}
    for mode in ("sequential", "rk4_matrices", "vectorized", "threads", "processes"):
        B = build_problem(p, RunContext(inner_n_jobs=2, inner_prefer="processes"))
        nlp = B.nlp
        integ = ElementIntegrator(nlp.grid, mode=mode, n_jobs=2, prefer="processes")
        X, U = nlp.unpack(B.z_blend + 0.01)
        integ(X, U, True)  # warm-up (worker start)
        t0 = time.perf_counter()
        for _ in range(reps):
            integ(X, U, True)
        times[mode] = (time.perf_counter() - t0) / reps
    for mode in ("rk4_matrices", "vectorized", "threads", "processes"):
        print(f"segments/K={K}/{mode}_speedup: {times['sequential'] / times[mode]:.3g}")


def nonlinear_segments(reps: int) -> None:
    """Nonlinear element maps (32 phases x 2 elements, 40 RK4 steps) in every mode at 1 and
    2 workers, over the one-worker vectorised batch (processes: blocks of steps to the
    worker during the state pass; processes_elements: half the elements each); then the
    machine's own two-process ceiling and a CPU-bound estimate of the process mode."""
    import os

    p = OrbitParams(model="nonlinear", n_phases=32, n_elements=2, rk4_steps=40)
    B = build_problem(p)
    nlp = B.nlp
    X, U = nlp.unpack(B.z_blend + 0.01)
    runs = [("vectorized", 1), ("threads", 1), ("threads", 2), ("processes", 1),
            ("processes", 2), ("processes_elements", 2), ("sequential", 1)]
    integs = {r: ElementIntegrator(  # adaptive=False: always the mode's parallel path
        nlp.grid, mode=r[0].split("_")[0], n_jobs=r[1], prefer="processes",
        process_split="elements" if r[0].endswith("_elements") else "blocks",
        adaptive=False) for r in runs}
    times = dict.fromkeys(runs, math.inf)
    for integ in integs.values():
        for procs in [integ._procs, *(integ._chunk_procs or [])]:
            if procs is not None:
                procs.wait_started()  # workers up (until then blocks run in the caller)
        integ(X, U, True)  # warm-up (grid sent)
        integ(X, U, True)
    load0 = os.getloadavg()[0]
    for _ in range(reps):  # interleaved, best of reps: the machine may be shared
        for r, integ in integs.items():
            if r[0] == "sequential" and times[r] < math.inf:
                continue
            t0 = time.perf_counter()
            integ(X, U, True)
            times[r] = min(times[r], time.perf_counter() - t0)
    base = times[("vectorized", 1)]
    tag = "segments/nonlinear/N=32/steps=40"
    print(f"# {tag}: vectorized, 1 worker {base * 1e3:.2f} ms per evaluation (best of "
          f"{reps}; load {load0:.2f} -> {os.getloadavg()[0]:.2f} on {os.cpu_count()} CPUs: "
          "above ~0.5 the 2-worker figures are low)")
    for (mode, w), t in times.items():
        print(f"{tag}/{mode}/workers={w}_speedup: {base / t:.3g}")
    for mode in ("threads", "processes", "processes_elements"):
        t1 = times[(mode.split("_")[0], 1)]  # one worker: the same batch either split
        print(f"{tag}/{mode}/two_workers_over_one_worker: {t1 / times[(mode, 2)]:.3g}")
    one = min((t, m) for (m, w), t in times.items() if w == 1 and m != "sequential")
    two = min((t, m) for (m, w), t in times.items() if w == 2)
    print(f"# {tag}: best with 1 worker {one[1]} {one[0] * 1e3:.2f} ms, with 2 workers "
          f"{two[1]} {two[0] * 1e3:.2f} ms")
    print(f"{tag}/best_two_workers_over_best_one_worker: {one[0] / two[0]:.3g}")
    machine_ceiling(nlp.grid, X, U, reps, tag)
    cpu_bound(integs[("vectorized", 1)], integs[("processes", 2)], X, U, reps, tag)


def _evaluations(grid_args: tuple, X: object, U: object, n: int) -> float:
    """Worker body of :func:`machine_ceiling`: best wall time (s) of n evaluations."""
    from tasks.orbit.transcription import NonlinearRK4, _worker_setup

    _worker_setup()
    nm = NonlinearRK4(*grid_args)
    nm(X, U, True)
    best = math.inf
    for _ in range(n):
        t0 = time.perf_counter()
        nm(X, U, True)
        best = min(best, time.perf_counter() - t0)
    return best


def machine_ceiling(grid: object, X: object, U: object, reps: int, tag: str) -> None:
    """The machine's own limit: the same numpy work (one whole vectorised evaluation) in
    two worker processes at once against one alone. ``machine_two_process_efficiency``
    = alone / at once (1 on two free cores; shared caches, memory bandwidth, frequency
    and other jobs lower it); ``machine_two_process_ceiling`` = 2 x that, the most any
    2-worker mode can gain over one worker here."""
    from joblib.externals.loky.process_executor import ProcessPoolExecutor

    from tasks.orbit.transcription import derivative_block

    args = (grid.ref_stage, grid.cm_stage, grid.hs, grid.L_stage, grid.model.ref.mu,
            derivative_block(grid.K, grid.steps))
    n = 5 * reps
    ex = ProcessPoolExecutor(max_workers=2)
    try:
        [f.result() for f in [ex.submit(_evaluations, args, X, U, 2) for _ in range(2)]]
        alone, both = math.inf, math.inf
        for _ in range(3):
            alone = min(alone, ex.submit(_evaluations, args, X, U, n).result())
            pair = [f.result() for f in [ex.submit(_evaluations, args, X, U, n)
                                         for _ in range(2)]]
            both = min(both, max(pair))
    finally:
        ex.shutdown()
    print(f"# {tag}: one evaluation in a worker process {alone * 1e3:.2f} ms alone, "
          f"{both * 1e3:.2f} ms with a second process doing the same")
    print(f"{tag}/machine_two_process_efficiency: {alone / both:.3g}")
    print(f"{tag}/machine_two_process_ceiling: {2 * alone / both:.3g}")


def _cpu_s(pid: int) -> float:
    """CPU time (s, user + system) of process ``pid`` from /proc (Linux, 10 ms ticks)."""
    import os

    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def cpu_bound(one: ElementIntegrator, two: ElementIntegrator, X: object, U: object,
              reps: int, tag: str) -> None:
    """CPU time per evaluation of the caller and of the worker (processes, 2 workers)
    against the one-worker batch's: ``cpu_bound_estimate`` = one-worker CPU time over
    the larger of the two, what two free cores would give (an ESTIMATE from CPU times,
    not a wall-time measurement)."""
    from tasks.orbit.transcription import _EXECUTORS

    ex = _EXECUTORS.get(1)
    if ex is None or not Path("/proc/self/stat").exists():
        return
    pids = list(ex._processes)
    n = 20 * reps
    c0 = time.process_time()
    for _ in range(n):
        one(X, U, True)
    c_one = (time.process_time() - c0) / n
    w0, c0 = sum(_cpu_s(q) for q in pids), time.process_time()
    for _ in range(n):
        two(X, U, True)
    c_main = (time.process_time() - c0) / n
    c_work = (sum(_cpu_s(q) for q in pids) - w0) / n
    print(f"# {tag}: CPU per evaluation: one worker {c_one * 1e3:.2f} ms; processes with 2 "
          f"workers: caller {c_main * 1e3:.2f} ms, worker {c_work * 1e3:.2f} ms")
    print(f"{tag}/processes/workers=2_cpu_bound_estimate: {c_one / max(c_main, c_work):.3g}")


def main() -> None:
    quick = "--quick" in sys.argv
    try:
        import casadi  # noqa: F401
        have_peer = True
    except ImportError:
        have_peer = False
        print("# casadi not installed: peer lines skipped")
    nonlinear_segments(3 if quick else 10)
    for K, reps in ((64, 5), (256, 2)):
        segments(K, reps)
    for name, kw in CASES.items():
        for N in ((4, 8) if quick else (4, 8, 16, 32)):
            p = OrbitParams(**kw, n_phases=N, n_elements=2, nonlinear_check=False)
            tag = f"orbit/{name}/N={N}"
            print(f"# {tag}: {N * 2 * (7 + 3 * p.control_nodes)} NLP variables")
            n_var = N * 2 * (7 + 3 * p.control_nodes)
            res = {}
            for eng in ("newton", "slsqp", "trust-constr"):
                if eng != "newton" and p.model == "nonlinear":
                    continue  # the scipy engines are compared on the linear models
                if eng == "slsqp" and n_var > 600:
                    print(f"# {tag}: slsqp skipped ({n_var} variables: minutes per case)")
                    continue
                if eng != "newton" and quick and N > 4:
                    continue
                res[eng] = ours(p.model_copy(update={"sqp_engine": eng}))
                w, wt, J, st, _, nst = res[eng]
                print(f"# {tag}: ours[{eng}] {w:.3f} s ({wt:.3f} s with the reference solve) "
                      f"J={J:.8g} N^2 s ({st}, {nst} Newton/SQP steps)")
            w, wt, J, _, cpu, _ = res["newton"]
            for eng in ("slsqp", "trust-constr"):
                if eng in res:
                    print(f"{tag}/wall_{eng}_over_newton: {res[eng][0] / w:.3g}")
            if have_peer:
                ws, wb, Jp, sp, cpu_p, itp = peer(p)
                print(f"# {tag}: ipopt solve {ws:.3f} s + build {wb:.3f} s J={Jp:.8g} ({sp}, "
                      f"{itp} iterations)")
                print(f"{tag}/wall_ours_over_ipopt: {w / ws:.3g}")
                print(f"{tag}/cpu_ours_over_ipopt: {cpu / cpu_p:.3g}")
                print(f"{tag}/wall_ours_with_reference_solve_over_ipopt: {wt / ws:.3g}")
                print(f"{tag}/wall_ours_over_ipopt_incl_build: {w / (ws + wb):.3g}")
                print(f"{tag}/J_ours_over_ipopt: {J / Jp:.8f}")


if __name__ == "__main__":
    if threadpool_limits is not None:
        with threadpool_limits(1):
            main()
    else:
        main()
