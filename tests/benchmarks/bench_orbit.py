"""Benchmark of the orbit-transfer solver (issue 4). Run as a script:

    python tests/benchmarks/bench_orbit.py [--quick] [--j2] [--case]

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
  model (eq. 4, the compiled kernel), 32 phases x 2 elements x 40 RK4 steps, over the
  one-worker vectorised call (what auto runs with one worker); ``..._over_one_worker`` is
  the mode with 2 workers over itself with 1 (the parallel pay-off, goal >= 1.5 on 2
  cores); ``kernel_over_numpy_one_thread_speedup``: the numpy map (NonlinearRK4) over the
  kernel, one thread; ``element_steps=<n>/threads_workers=2_over_vectorized``: the
  threads' break-even on smaller grids;
* ``orbit/j2/<case>/...``: J2 (``j2: true``) against the same case without it: J, task.run's
  time without and with the replay (also alone with ``--j2``);
* ``orbit/replay/<case>/compiled_over_numpy_speedup``: the replay check (scipy DOP853) with
  the compiled right-hand sides (tasks/orbit/replay.py) over the same with the numpy ones;
  ``orbit/case/nonlinear/N=32/steps=40/run_two_workers_over_one_worker``: a whole task.run
  of that case with 2 inner workers over 1 where processes may run (its references beside
  the solve in a side worker), ``run_two_threads_over_one_worker`` the same where only
  threads may run (auto picks the element maps' mode),
  ``run_segment_mode_threads_two_over_one_worker`` with segment_mode threads,
  ``case_slowdown_beside_a_busy_process`` the one-worker case's time while another process
  runs it too over its time alone, and the RK4 matrix build of its linearisation on 2
  threads over 1 (all also alone with ``--case``);
Cases include the nonlinear model (``nl_*``, started from the linear optimum as task.run
does) and the active limit at 0 -> 38 deg.
Needs casadi for the peer lines (pip install casadi); they are skipped without it.
"""

from __future__ import annotations

import math
import sys
import time
from pathlib import Path
from typing import Any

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


def _best(f: object, n: int) -> float:
    """Best wall time (s) of n calls of f()."""
    best = math.inf
    for _ in range(n):
        t0 = time.perf_counter()
        f()
        best = min(best, time.perf_counter() - t0)
    return best


