"""Shared fixtures of the APT tests: one cache of trolley simulations for all modules."""

from __future__ import annotations

from collections.abc import Callable
from functools import cache

import pytest

from tasks.apt.trolley import AptTrolleyParams, simulate


@cache
def _cached(road_shift: float, items: tuple):
    res, o = simulate(AptTrolleyParams(**dict(items)), road_shift=road_shift)
    assert res.status == "ok", res.message
    return res, o


def _simulated(road_shift: float = 0.0, **kw):
    return _cached(float(road_shift), tuple(sorted(kw.items())))


@pytest.fixture(scope="session")
def trolley_sim() -> Callable:
    """``trolley_sim(road_shift=0.0, **params) -> (CaseResult, outputs)``, cached by arguments
    (the same case asked for by several tests or modules is simulated once, whatever the
    order of the keywords); callers must not modify what it returns."""
    return _simulated
