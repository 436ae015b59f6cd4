"""Case ids, labels and params of the fast expansion are pinned: they key stored results.

The grids below cover explicit cases (labelled, unlabelled, with a grid of their own),
int / float / str / bool / tuple axes, ranges longer than BIG_AXIS, fixed params, ints for
floats, duplicates and a task whose Params class takes the slow (validate-each) path. Each
expansion is compared with (a) the reference expansion (every point validated whole, its id
from :func:`pipeline.sweep.case_id`) and (b) a digest of its (case_id, label) list recorded
with the expansion code before the case-creation rewrite of 2026-12-15.
"""

from __future__ import annotations

import hashlib
import pickle
from dataclasses import FrozenInstanceError
from typing import Literal

import pytest
from pydantic import field_validator, model_validator

from pipeline.sweep import Case, Study, _label, case_id, expand, expand_all, grid_points
from tasks import registry
from tasks.params import P, Params
from tasks.registry import TaskSpec
from tasks.result import CaseResult, RunContext


class IdParams(Params):
    """Every kind of field a grid axis can set."""

    x: float = P(1.0, "m", "a float", ge=-1e20, le=1e20)
    n: int = P(3, "1", "an int", ge=-10**9, le=10**9)
    mode: Literal["a", "b", "c d"] = P("a", "", "a str choice")
    flag: bool = P(False, "", "a bool")
    w: tuple[float, ...] = P((1.0, 2.0), "1", "a tuple of floats")
    name: str = P("plain", "", "a free str")

    @model_validator(mode="after")
    def _not_both(self) -> IdParams:
        if self.flag and self.n > 10**8:
            raise ValueError("flag needs n <= 1e8")
        return self


class SlowParams(IdParams):
    """The same fields with a field validator: the slow path (each point validated)."""

    @field_validator("x")
    @classmethod
    def _x(cls, v: float) -> float:
        return v


def _run(p: Params, ctx: RunContext = RunContext()) -> CaseResult:
    return CaseResult(status="ok")


TASK_IDS = TaskSpec(name="ids_task", version="7", params=IdParams, run=_run)
TASK_SLOW = TaskSpec(name="ids_slow", version="7", params=SlowParams, run=_run)


@pytest.fixture(autouse=True)
def _tasks(monkeypatch):
    import sys
    import types

    for spec in (TASK_IDS, TASK_SLOW):
        mod = types.ModuleType(f"_ids_{spec.name}")
        mod.TASK = spec  # type: ignore[attr-defined]
        monkeypatch.setitem(sys.modules, mod.__name__, mod)
        monkeypatch.setitem(registry._MODULES, spec.name, mod.__name__)


def _studies(task: str) -> dict[str, Study]:
    big = {"start": -2.5, "stop": 7.25, "num": 10_007}
    return {
        "crossed": Study("s", task, params={"name": "fixed", "w": [3, 4.5]},
                         grid={"x": [0.1, -0.0, 2, 1e-7, 0.1 + 0.2, 1e16, -3.5],
                               "n": {"start": -2, "stop": 4, "step": 3},
                               "mode": ["a", "c d"], "flag": [False, True]}),
        "cases": Study("t", task, params={"x": 2.5},
                       cases=[{"label": "first", "n": 5, "mode": "b"},
                              {"flag": True},
                              {"label": "sub,one", "mode": "c d",
                               "grid": {"x": [1, 2.0, 3.25], "w": [[1, 2], [0.5]]}},
                              {"label": "first", "grid": {"n": [7, 8]}}],
                       grid={"name": ["p", "q r", "é"], "x": {"start": 0, "stop": 1,
                                                               "num": 4}}),
        "duplicates": Study("d", task, cases=[{"label": "dup", "x": 2.0},
                                              {"label": "dup2", "x": 2}],
                            grid={"x": [1.0, 2.0, 2, 3.0], "flag": [True]}),
        "big_float": Study("b", task, grid={"mode": ["b", "a"], "x": big}),  # (fast only)
        "big_int": Study("i", task, params={"flag": True},
                         grid={"n": {"start": 0, "stop": 20_000, "step": 2}}),
        "default": Study("z", task),
    }