def nonlinear_segments(reps: int) -> None:
    """Nonlinear element maps (32 phases x 2 elements, 40 RK4 steps, exact sensitivities)
    by the compiled kernel in every mode at 1 and 2 workers, over the one-worker
    vectorised call (what auto runs with one worker); the numpy map (NonlinearRK4, the
    kernel's reference) as the one-thread baseline; the thread hand-over cost, the
    threads' break-even grid size (AUTO_THREADS_MIN_STEPS) and the machine's own
    two-process ceiling."""
    import os
    import statistics

    from tasks.orbit.transcription import NonlinearRK4, derivative_block

    p = OrbitParams(model="nonlinear", n_phases=32, n_elements=2, rk4_steps=40)
    B = build_problem(p)
    nlp = B.nlp
    g = nlp.grid
    X, U = nlp.unpack(B.z_blend + 0.01)
    runs = [("vectorized", 1), ("threads", 1), ("threads", 2), ("processes", 1),
            ("processes", 2), ("sequential", 1)]
    integs = {r: ElementIntegrator(g, mode=r[0], n_jobs=r[1], prefer="processes")
              for r in runs}
    numpy_map = NonlinearRK4(g.ref_stage, g.cm_stage, g.hs, g.L_stage, g.model.ref.mu,
                             derivative_block(g.K, g.steps))
    t0 = time.perf_counter()
    integs[("vectorized", 1)](X, U, True)  # compiled, or loaded from numba's cache
    first = time.perf_counter() - t0
    for integ in integs.values():
        if integ._procs is not None:
            integ._procs.wait_started()  # workers up (until then chunks run in the caller)
        integ(X, U, True)  # warm-up (grid sent)
        integ(X, U, True)
    times = dict.fromkeys([*runs, ("numpy", 1)], math.inf)
    load0 = os.getloadavg()[0]
    for _ in range(reps):  # interleaved, best of reps: the machine may be shared
        for r, integ in integs.items():
            times[r] = min(times[r], _best(lambda integ=integ: integ(X, U, True), 5))
        times[("numpy", 1)] = min(times[("numpy", 1)],
                                  _best(lambda: numpy_map(X, U, True), 1))
    base = times[("vectorized", 1)]
    tag = "segments/nonlinear/N=32/steps=40"
    print(f"# {tag}: kernel, 1 worker {base * 1e3:.3f} ms per evaluation, numpy map "
          f"{times[('numpy', 1)] * 1e3:.2f} ms (best of {reps}; first call in this process "
          f"{first:.2f} s; load {load0:.2f} -> {os.getloadavg()[0]:.2f} on {os.cpu_count()} "
          "CPUs: above ~0.5 the 2-worker figures are low)")
    print(f"{tag}/kernel_over_numpy_one_thread_speedup: {times[('numpy', 1)] / base:.3g}")
    for (mode, w), t in times.items():
        if mode != "numpy":
            print(f"{tag}/{mode}/workers={w}_speedup: {base / t:.3g}")
    for mode in ("threads", "processes"):
        print(f"{tag}/{mode}/two_workers_over_one_worker: "
              f"{times[(mode, 1)] / times[(mode, 2)]:.3g}")
    one = min((t, m) for (m, w), t in times.items() if w == 1 and m not in ("sequential",
                                                                             "numpy"))
    two = min((t, m) for (m, w), t in times.items() if w == 2)
    print(f"# {tag}: best with 1 worker {one[1]} {one[0] * 1e3:.3f} ms, with 2 workers "
          f"{two[1]} {two[0] * 1e3:.3f} ms")
    print(f"{tag}/best_two_workers_over_best_one_worker: {one[0] / two[0]:.3g}")
    # the same pair over many single evaluations, interleaved: the median as well as the
    # best (a best-of favours whichever mode had the luckier scheduling)
    pair = {r: integs[r] for r in (("vectorized", 1), ("threads", 2))}
    samples: dict[tuple[str, int], list[float]] = {r: [] for r in pair}
    for _ in range(20 * reps):
        for r, integ in pair.items():
            t0 = time.perf_counter()
            integ(X, U, True)
            samples[r].append(time.perf_counter() - t0)
    med = {r: statistics.median(v) for r, v in samples.items()}
    print(f"# {tag}: {20 * reps} interleaved single evaluations each, median vectorized "
          f"{med[('vectorized', 1)] * 1e3:.3f} ms, threads x2 {med[('threads', 2)] * 1e3:.3f} ms")
    print(f"{tag}/threads/two_workers_over_vectorized_median: "
          f"{med[('vectorized', 1)] / med[('threads', 2)]:.3g}")
    thread_pair(integs[("vectorized", 1)], X, U, 20 * reps, tag)
    thread_break_even(reps)
    machine_ceiling(g, X, U, reps, tag)


def thread_pair(integ: ElementIntegrator, X: Any, U: Any, n: int, tag: str) -> None:
    """Where two threads lose: each half of the elements by the kernel alone, the same
    halves in two threads at once (each timing its own call), and the pair's wall time,
    medians of n. Equal halves alone and together mean no contention between the threads;
    the pair's wall over its slower half is the second thread's start."""
    import statistics
    from concurrent.futures import ThreadPoolExecutor

    import numpy as np

    from tasks.orbit.kernels import rk4_nonlinear_elements

    K = integ.grid.K
    Xe, Se = np.empty((K, 7)), np.empty((K, 7, 7 + 3 * integ.grid.p))
    halves = np.array_split(np.arange(K, dtype=np.int64), 2)

    def timed(idx: Any) -> float:
        t0 = time.perf_counter()
        rk4_nonlinear_elements(idx, X, U, *integ._stage, True, Xe, Se)
        return time.perf_counter() - t0

    alone = [statistics.median(timed(h) for _ in range(n)) for h in halves]
    ex = ThreadPoolExecutor(1)
    ex.submit(int).result()
    inside, walls = [], []
    for _ in range(n):
        t0 = time.perf_counter()
        f = ex.submit(timed, halves[1])
        a = timed(halves[0])
        b = f.result()
        walls.append(time.perf_counter() - t0)
        inside.append(max(a, b))
    ex.shutdown()
    slower = statistics.median(inside)
    wall = statistics.median(walls)
    print(f"# {tag}: halves alone {alone[0] * 1e3:.3f} / {alone[1] * 1e3:.3f} ms, the slower "
          f"in two threads {slower * 1e3:.3f} ms, the pair's wall {wall * 1e3:.3f} ms")
    print(f"{tag}/threads/half_in_two_threads_over_alone: {slower / max(alone):.3g}")
    print(f"{tag}/threads/pair_wall_over_slower_half: {wall / slower:.3g}")


