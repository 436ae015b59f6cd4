"""Results do not depend on where a case runs: every task, every backend, bit-identical rows.

Each registered task gets a few cheap cases (small settings of its nightly / paper studies);
they are swept sequentially (main process), in threads, in loky worker processes and, for
tasks with a ``run_batch``, vectorised; the slow variant adds a Dask LocalCluster and
heavier cases (the full robot_design optimisation of issue 14, which gave 88 vs 94
iterations in the main process and in a loky worker before BLAS was pinned).
"""

from __future__ import annotations

from pathlib import Path

import pandas as pd
import pytest
from joblib import Parallel, delayed

from pipeline import backends
from pipeline.execute import ExecOptions, _work, execute
from pipeline.store import load_results
from pipeline.sweep import Study, expand
from tasks import registry
from tasks.result import RunContext

# Columns that say when, where and how long, not what: excluded from the comparison.
# code_version is read from git once per process: an edit during a run changes it.
VOLATILE = {"wall_time_s", "started_at", "worker_pid", "host", "code_version"}

CHEAP: dict[str, list[dict]] = {
    "apt_static": [{"grid": {"v": [0.0, 13.0, 20.0], "alpha_deg": [0.0, 6.0]}}],
    "apt_trolley": [{"profile": "sine_left", "grid": {"bar_stiffness": [0.0, 5.0e7]}}],
    "cam_follower": [{"speed_rpm": 280.0, "sample_rate": 5000.0}],
    "cam_identify": [{"max_nfev": 3, "restarts": 0, "n_tuned": 0, "sample_rate": 2000.0,
                      "rtol": 1e-4, "testbed_rtol": 1e-5}],
    "cam_indexing": [{"n_cycles": 1, "sample_rate": 200.0, "rtol": 1e-6}],
    "hydraulic_circuit": [{"solver": "newton_hybr"}, {"solver": "pseudo_transient"},
                          {"solver": "newton_lm", "XSV": 5e-4, "a_St": 1.0}],
    "hydraulic_relief": [{"grid": {"Q_u": [-3.0e-3, 0.0, 2.5e-3, 7.0e-3],
                                   "solver": ["pseudo_dynamic", "pseudo_transient",
                                              "newton_hybr", "newton_lm"]}}],
    "orbit_transfer": [{"n_phases": 4, "n_elements": 1, "nonlinear_check": False},
                       # eq. 4 with its DOP853 replays (two at once in the threads backend)
                       {"model": "nonlinear", "n_phases": 4, "n_elements": 1,
                        "grid": {"incl1_deg": [20.0, 30.0]}}],
    "robot_design": [{"mode": "evaluate"},
                     {"mode": "scalarized", "max_iter": 25, "restarts": 0}],
}
HEAVY: dict[str, list[dict]] = {
    "robot_design": [{"mode": "scalarized"}],  # the issue-14 case, ~15 s
    "cam_identify": [{"max_nfev": 3, "restarts": 0, "n_tuned": 1, "sample_rate": 2000.0,
                      "rtol": 1e-4, "testbed_rtol": 1e-6}],
    "orbit_transfer": [{"n_phases": 8, "n_elements": 2, "incl1_deg": 35.0}],
    "cam_indexing": [{"n_cycles": 2}],
}
MODES = {
    "threads": {"backend": "threading", "n_jobs": 2},
    "loky": {"backend": "loky", "n_jobs": 2},
    "vectorized": {"backend": "sequential", "n_jobs": 1, "mode": "vectorized"},
    "dask": {"backend": "dask", "n_jobs": 2},
}


def _cases(spec: dict[str, list[dict]]) -> list:
    out = []
    for task, entries in spec.items():
        for i, e in enumerate(entries):
            e = dict(e)
            grid = e.pop("grid", {})
            out += expand(Study(f"where_{task}_{i}", task, params=e,
                                cases=[{"label": "c"}] if not grid else [], grid=grid))
    return out


def _sweep(cases: list, root: Path, **par) -> dict[str, pd.DataFrame]:
    s = execute(cases, ExecOptions(results_root=root, progress=False, record=False,
                                   resume=False, **par))
    assert s.n_run == len(cases) and not s.interrupted
    out = {}
    for task in sorted({c.task for c in cases}):
        df = load_results(task, root)
        df = df[[c for c in df.columns if c not in VOLATILE]]
        out[task] = df.sort_values("case_id", ignore_index=True)
    return out


def _assert_same(ref: dict[str, pd.DataFrame], got: dict[str, pd.DataFrame], mode: str):
    assert ref.keys() == got.keys()
    for task, a in ref.items():
        b = got[task]
        assert list(a.columns) == list(b.columns), (mode, task)
        for col in a.columns:  # exact: bit-identical floats, NaN == NaN
            x, y = _numeric_like(a[col], b[col])
            pd.testing.assert_series_equal(x, y, check_exact=True, obj=f"{mode}: {task}.{col}")


def _numeric_like(x: pd.Series, y: pd.Series) -> tuple[pd.Series, pd.Series]:
    """A float column read back as object (a part file in which it was all None, e.g. the
    residual of evaluate-only robot cases) compares as float: same values, other grouping."""
    if x.dtype != y.dtype and "float64" in (x.dtype, y.dtype):
        return x.astype("float64"), y.astype("float64")
    return x, y


def _compare(cases: list, tmp: Path, modes: list[str]) -> None:
    ref = _sweep(cases, tmp / "sequential", backend="sequential", n_jobs=1)
    assert set(ref) == {c.task for c in cases}
    for mode in modes:
        sub = cases
        if mode == "vectorized":  # only tasks with a batch path differ from sequential
            sub = [c for c in cases if registry.get(c.task).run_batch is not None]
        got = _sweep(sub, tmp / mode, **MODES[mode])
        _assert_same({t: ref[t] for t in got}, got, mode)


def test_every_task_has_a_cheap_case():
    assert set(CHEAP) == set(registry.available()) - {"demo"}


def test_every_task_same_rows_in_every_backend(tmp_path):
    _compare(_cases(CHEAP), tmp_path, ["threads", "loky", "vectorized"])


def _threads_after_work() -> dict[str, int]:
    case = expand(Study("s", "demo", params={"x": 0.5}))[0]
    _work([case], ExecOptions(record=False, progress=False), RunContext())
    return backends.thread_counts()


def test_work_unit_pins_blas_in_main_process_and_in_workers():
    here = _threads_after_work()
    assert here and set(here.values()) == {backends.BLAS_THREADS}
    there = Parallel(n_jobs=2, backend="loky")(delayed(_threads_after_work)() for _ in range(2))
    for counts in there:
        assert set(counts.values()) == {backends.BLAS_THREADS}


@pytest.mark.slow
def test_heavy_cases_same_rows_in_every_backend(tmp_path):
    pytest.importorskip("distributed")
    _compare(_cases(CHEAP) + _cases(HEAVY), tmp_path,
             ["threads", "loky", "vectorized", "dask"])
