"""A vectorised batch's series block and rows: the quick paths give what case-by-case gives."""

from __future__ import annotations

import gc
import threading
from datetime import UTC, datetime

import numpy as np
import pyarrow as pa
import pytest

from pipeline.store import SeriesBlock, _group_alike, _group_each, series_part
from tasks.result import Series


def _alike(n_cases: int, rng: np.random.Generator) -> list:
    """Cases whose series have the same names, order and layouts (lengths differ)."""
    items = []
    for k in range(n_cases):
        m = int(rng.integers(0, 7))
        t = np.sort(rng.normal(size=m))
        series = {"p": Series(t, rng.normal(size=m), "Pa"),
                  "flow": Series(t, rng.normal(size=(m, 2)), "m^3/s", labels=("a", "b")),
                  "path": Series(np.arange(m, dtype=float), rng.normal(size=(m, 3)), "m",
                                 axis="iteration", kind="points3d"),
                  "ints": Series(t, np.arange(m), "1"),  # int values: stored as floats
                  "none": Series(t, np.zeros((m, 0)), "1")}
        items.append((f"c{k:03d}", datetime(2026, 1, 1, k % 24, tzinfo=UTC), series))
    return items


def _check(items: list) -> SeriesBlock:
    ref = pa.concat_tables([series_part(*i) for i in items])
    block = SeriesBlock(items)
    assert block.num_rows == ref.num_rows and block.table().equals(ref)
    for lo, hi in block.slices(37):
        assert block.table(lo, hi).equals(pa.concat_tables(
            [series_part(*i) for i in items[lo:hi]]))
    return block


def test_series_block_of_alike_cases_takes_the_quick_grouping_and_equals_series_parts():
    items = _alike(60, np.random.default_rng(3))
    quick = _group_alike(items)
    assert quick is not None
    each = _group_each(items)
    assert list(quick) == list(each)  # same layouts, same order
    for key in quick:
        a, b = quick[key], each[key]
        assert list(a[0]) == b[0] and list(a[1]) == b[1]
        assert all(x is y for x, y in zip(a[2] + a[3], b[2] + b[3], strict=True))
    _check(items)


@pytest.mark.parametrize("change", ["order", "unit", "width", "missing", "labels", "kind",
                                    "ndim"])
def test_a_case_unlike_the_others_takes_the_series_by_series_grouping(change):
    items = _alike(20, np.random.default_rng(5))
    cid, stamp, series = items[7]
    s = dict(series)
    p = s["p"]
    if change == "order":
        s = {k: s[k] for k in reversed(list(s))}
    elif change == "unit":
        s["p"] = Series(p.x, p.values, "bar")
    elif change == "width":
        f = s["flow"]
        s["flow"] = Series(f.x, np.c_[f.values, f.values[:, :1]], "m^3/s")
    elif change == "missing":
        del s["path"]
    elif change == "labels":
        f = s["flow"]
        s["flow"] = Series(f.x, f.values, "m^3/s", labels=("u", "v"))
    elif change == "kind":
        s["path"] = Series(s["path"].x, s["path"].values, "m", axis="iteration")
    elif change == "ndim":
        s["p"] = Series(p.x, p.values[:, None], "Pa")
    items[7] = (cid, stamp, s)
    assert _group_alike(items) is None
    _check(items)


def test_paused_gc_restores_the_collector_after_nested_and_concurrent_pauses():
    from pipeline.execute import paused_gc

    assert gc.isenabled()
    with paused_gc():
        assert not gc.isenabled()
        with paused_gc():
            assert not gc.isenabled()
        assert not gc.isenabled()  # the outer pause still holds
    assert gc.isenabled()
    with pytest.raises(RuntimeError), paused_gc():
        raise RuntimeError("boom")
    assert gc.isenabled()
    # threads: the collector comes back once the last pause ends, whichever ends last
    inside, release = threading.Barrier(3), threading.Event()

    def hold():
        with paused_gc():
            inside.wait()
            release.wait()

    threads = [threading.Thread(target=hold) for _ in range(2)]
    for th in threads:
        th.start()
    inside.wait()
    assert not gc.isenabled()
    release.set()
    for th in threads:
        th.join()
    assert gc.isenabled()
    # a collector the user turned off stays off
    gc.disable()
    try:
        with paused_gc():
            pass
        assert not gc.isenabled()
    finally:
        gc.enable()