# sha256 of "\n".join(f"{case_id} {label}") of each expansion, made with the code before
# the rewrite (pipeline/sweep.py at 6a27404); the slow task's ids differ only by task name
PINNED: dict[tuple[str, str], tuple[int, str]] = {
    ("ids_task", "crossed"): (84, 'a122ed5d8c1668cf8feed16ed4f92f36'),
    ("ids_task", "cases"): (22, '712f3203f43439410d0636d13aca0a10'),
    ("ids_task", "duplicates"): (4, '8a2046411ca06cebb3af16971ae7368c'),
    ("ids_task", "big_float"): (20014, '6bd7dd052f39ca05d5cfdebb70088ad5'),
    ("ids_task", "big_int"): (10001, '4afa6abd84b84e6ecc9eef356a09018b'),
    ("ids_task", "default"): (1, '77e15a5b2c6c9ae5ac5ee7411f9e6137'),
    ("ids_slow", "crossed"): (84, 'c2d2bb570665e5b28db5bf1790f3f28c'),
    ("ids_slow", "cases"): (22, '3a3d3f4672dc6c0ecce3c9ae9d60b0f3'),
    ("ids_slow", "duplicates"): (4, '584b72eb3b43fb7b8de435fdfd0e3281'),
    ("ids_slow", "default"): (1, '303dd3d78599d9a52adf020fcc1d952e'),
}


def _digest(cases) -> tuple[int, str]:
    text = "\n".join(f"{c.case_id} {c.label}" for c in cases)
    return len(cases), hashlib.sha256(text.encode()).hexdigest()[:32]


def _reference(study: Study, dedupe: bool = True) -> list[tuple[str, str, Params]]:
    """Every point validated whole, in order (with ``dedupe`` the first label of each id
    kept)."""
    spec = registry.get(study.task)
    items = []
    for i, c in enumerate(study.cases):
        c = dict(c)
        label = str(c.pop("label", f"case{i}"))
        sub = c.pop("grid", None)
        if sub:
            items += [(f"{label}[{_label(p)}]", {**c, **p}) for p in grid_points(sub)]
        else:
            items.append((label, c))
    items += [(_label(p), p) for p in grid_points(study.grid)]
    if not items:
        items = [("default", {})]
    out, seen = [], set()
    for label, over in items:
        params = spec.params.from_mapping({**study.params, **over}, where=study.task)
        cid = case_id(spec.name, spec.version, params)
        if cid not in seen or not dedupe:
            seen.add(cid)
            out.append((cid, label, params))
    return out


CASES = [("ids_task", k) for k in _studies("ids_task")] + \
    [("ids_slow", k) for k in _studies("ids_slow") if not k.startswith("big")]


@pytest.mark.parametrize(("task", "which"), CASES)
def test_case_ids_labels_and_params_equal_the_reference_and_the_pinned_ids(task, which):
    study = _studies(task)[which]
    got = expand(study)
    ref = _reference(study)
    assert [(c.case_id, c.label) for c in got] == [(cid, lab) for cid, lab, _ in ref]
    for c, (_, _, params) in zip(got, ref, strict=True):
        assert type(c.params) is type(params) and c.params == params
        assert c.params.__dict__ == params.__dict__
        assert c.params.model_fields_set == params.model_fields_set
        assert (c.task, c.task_version, c.study) == (task, "7", study.name)
        made = Case(c.case_id, task, "7", study.name, c.label, params)
        assert c == made and hash(c) == hash(made) and vars(c) == vars(made)
        assert pickle.loads(pickle.dumps(c)) == made  # (as a process pool sends it)
        with pytest.raises(FrozenInstanceError):
            c.label = "x"  # type: ignore[misc]
    assert _digest(got) == PINNED[(task, which)]
    # the lazy sweep gives the same cases; iterate(drop) every case (duplicates included)
    # except those drop refuses, which it sees in order
    assert [(c.case_id, c.label) for c in expand_all([study])] == \
        [(c.case_id, c.label) for c in got]
    every = _reference(study, dedupe=False)
    refused = {cid for cid, _, _ in every[::2]}
    asked = []

    def drop(cid, t, v):
        asked.append((cid, t, v))
        return cid in refused

    kept = list(expand_all([study]).iterate(drop))
    assert [(c.case_id, c.label) for c in kept] == \
        [(cid, lab) for cid, lab, _ in every if cid not in refused]
    assert asked == [(cid, task, "7") for cid, _, _ in every]
    assert all(c.params == p for c, (_, _, p) in
               zip(kept, [e for e in every if e[0] not in refused], strict=True))
