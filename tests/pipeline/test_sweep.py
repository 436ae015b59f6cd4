"""Sweep expansion: grids, labels, stable case ids, errors before any work."""

import pytest

from pipeline.sweep import Study, SweepError, axis_values, case_id, expand, expand_all
from tests.pipeline.demo_task import DemoParams


def test_axis_forms():
    assert axis_values("x", [1, 2]) == [1, 2]
    assert axis_values("x", 3.0) == [3.0]
    assert axis_values("x", {"start": 0, "stop": 1, "num": 3}) == [0.0, 0.5, 1.0]
    assert axis_values("x", {"start": 0, "stop": 1, "step": 0.25}) == [0, 0.25, 0.5, 0.75, 1.0]
    with pytest.raises(SweepError, match="exactly one"):
        axis_values("x", {"start": 0, "stop": 1})
    with pytest.raises(SweepError, match="empty"):
        axis_values("x", [])
    with pytest.raises(SweepError, match="does not go"):
        axis_values("x", {"start": 0, "stop": 1, "step": -1})


def test_grid_is_crossed_and_cases_come_first():
    s = Study("s", "demo", params={"a": 3.0}, cases=[{"label": "one", "x": 1.5}],
              grid={"x": [0.0, 1.0], "n": [10, 20, 30]})
    cases = expand(s)
    assert len(cases) == 1 + 6
    assert cases[0].label == "one" and cases[0].params.x == 1.5
    assert all(c.params.a == 3.0 for c in cases)
    assert {(c.params.x, c.params.n) for c in cases[1:]} == {
        (x, n) for x in (0.0, 1.0) for n in (10, 20, 30)}


def test_case_id_stable_and_sensitive():
    a = DemoParams(x=1.0, a=2.0)
    b = DemoParams.from_mapping({"a": 2.0, "x": 1})  # other order, int for float
    assert case_id("demo", "1", a) == case_id("demo", "1", b)
    assert case_id("demo", "1", a) != case_id("demo", "2", a)
    assert case_id("demo", "1", a) != case_id("demo", "1", DemoParams(x=1.0 + 1e-12))


def test_duplicates_kept_once():
    s = Study("s", "demo", cases=[{"label": "a", "x": 1.0}, {"label": "b", "x": 1.0}])
    assert [c.label for c in expand(s)] == ["a"]


def test_bad_value_fails_with_study_case_and_field():
    s = Study("mystudy", "demo", grid={"x": [0.0, 99.0]})
    with pytest.raises(SweepError, match=r"mystudy.*x=99.*demo\.x = 99\.0.*\[-10\.0, 10\.0\]"):
        expand(s)


def test_unknown_task_and_empty():
    with pytest.raises(SweepError, match="unknown task 'nope'"):
        expand(Study("s", "nope"))
    with pytest.raises(SweepError, match="nothing to run"):
        expand_all([])


def test_case_grid_inside_case():
    s = Study("s", "demo", cases=[{"label": "c", "a": 5.0, "grid": {"x": [1.0, 2.0]}}])
    cases = expand(s)
    assert [c.label for c in cases] == ["c[x=1]", "c[x=2]"]
    assert all(c.params.a == 5.0 for c in cases)
