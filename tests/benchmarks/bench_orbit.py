"""Benchmark of the orbit-transfer solver (issue 4). Run as a script:

    python tests/benchmarks/bench_orbit.py [--quick]

Prints ``name: ratio`` lines, all relative to a baseline measured in the same process
(default control_basis piecewise_linear; n_var = N * 2 * (7 + 3 * 2) NLP variables):
* ``orbit/<case>/N=<n>/wall_ours_over_ipopt``: our barrier method with its default
  engine (sqp_engine="newton": sparse KKT Newton steps) wall time over CasADi+IPOPT's
  solve time, same transcription and same start (``..._with_reference_solve`` adds the
  unconstrained solve task.run does first; ``..._incl_build`` adds CasADi's graph
  construction to IPOPT's side); ``J_ours_over_ipopt``: cost ratio (goal: 1 to 1e-3);
* ``wall_<engine>_over_newton``: the same barrier method with a scipy SQP engine (SLSQP,
  trust-constr) solving the subproblems instead of our Newton steps;
* ``segments/K=<k>/<mode>_speedup``: one evaluation of all element maps with exact
  sensitivities, sequential loop time over the mode's time (threads/processes: 2 workers;
  rk4_matrices: the RK4 map as precomputed matrices).
Needs casadi for the peer lines (pip install casadi); they are skipped without it.
"""

from __future__ import annotations

import math
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))

from tasks.orbit.barrier import barrier_solve, solve_subproblem  # noqa: E402
from tasks.orbit.task import OrbitParams, build_problem  # noqa: E402
from tasks.orbit.transcription import ElementIntegrator  # noqa: E402
from tasks.result import RunContext  # noqa: E402

try:
    from threadpoolctl import threadpool_limits
except ImportError:  # pragma: no cover
    threadpool_limits = None

ECC = {"model": "ltv", "ref_a_m": 26570e3, "ref_e": 0.7, "rk4_steps": 16}
CASES = {"circ_tilt30": {}, "circ_tilt35_active": {"incl1_deg": 35.0},
         "circ_tilt38_active": {"incl1_deg": 38.0},
         "ecc_tilt30": ECC, "circ_init": {"start_kind": "point"}}


def ours(p: OrbitParams) -> tuple[float, float, float, str]:
    """Wall times (s) of our barrier solve alone and with the task's unconstrained
    reference solve before it, J (N^2 s) and status (as in task.run, without replay).

    The setup both solvers share (build_problem: grid, boundary states, scaled NLP) is
    not timed, as for IPOPT. Best of three runs (the machine may be shared).
    """
    best = (math.inf, math.inf, math.nan, "")
    for _ in range(3):
        B = build_problem(p)
        nlp, opt = B["nlp"], B["opt"]
        t0 = time.perf_counter()
        solve_subproblem(nlp, B["z_blend"], 0.0, "none", opt)  # task.run's reference
        t1 = time.perf_counter()
        br = barrier_solve(nlp, B["z_blend"], opt)
        t2 = time.perf_counter()
        if t2 - t1 < best[0]:
            best = (t2 - t1, t2 - t0, nlp.J_of(br.z), br.status)
    return best


def peer(p: OrbitParams) -> tuple[float, float, float, str]:
    """IPOPT solve and CasADi build times (s, best of three), J and status."""
    from tasks.orbit.peer import solve_ipopt

    best = None
    for _ in range(3):
        B = build_problem(p)
        r = solve_ipopt(B["nlp"], B["z_blend"])
        if best is None or r["solve_s"] < best["solve_s"]:
            best = r
    return (float(best["solve_s"]), float(best["build_s"]), float(best["J"]),
            str(best["status"]))


def segments(K: int, reps: int) -> None:
    p = OrbitParams(n_phases=K, n_elements=1, **ECC)
    times = {}
    for mode in ("sequential", "rk4_matrices", "vectorized", "threads", "processes"):
        B = build_problem(p, RunContext(inner_n_jobs=2, inner_prefer="processes"))
        nlp = B["nlp"]
        integ = ElementIntegrator(nlp.grid, mode=mode, n_jobs=2, prefer="processes")
        X, U = nlp.unpack(B["z_blend"] + 0.01)
        integ(X, U, True)  # warm-up (worker start)
        t0 = time.perf_counter()
        for _ in range(reps):
            integ(X, U, True)
        times[mode] = (time.perf_counter() - t0) / reps
    for mode in ("rk4_matrices", "vectorized", "threads", "processes"):
        print(f"segments/K={K}/{mode}_speedup: {times['sequential'] / times[mode]:.3g}")


def main() -> None:
    quick = "--quick" in sys.argv
    try:
        import casadi  # noqa: F401
        have_peer = True
    except ImportError:
        have_peer = False
        print("# casadi not installed: peer lines skipped")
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
                if eng == "slsqp" and n_var > 600:
                    print(f"# {tag}: slsqp skipped ({n_var} variables: minutes per case)")
                    continue
                if eng != "newton" and quick and N > 4:
                    continue
                res[eng] = ours(p.model_copy(update={"sqp_engine": eng}))
                w, wt, J, st = res[eng]
                print(f"# {tag}: ours[{eng}] {w:.3f} s ({wt:.3f} s with the reference solve) "
                      f"J={J:.8g} N^2 s ({st})")
            w, wt, J, _ = res["newton"]
            for eng in ("slsqp", "trust-constr"):
                if eng in res:
                    print(f"{tag}/wall_{eng}_over_newton: {res[eng][0] / w:.3g}")
            if have_peer:
                ws, wb, Jp, sp = peer(p)
                print(f"# {tag}: ipopt solve {ws:.3f} s + build {wb:.3f} s J={Jp:.8g} ({sp})")
                print(f"{tag}/wall_ours_over_ipopt: {w / ws:.3g}")
                print(f"{tag}/wall_ours_with_reference_solve_over_ipopt: {wt / ws:.3g}")
                print(f"{tag}/wall_ours_over_ipopt_incl_build: {w / (ws + wb):.3g}")
                print(f"{tag}/J_ours_over_ipopt: {J / Jp:.8f}")


if __name__ == "__main__":
    if threadpool_limits is not None:
        with threadpool_limits(1):
            main()
    else:
        main()