def thread_break_even(reps: int) -> None:
    """Threads (2 workers) over one vectorised call on smaller nonlinear grids (K x steps
    element RK4 steps), and one hand-over to the segment thread pool: where threads start
    to pay (auto uses them from AUTO_THREADS_MIN_STEPS)."""
    from tasks.orbit.transcription import AUTO_THREADS_MIN_STEPS, _thread_pool

    ex = _thread_pool(1)
    hand = min(_best(lambda: ex.submit(int).result(), 200) for _ in range(reps))
    print(f"# segments/nonlinear: one hand-over to the segment thread pool {hand * 1e6:.1f} us;"
          f" auto runs threads from {AUTO_THREADS_MIN_STEPS} element steps")
    for N, steps in ((4, 8), (8, 8), (16, 8), (16, 16), (32, 16)):
        B = build_problem(OrbitParams(model="nonlinear", n_phases=N, n_elements=2,
                                      rk4_steps=steps))
        X, U = B.nlp.unpack(B.z_blend + 0.01)
        one = ElementIntegrator(B.nlp.grid, mode="vectorized")
        two = ElementIntegrator(B.nlp.grid, mode="threads", n_jobs=2)
        t1 = t2 = math.inf
        for _ in range(reps):
            t1 = min(t1, _best(lambda one=one, X=X, U=U: one(X, U, True), 20))
            t2 = min(t2, _best(lambda two=two, X=X, U=U: two(X, U, True), 20))
        print(f"segments/nonlinear/element_steps={2 * N * steps}/threads_workers=2_over_"
              f"vectorized: {t1 / t2:.3g}")


def _evaluations(grid_args: tuple, X: object, U: object, n: int) -> float:
    """Worker body of :func:`machine_ceiling`: wall time (s) per kernel evaluation of all
    elements, over n evaluations in a row (after one warm-up)."""
    import numpy as np

    from tasks.orbit.kernels import rk4_nonlinear_elements

    K = X.shape[0]
    Xe, Se = np.empty((K, 7)), np.empty((K, 7, 7 + 3 * U.shape[1]))
    idx = np.arange(K)
    rk4_nonlinear_elements(idx, X, U, *grid_args, True, Xe, Se)
    t0 = time.perf_counter()
    for _ in range(n):
        rk4_nonlinear_elements(idx, X, U, *grid_args, True, Xe, Se)
    return (time.perf_counter() - t0) / n


def machine_ceiling(grid: object, X: object, U: object, reps: int, tag: str) -> None:
    """The machine's own limit: the same work (n kernel evaluations in a row, ~0.1 s) in
    two worker processes at once against one alone, best of 3.
    ``machine_two_process_efficiency`` = alone / at once (1 on two free cores; shared
    caches, frequency and other jobs lower it); ``machine_two_process_ceiling`` = 2 x that,
    the most any 2-worker mode can gain over one worker here."""
    from joblib.externals.loky.process_executor import ProcessPoolExecutor

    args = (grid.ref_stage, grid.cm_stage, grid.hs, grid.L_stage, grid.model.ref.mu)
    n = 6 * reps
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
    print(f"# {tag}: one kernel evaluation in a worker process {alone * 1e3:.3f} ms alone, "
          f"{both * 1e3:.3f} ms with a second process doing the same ({n} in a row)")
    print(f"{tag}/machine_two_process_efficiency: {alone / both:.3g}")
    print(f"{tag}/machine_two_process_ceiling: {2 * alone / both:.3g}")


J2_CASES = {"nl_circ_tilt30": NL,
            "nl_ecc_tilt30_molniya": {**NL, "ref_a_m": 26570e3, "ref_e": 0.7, "rk4_steps": 64}}


