"""Shared check of a compiled element kernel's sensitivities by central differences."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

Run = Callable[[np.ndarray, np.ndarray, bool], tuple[np.ndarray, np.ndarray]]


def assert_sensitivities_match_central_differences(run: Run, X: np.ndarray, U: np.ndarray,
                                                   n: float, rows: list[int]) -> None:
    """``run(X, U, sens)`` -> (X_end (K, 7), d X_end / d[X0, U] (K, 7, 7 + 3p)); every
    column of the sensitivities of the elements ``rows`` against central differences of
    the end state, relative steps 1e-6 of the state scales (100 m, 100 n m/s, 100 kg) and
    of a 2 mN thrust; ``n``: the reference's mean motion (rad/s)."""
    Xe, Se = run(X, U, True)
    dX = 1e-6 * np.r_[100.0, 100.0, 100.0, 100 * n, 100 * n, 100 * n, 100.0]
    dU = 1e-6 * 2e-3
    for col in range(Se.shape[2]):
        Xp, Xm, Up, Um = X.copy(), X.copy(), U.copy(), U.copy()
        if col < 7:
            Xp[:, col] += dX[col]
            Xm[:, col] -= dX[col]
            step = dX[col]
        else:
            j, c = divmod(col - 7, 3)
            Up[:, j, c] += dU
            Um[:, j, c] -= dU
            step = dU
        fd = (run(Xp, Up, False)[0] - run(Xm, Um, False)[0]) / (2 * step)
        # truncation ~1e-5 of the entry; round-off of the differences a few thousand eps
        # |X| / step (measured 2026-12-15: at most 1e-14 |X| / step on these grids)
        tol = 1e-5 * np.max(np.abs(Se[rows, :, col]), axis=0) + 1e-12 * np.max(
            np.abs(Xe[rows]), axis=0) / step
        assert np.all(np.abs(fd[rows] - Se[rows, :, col]) <= tol), f"column {col}"
