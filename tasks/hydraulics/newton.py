"""Conventional peer: scipy.optimize.root (MINPACK hybr, Levenberg-Marquardt lm) on one case.

The unknowns and residuals are non-dimensionalised (x / x_scale, f / f_scale) so that the
MINPACK tolerances mean the same thing for pressures (1e7 Pa) and flows (1e-3 m^3/s).
Residual evaluations are counted by wrapping the function (finite-difference Jacobian
evaluations included when no Jacobian is given).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from scipy.optimize import root


@dataclass
class NewtonResult:
    """Solution x (n,), residual f (n,), scipy success flag and message, counts, evaluated xs."""

    x: np.ndarray
    f: np.ndarray
    success: bool
    message: str
    nfev: int
    njev: int
    iterations: int
    xs: np.ndarray


def solve_root(fun: Callable[[np.ndarray], np.ndarray],
               jac: Callable[[np.ndarray], np.ndarray] | None,
               x0: np.ndarray, x_scale: np.ndarray, f_scale: np.ndarray,
               method: str, tol: float = 1e-13, maxfev: int = 2000) -> NewtonResult:
    """Solve fun(x) = 0 with scipy.optimize.root(method) from x0 (physical units)."""
    xs_log: list[np.ndarray] = []
    counts = {"f": 0, "j": 0}

    def g(z: np.ndarray) -> np.ndarray:
        x = z * x_scale
        counts["f"] += 1
        xs_log.append(x.copy())
        out = np.asarray(fun(x), dtype=float) / f_scale
        return np.where(np.isfinite(out), out, 1e30)

    def gj(z: np.ndarray) -> np.ndarray:
        counts["j"] += 1
        return np.asarray(jac(z * x_scale), dtype=float) * x_scale[None, :] / f_scale[:, None]

    options: dict[str, float | int] = {"xtol": tol}
    if method == "hybr":
        options["maxfev"] = maxfev
    else:
        options.update(ftol=tol, maxiter=maxfev)
    sol = root(g, np.asarray(x0, dtype=float) / x_scale, jac=gj if jac is not None else None,
               method=method, options=options)
    x = sol.x * x_scale
    f = np.asarray(fun(x), dtype=float)
    iters = int(getattr(sol, "nit", 0) or counts["j"] or counts["f"])
    return NewtonResult(x=x, f=f, success=bool(sol.success), message=str(sol.message),
                        nfev=counts["f"], njev=counts["j"], iterations=iters,
                        xs=np.array(xs_log).reshape(len(xs_log), -1))

