"""run_batch of hydraulic_relief: one numpy array, same results as per-case runs."""

from __future__ import annotations

import numpy as np

from tasks.hydraulics.relief import ReliefParams, run, run_batch


def _mixed_cases() -> list[ReliefParams]:
    rng = np.random.default_rng(7)
    solvers = ["pseudo_dynamic", "pseudo_transient", "newton_hybr", "newton_lm"]
    ps = []
    for i in range(60):
        ps.append(ReliefParams(
            Q_u=float(rng.uniform(-3e-3, 8e-3)),
            solver=solvers[i % 4],
            p_S=float(rng.uniform(25e6, 35e6)),
            RL_st=float(rng.uniform(3e9, 6e9)),
            dt=float(rng.choice([5e-4, 1e-3, 2e-3, 4e-3])),   # 4 ms: unstable for some
            C_C1=float(rng.choice([1e-12, 2e-12])),
            max_steps=int(rng.choice([300, 3000])),
        ))
    return ps


def test_batch_equals_per_case() -> None:
    ps = _mixed_cases()
    batch = run_batch(ps)
    assert len(batch) == len(ps)
    statuses = set()
    for p, rb in zip(ps, batch, strict=True):
        rs = run(p)
        statuses.add(rs.status)
        assert rb.status == rs.status and rb.message == rs.message
        assert rb.nfev == rs.nfev and rb.iterations == rs.iterations
        for k, v in rs.scalars.items():
            w = rb.scalars[k]
            if isinstance(v, float):
                assert abs(w - v) <= 1e-9 * abs(v) + 1e-15, (k, v, w)
            else:
                assert w == v, k
        for name, s in rs.series.items():
            np.testing.assert_allclose(rb.series[name].values, s.values, rtol=1e-12)
            np.testing.assert_array_equal(rb.series[name].x, s.x)
    # the mix must exercise both outcomes, else the test proves little
    assert {"ok", "not_converged"} <= statuses


def test_batch_order_independent() -> None:
    ps = _mixed_cases()[:20]
    fwd = run_batch(ps)
    rev = run_batch(ps[::-1])[::-1]
    for a, b in zip(fwd, rev, strict=True):
        assert a.scalars == b.scalars and a.status == b.status
