"""The compiled RK4 kernel of eq. 4 (tasks/orbit/kernels.py): the same map as the numpy
references to round-off, its sensitivities the derivative of its own end state, and an
element's bits independent of the elements sharing its call."""

from __future__ import annotations

import numpy as np
import pytest

from tasks.orbit.dynamics import G0, ReferenceOrbit, cw_closed_form, cw_relative_orbit_state
from tasks.orbit.kernels import rk4_nonlinear_elements
from tasks.orbit.transcription import (
    Grid,
    LinearModel,
    NonlinearRK4,
    derivative_block,
    rk4_nonlinear,
)
from tests.tasks.orbit.kernel_fd import assert_sensitivities_match_central_differences


def _grid(e: float, basis: str = "piecewise_linear", p: int = 2, steps: int = 7) -> Grid:
    ref = ReferenceOrbit(7378e3 if e == 0.0 else 26570e3, e)
    return Grid(LinearModel("nonlinear", ref), 0.0, 0.8 * ref.period, 3, 2, p, steps,
                3000 * G0, basis=basis)


def _states(g: Grid, seed: int, size_m: float = 100.0) -> tuple[np.ndarray, np.ndarray]:
    """Random start states (size_m from the reference, 80-120 kg) and thrusts (~2 mN), with
    one element's first node and another element's every node at zero thrust."""
    rng = np.random.default_rng(seed)
    n = g.model.ref.n
    X = np.empty((g.K, 7))
    for k in range(g.K):
        X[k, :6] = cw_relative_orbit_state(n, size_m, rng.uniform(0, 2 * np.pi))
        X[k, :6] += 0.1 * size_m * rng.standard_normal(6) * np.r_[1, 1, 1, n, n, n]
    X[:, 6] = rng.uniform(80.0, 120.0, g.K)
    U = 2e-3 * rng.standard_normal((g.K, g.p, 3))
    U[0, 0] = 0.0  # |u| = 0 at a node: d|u|/du taken as 0 there (as in the numpy map)
    U[1] = 0.0  # no thrust in a whole element: the mass stays, its row is [0 .. 1 .. 0]
    return X, U


def _kernel(g: Grid, X: np.ndarray, U: np.ndarray, sens: bool = True,
            idx: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    Xe = np.full((g.K, 7), np.nan)
    Se = np.full((g.K, 7, 7 + 3 * g.p), np.nan)
    idx = np.arange(g.K) if idx is None else idx
    rk4_nonlinear_elements(np.ascontiguousarray(idx, dtype=np.int64), X, U, g.ref_stage,
                           g.cm_stage, g.hs, g.L_stage, g.model.ref.mu, sens, Xe, Se)
    return Xe, Se


@pytest.mark.parametrize("e", [0.0, 0.7])
@pytest.mark.parametrize("basis,p", [("piecewise_linear", 2), ("lagrange_gauss", 3)])
def test_kernel_equals_the_numpy_maps(e: float, basis: str, p: int) -> None:
    """X_end and d X_end / d[X0, U] as the stagewise variational RK4 (rk4_nonlinear) and
    the blocked numpy map (NonlinearRK4) give them, to round-off (rtol 1e-12)."""
    g = _grid(e, basis, p)
    X, U = _states(g, 5)
    mu = g.model.ref.mu
    Xe, Se = _kernel(g, X, U)
    Xr, Sr = rk4_nonlinear(X, U, g.ref_stage, g.cm_stage, g.hs, g.L_stage, mu, True)
    nm = NonlinearRK4(g.ref_stage, g.cm_stage, g.hs, g.L_stage, mu,
                      derivative_block(g.K, g.steps))
    Xn, Sn = nm(X, U, True)
    for Xo, So in ((Xr, Sr), (Xn, Sn)):
        np.testing.assert_allclose(Xe, Xo, rtol=1e-12, atol=1e-9)
        scale = np.max(np.abs(So), axis=0)  # per entry over the elements
        assert np.all(np.abs(Se - So) <= 1e-12 * scale + 1e-300)
    # the mass follows from m0 and U alone: its row is [0 0 0 0 0 0 1 | dm/dU]
    assert np.all(Se[:, 6, :6] == 0.0) and np.all(Se[:, 6, 6] == 1.0)
    assert Xe[1, 6] == X[1, 6] and np.all(Se[1, 6, 7:] == 0.0)  # no thrust: no mass flow


@pytest.mark.parametrize("e", [0.0, 0.7])
def test_kernel_jacobian_matches_central_differences(e: float) -> None:
    """The sensitivities are the derivative of the kernel's own end state (central
    differences, relative steps 1e-6 of the state scales and the thrust)."""
    g = _grid(e)
    X, U = _states(g, 7)
    # rows: thrusting elements (element 1 coasts: |u| = 0 has no derivative)
    assert_sensitivities_match_central_differences(
        lambda X, U, sens: _kernel(g, X, U, sens), X, U, g.model.ref.n, [0, 2, 4])


def test_element_bits_do_not_depend_on_the_call() -> None:
    """Any chunking, order or subset of the elements, with or without sensitivities,
    writes the same bits for an element; the other rows are left alone."""
    g = _grid(0.7, steps=5)
    X, U = _states(g, 11)
    Xe, Se = _kernel(g, X, U)
    rng = np.random.default_rng(0)
    for _ in range(4):
        perm = rng.permutation(g.K)
        for chunk in np.array_split(perm, rng.integers(1, g.K + 1)):
            Xc, Sc = _kernel(g, X, U, True, chunk)
            assert np.array_equal(Xc[chunk], Xe[chunk])
            assert np.array_equal(Sc[chunk], Se[chunk])
            rest = np.setdiff1d(np.arange(g.K), chunk)
            assert np.all(np.isnan(Xc[rest])) and np.all(np.isnan(Sc[rest]))
    assert np.array_equal(_kernel(g, X, U, False)[0], Xe)
    # a chunk's stage data cut out (what a worker process holds) gives the same bits
    c = np.array([4, 1])
    Xw = np.empty((2, 7))
    Sw = np.empty((2, 7, 7 + 3 * g.p))
    rk4_nonlinear_elements(np.arange(2), X[c], U[c], np.ascontiguousarray(g.ref_stage[c]),
                           np.ascontiguousarray(g.cm_stage[c]), g.hs[c], g.L_stage,
                           g.model.ref.mu, True, Xw, Sw)
    assert np.array_equal(Xw, Xe[c]) and np.array_equal(Sw, Se[c])


def test_kernel_conserves_the_relative_orbit_without_thrust() -> None:
    """No thrust: on a tiny (1 m) relative orbit every element follows CW's closed form
    (eq. 6) to the linearisation error of eq. 4 (~|r|^2 / r0 ~ 1e-7 m), and the mass
    stays."""
    g = _grid(0.0, steps=40)
    X, U = _states(g, 2, size_m=1.0)
    U[:] = 0.0
    n = g.model.ref.n
    X[:, :6] = cw_relative_orbit_state(n, 1.0, 0.4)
    Xe, _ = _kernel(g, X, U, False)
    expect = cw_closed_form(X[0, :6], n, g.h_el[0])
    err = np.abs(Xe[:, :6] - expect) / np.r_[1, 1, 1, n, n, n]  # m, and m per 1/n
    assert np.max(err) < 1e-6, np.max(err)
    assert np.array_equal(Xe[:, 6], X[:, 6])
