"""Numerical helpers the tests share."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np


def central_jacobian(f: Callable[[np.ndarray], np.ndarray], z: np.ndarray,
                     h: float = 1e-6) -> np.ndarray:
    """Jacobian of ``f`` at ``z`` by central differences with absolute step ``h``."""
    cols = []
    for i in range(z.size):
        dz = np.zeros(z.size)
        dz[i] = h
        cols.append((f(z + dz) - f(z - dz)) / (2 * h))
    return np.stack(cols, axis=1)