def j2_cost(reps: int) -> None:
    """What J2 costs: each case of J2_CASES solved by task.run with and without ``j2``
    (medians of ``reps`` runs after a warm-up that compiles the kernels), with and without
    the replay (with J2 it flies both spacecraft in the inertial frame)."""
    from statistics import median

    from tasks.orbit.task import run

    for name, kw in J2_CASES.items():
        t: dict[tuple[bool, bool], float] = {}
        got = {}
        for j2 in (False, True):
            for check in (False, True):
                p = OrbitParams(**kw, j2=j2, nonlinear_check=check)
                r = run(p)
                times = []
                for _ in range(reps):
                    t0 = time.perf_counter()
                    r = run(p)
                    times.append(time.perf_counter() - t0)
                t[j2, check] = median(times)
                if check:
                    got[j2] = r.scalars
        tag = f"orbit/j2/{name}"
        print(f"# {tag}: J {got[False]['J_N2s']:.7g} -> {got[True]['J_N2s']:.7g} N^2 s with "
              f"J2, replay miss {got[True]['nonlinear_miss_m']:.3g} m; solve "
              f"{t[False, False]:.3f} -> {t[True, False]:.3f} s, with the replay "
              f"{t[False, True]:.3f} -> {t[True, True]:.3f} s (medians of {reps})")
        print(f"{tag}/J_j2_over_keplerian: {got[True]['J_N2s'] / got[False]['J_N2s']:.6f}")
        print(f"{tag}/solve_j2_over_keplerian: {t[True, False] / t[False, False]:.3g}")
        print(f"{tag}/run_with_replay_j2_over_keplerian: {t[True, True] / t[False, True]:.3g}")


REPLAY_CASES = {"circ_tilt30": {}, "ecc_tilt30": ECC,
                "nl_circ_N=32_steps=40": {**NL, "n_phases": 32, "n_elements": 2,
                                          "rk4_steps": 40},
                "nl_ecc_tilt30": {**NL, "ref_a_m": 26570e3, "ref_e": 0.7, "rk4_steps": 32}}


def _replay_numpy(p: OrbitParams, S: Any, grid: Any, U: Any) -> Any:
    """The replay of eq. 4 and its linearisation with the numpy right-hand sides
    (dynamics.nonlinear_rhs / linearised_rhs, thrust from transcription.lagrange_basis):
    the baseline of the compiled right-hand sides (task._replay, tasks/orbit/replay.py)."""
    import numpy as np
    from scipy.integrate import solve_ivp

    from tasks.orbit.dynamics import G0, linearised_rhs, ltv_to_time_velocity, nonlinear_rhs
    from tasks.orbit.transcription import lagrange_basis

    ref, model = S.ref, S.model
    x0 = ltv_to_time_velocity(ref, 0.0, S.x0) if p.model == "ltv" else S.x0
    y0 = np.r_[x0, 0.0, p.mass0_kg]
    y = np.r_[y0, y0]
    tb = model.time(grid.bounds)
    isp_g0 = p.isp_s * G0
    for k in range(grid.K):
        Uk, b0, hk = U[k], grid.bounds[k], grid.h_el[k]

        def f(t: float, yy: Any, Uk: Any = Uk, b0: float = b0, hk: float = hk) -> Any:
            out = np.empty(16)
            for j, rhs in ((0, nonlinear_rhs), (8, linearised_rhs)):
                st = yy[j:j + 8]
                s = st[6] if p.model == "ltv" else t
                u = lagrange_basis(grid.sig, 2.0 * (s - b0) / hk - 1.0) @ Uk
                out[j:j + 7] = rhs(ref, st[:7], u / st[7])
                out[j + 7] = -math.sqrt(u @ u) / isp_g0
            return out

        sol = solve_ivp(f, (tb[k], tb[k + 1]), y, method="DOP853", rtol=1e-10,
                        atol=1e-10 * float(np.max(S.xs[:3])))
        y = sol.y[:, -1]
    return [np.r_[y[:6], y[7]], np.r_[y[8:14], y[15]]]


