"""Peer solver: the same multiple-shooting transcription in CasADi, solved by IPOPT.

Only imported on request (benchmark, ``nlp_solver="ipopt_peer"``); needs the optional
``casadi`` package (pyproject extra ``peer``). Same variables (element start states incl.
mass, nodal thrusts of the same control basis), same fixed-step RK4 with the same stage
data (linear models, or eq. 4 for model nonlinear), same quadrature of J, same boundary
conditions; the thrust limit enters IPOPT as the inequality |u|^2 / U_MAX^2 <= 1 at every
control node (IPOPT's own primal-dual barrier), which with piecewise-linear controls
bounds the thrust at every instant."""

from __future__ import annotations

import time

import numpy as np

from tasks.orbit.transcription import Grid, ShootingNLP

_C_RK = (0.0, 0.5, 0.5, 1.0)
_W_RK = (1.0 / 6.0, 1.0 / 3.0, 1.0 / 3.0, 1.0 / 6.0)


def _rhs(ca, g: Grid, x, u, k: int, st: int, q: int):  # noqa: ANN001, ANN202
    """d[r, v, m]/ds at stage (k, st, q) of the grid: the linear model's A, gain and mass
    flow, or eq. 4 with the cancellation-free relative gravity of dynamics.py."""
    cm = float(g.cm_stage[k, st, q])
    if g.ref_stage is not None:
        mu = g.model.ref.mu
        r0, thd, thdd = (float(v) for v in g.ref_stage[k, st, q])
        qq = (2.0 * r0 * x[0] + ca.sumsqr(x[:3])) / r0**2
        s = ca.expm1(-1.5 * ca.log1p(qq))
        kk = -mu / r0**3
        acc = ca.vertcat(
            2 * thd * x[4] + thdd * x[1] + thd**2 * x[0] + kk * (x[0] + s * (r0 + x[0])),
            -2 * thd * x[3] - thdd * x[0] + thd**2 * x[1] + kk * (1 + s) * x[1],
            kk * (1 + s) * x[2]) + u / x[6]
    else:
        acc = (ca.mtimes(ca.DM(g.A_stage[k, st, q]), x[:6])
               + float(g.g_stage[k, st, q]) * u / x[6])
    return ca.vertcat(x[3:6], acc, -cm * ca.sqrt(ca.sumsqr(u) + 1e-30))


def _element_ends(ca, g: Grid, X: list, U: list) -> list:  # noqa: ANN001
    """The same fixed-step RK4 as ours from each element's start state, as CasADi graphs."""
    ends = []
    for k in range(g.K):
        x = X[k]
        h = float(g.hs[k])
        for st in range(g.steps):
            ks = []
            for q in range(4):
                xq = x if q == 0 else x + _C_RK[q] * h * ks[-1]
                Lq = g.L_stage[st, q]
                u = sum(float(Lq[j]) * U[k][j] for j in range(g.p))
                ks.append(_rhs(ca, g, xq, u, k, st, q))
            x = x + h * sum(w * kk for w, kk in zip(_W_RK, ks, strict=True))
        ends.append(x)
    return ends


def solve_ipopt(nlp: ShootingNLP, z0: np.ndarray, tol: float = 1e-10,
                max_iter: int = 3000) -> dict[str, float | str | np.ndarray]:
    """Solve ``nlp`` (our scaled layout, beta = nlp.state_var_scale) with CasADi + IPOPT.

    Returns z (same layout as ours), J (N^2 s), status, iterations, build and solve wall
    times (s) and the solve's CPU time (s, this process).
    """
    import casadi as ca

    t0 = time.perf_counter()
    g: Grid = nlp.grid
    K, p = g.K, g.p
    z = ca.SX.sym("z", nlp.n)
    zx = nlp.zx
    X = [z[7 * k:7 * k + 7] * zx for k in range(K)]
    us = nlp.us.reshape(K, p)
    U = [[z[nlp.nX + 3 * (k * p + j):nlp.nX + 3 * (k * p + j) + 3] * us[k, j]
          for j in range(p)] for k in range(K)]
    ends = _element_ends(ca, g, X, U)
    xs = ca.DM(nlp.xs)
    eqs = [(X[0] - ca.DM(nlp.x_init)) / xs]
    for k in range(K - 1):
        eqs.append((ends[k] - X[k + 1]) / xs)
    eqs.append((ends[-1][:6] - ca.DM(nlp.x_final)) / xs[:6])
    v = z[nlp.nX:]
    # F = sum_k sum_ij Qs_kij v_ki . v_kj (the same quadrature as ours)
    F = 0
    for k in range(K):
        for i in range(p):
            vi = v[3 * (k * p + i):3 * (k * p + i) + 3]
            F += float(nlp.Qs[k, i, i]) * ca.sumsqr(vi)
            for j in range(i + 1, p):
                if nlp.Qs[k, i, j] != 0.0:
                    vj = v[3 * (k * p + j):3 * (k * p + j) + 3]
                    F += 2.0 * float(nlp.Qs[k, i, j]) * ca.dot(vi, vj)
    r = nlp.r
    ineq = [r[i] * ca.sumsqr(v[3 * i:3 * i + 3]) for i in range(K * p)]
    G = ca.vertcat(*eqs, *ineq)
    n_eq = nlp.n_eq
    lbg = np.r_[np.zeros(n_eq), np.full(K * p, -np.inf)]
    ubg = np.r_[np.zeros(n_eq), np.ones(K * p)]
    solver = ca.nlpsol("peer", "ipopt", {"x": z, "f": F, "g": G},
                       {"ipopt.tol": tol, "ipopt.print_level": 0, "print_time": False,
                        "ipopt.max_iter": max_iter, "ipopt.constr_viol_tol": 1e-12})
    t1, c1 = time.perf_counter(), time.process_time()
    sol = solver(x0=z0, lbg=lbg, ubg=ubg)
    t2, c2 = time.perf_counter(), time.process_time()
    stats = solver.stats()
    zs = np.array(sol["x"]).ravel()
    return {"z": zs, "J": nlp.J_of(zs), "status": str(stats["return_status"]),
            "iterations": float(stats["iter_count"]), "build_s": t1 - t0, "solve_s": t2 - t1,
            "solve_cpu_s": c2 - c1}
