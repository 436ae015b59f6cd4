"""Batch dispatch shared by the hydraulic tasks: group cases by solver.

The explicit pseudo-dynamic and the pseudo-transient cases of a batch are each solved as one
numpy array (per-case convergence masks keep them identical to one-case runs); Newton cases
(scipy.optimize.root is scalar) are solved one by one.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

from tasks.result import CaseResult

ARRAY_SOLVERS = ("pseudo_dynamic", "pseudo_transient")


def dispatch(ps: Sequence[Any], solve_arrays: Callable[[Sequence[Any], Any, bool],
                                                       list[CaseResult]],
             make_arrays: Callable[[Sequence[Any]], Any],
             solve_newton: Callable[[Any], CaseResult]) -> list[CaseResult]:
    """One result per params object, in order: array solvers batched, Newton per case.

    ``solve_arrays(group, make_arrays(group), pseudo_transient)`` solves one solver's group.
    """
    out: list[CaseResult | None] = [None] * len(ps)
    for solver in ARRAY_SOLVERS:
        idx = [i for i, p in enumerate(ps) if p.solver == solver]
        if idx:
            group = [ps[i] for i in idx]
            res = solve_arrays(group, make_arrays(group), solver == "pseudo_transient")
            for i, r in zip(idx, res, strict=True):
                out[i] = r
    return [r if r is not None else solve_newton(p) for r, p in zip(out, ps, strict=True)]