def replay_cost(reps: int) -> None:
    """The replay check (DOP853 on eq. 4 and its linearisation, compiled right-hand sides,
    Hairer's DOP853 through scipy.integrate.ode) over the same replay with solve_ivp's
    DOP853 (compiled right-hand sides) and over it with the numpy right-hand sides, medians
    of ``reps`` interleaved runs on each case's optimal control; and how far apart they
    land."""
    from statistics import median

    import numpy as np

    from tasks.orbit import replay
    from tasks.orbit.task import _replay, _solve

    def solve_ivp_replay(*args: Any) -> Any:
        fly, replay._fly = replay._fly, replay.fly_solve_ivp
        try:
            return _replay(*args)
        finally:
            replay._fly = fly

    runs = (("compiled", _replay), ("solve_ivp", solve_ivp_replay), ("numpy", _replay_numpy))
    for name, kw in REPLAY_CASES.items():
        p = OrbitParams(**kw)
        B = build_problem(p)
        sol = _solve(p, B)
        assert sol is not None
        U = B.nlp.unpack(sol.br.z)[1]
        args = (p, B.setup, B.grid, U)
        got = {key: fn(*args) for key, fn in runs}  # (compiles on the first case)
        t: dict[str, list[float]] = {key: [] for key, _ in runs}
        for _ in range(reps):
            for key, fn in runs:
                t0 = time.perf_counter()
                fn(*args)
                t[key].append(time.perf_counter() - t0)
        m = {k: median(v) for k, v in t.items()}

        def apart(a: Any, b: Any) -> float:
            return max(float(np.max(np.abs(x[:3] - y[:3]))) for x, y in zip(a, b, strict=True))

        tag = f"orbit/replay/{name}"
        print(f"# {tag}: compiled {m['compiled'] * 1e3:.1f} ms, solve_ivp with the compiled "
              f"right-hand sides {m['solve_ivp'] * 1e3:.1f} ms, numpy {m['numpy'] * 1e3:.1f} "
              f"ms (medians of {reps}); final positions {apart(got['compiled'], got['numpy']):.2g}"
              f" m from the numpy replay's, {apart(got['compiled'], got['solve_ivp']):.2g} m "
              f"from solve_ivp's")
        print(f"{tag}/compiled_over_numpy_speedup: {m['numpy'] / m['compiled']:.3g}")
        print(f"{tag}/compiled_step_loop_over_solve_ivp_speedup: "
              f"{m['solve_ivp'] / m['compiled']:.3g}")


def whole_case(reps: int) -> None:
    """task.run of the nonlinear 32 x 2 x 40 case with 1 inner worker, with 2 where only
    threads may run (a case inside a pool worker: auto then picks the element maps' mode
    for the grid), with segment_mode threads on 2, and with 2 where processes are allowed
    (a case run in the main process: the references beside the solve in a warm side worker,
    tasks/orbit/aside.py); medians of ``reps`` interleaved runs. Also the RK4 matrix build
    of that grid's linearisation on 1 and 2 threads (RK4Matrices.build, as the linear
    models use it; on this circular orbit alike elements are built once) and the case's
    time in its parts (one worker)."""
    from statistics import median

    from tasks.orbit import aside
    from tasks.orbit import task as orbit_task
    from tasks.orbit.transcription import RK4Matrices

    p = OrbitParams(model="nonlinear", n_phases=32, n_elements=2, rk4_steps=40)
    g = build_problem(p).grid
    stage = (g.A_stage, g.g_stage, g.cm_stage, g.hs, g.L_stage)
    pt = p.model_copy(update={"segment_mode": "threads"})
    ctxs = {"one": (p, RunContext(inner_n_jobs=1)), "threads": (p, RunContext(inner_n_jobs=2)),
            "threads_forced": (pt, RunContext(inner_n_jobs=2)),
            "beside": (p, RunContext(inner_n_jobs=2, inner_prefer="processes"))}
    if not aside.warm(1, timeout_s=120.0):
        print("# the side worker did not start: 'beside' runs in place")
    for q, c in ctxs.values():
        orbit_task.run(q, c)  # warm-up (kernels compiled or loaded)
    from contextlib import nullcontext

    t: dict[str, list[float]] = {k: [] for k in (*ctxs, "build1", "build2")}
    n0 = aside.remote_pieces
    with threadpool_limits(1) if threadpool_limits is not None else nullcontext():
        for _ in range(reps):  # (task.run limits BLAS to one thread itself; so does this)
            for k, (q, c) in ctxs.items():
                t0 = time.perf_counter()
                orbit_task.run(q, c)
                t[k].append(time.perf_counter() - t0)
            for w in (1, 2):
                t0 = time.perf_counter()
                RK4Matrices.build(*stage, n_threads=w)
                t[f"build{w}"].append(time.perf_counter() - t0)
        parts = _case_parts(p, reps)
        slowdown = _busy_neighbour_slowdown(p, ctxs["one"][1], reps)
    m = {k: median(v) for k, v in t.items()}
    tag = "orbit/case/nonlinear/N=32/steps=40"
    auto = orbit_task.run(p, ctxs["threads"][1]).scalars["segment_mode_used"]
    print(f"# {tag}: task.run {m['one']:.3f} s with 1 inner worker, {m['threads']:.3f} s with "
          f"2 where only threads may run (auto: {auto}), "
          f"{m['threads_forced']:.3f} s with segment_mode threads on 2, "
          f"{m['beside']:.3f} s with 2 where processes may run (references "
          f"computed beside in {aside.remote_pieces - n0} of {reps} runs); RK4 matrix build "
          f"{m['build1'] * 1e3:.1f} / {m['build2'] * 1e3:.1f} ms (medians of {reps})")
    print(f"# {tag} parts (ms, one worker): " + ", ".join(f"{k} {v * 1e3:.1f}"
                                                          for k, v in parts.items()))
    print(f"# {tag}: one worker's case beside another process running the same cases takes "
          f"{slowdown:.3f}x as long as alone (this machine's two-vCPU penalty now, which bounds "
          f"any two-process gain by 2 / that)")
    print(f"{tag}/run_two_workers_over_one_worker: {m['one'] / m['beside']:.3g}")
    print(f"{tag}/case_slowdown_beside_a_busy_process: {slowdown:.3g}")
    print(f"{tag}/run_two_threads_over_one_worker: {m['one'] / m['threads']:.3g}")
    print(f"{tag}/run_segment_mode_threads_two_over_one_worker: "
          f"{m['one'] / m['threads_forced']:.3g}")
    print(f"{tag}/rk4_matrices_build_two_threads_over_one: {m['build1'] / m['build2']:.3g}")


def _busy_neighbour_slowdown(p: OrbitParams, ctx: RunContext, reps: int) -> float:
    """Median time of task.run(p) while another process runs the same case in a loop, over
    its median alone (each ``reps`` runs, one after the other)."""
    import subprocess
    from statistics import median

    from tasks.orbit import task as orbit_task

    def loop() -> float:
        out = []
        for _ in range(reps):
            t0 = time.perf_counter()
            orbit_task.run(p, ctx)
            out.append(time.perf_counter() - t0)
        return median(out)

    alone = loop()
    code = ("import sys; sys.path.insert(0, sys.argv[1]); from threadpoolctl import "
            "threadpool_limits; from tasks.orbit.task import OrbitParams, run; "
            f"p = OrbitParams.model_validate({p.model_dump()!r})\n"
            "with threadpool_limits(1):\n    while True: run(p)")
    child = subprocess.Popen([sys.executable, "-c", code, str(Path(__file__).parents[2])])
    try:
        time.sleep(3.0)  # its imports and first case
        busy = loop()
    finally:
        child.kill()
        child.wait()
    return busy / alone


def _case_parts(p: OrbitParams, reps: int) -> dict[str, float]:
    """Medians (s) of the parts of task.run on one worker, each timed alone in sequence."""
    from statistics import median

    from tasks.orbit import task as orbit_task

    t: dict[str, list[float]] = {}

    def timed(key: str, f: Any, *a: Any) -> Any:
        t0 = time.perf_counter()
        out = f(*a)
        t.setdefault(key, []).append(time.perf_counter() - t0)
        return out

    for _ in range(reps):
        B = timed("problem", orbit_task.build_problem, p)
        refs = timed("references (z_unc, U*)", orbit_task._references, p, B)
        sol = timed("solves (linear warm start, nonlinear)", orbit_task._solve, p, B, refs.z_unc)
        U = B.nlp.unpack(sol.br.z)[1]
        timed("replays", orbit_task._flown, p, B.setup, B.grid, U)
    return {k: median(v) for k, v in t.items()}


def main() -> None:
    quick = "--quick" in sys.argv
    if "--j2" in sys.argv:  # only what J2 costs
        j2_cost(3 if quick else 5)
        return
    if "--case" in sys.argv:  # only the replay and the whole-case figures
        replay_cost(5 if quick else 11)
        whole_case(5 if quick else 21)
        return
    try:
        import casadi  # noqa: F401
        have_peer = True
    except ImportError:
        have_peer = False
        print("# casadi not installed: peer lines skipped")
    nonlinear_segments(3 if quick else 10)
    j2_cost(3 if quick else 5)
    replay_cost(5 if quick else 11)
    whole_case(5 if quick else 21)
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
