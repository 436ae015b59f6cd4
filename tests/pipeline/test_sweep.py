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


# ---------------------------------------------------------------- fast grid expansion

def _whole(study):
    """The reference expansion: every point validated whole (the slow path)."""
    from pipeline.sweep import _label, grid_points
    from tasks import registry

    spec = registry.get(study.task)
    out = []
    for p in grid_points(study.grid):
        params = spec.params.from_mapping({**study.params, **p}, where=study.task)
        out.append((case_id(spec.name, spec.version, params), _label(p), params))
    return out


def _axes(cls):
    """A small grid over up to two float fields and one int field of a Params class."""
    grid = {}
    for name, f in cls.model_fields.items():
        d = f.default
        if type(d) is float and d and len([k for k in grid if type(cls.model_fields[k].default)
                                           is float]) < 2:
            vals = [d, d * (1 + 1e-3), d * (1 - 1e-3)]
        elif type(d) is int and not any(type(cls.model_fields[k].default) is int for k in grid):
            vals = [d, d + 1]
        else:
            continue
        ok = [v for v in vals if not _refuses(cls, name, v)]
        if len(ok) > 1:
            grid[name] = ok
    return grid


def _refuses(cls, name, v):
    from tasks.params import ParamError

    try:
        cls.from_mapping({name: v})
    except ParamError:
        return True
    return False


def test_fast_expansion_equals_whole_validation_for_every_task():
    from pipeline.sweep import _fast_ok
    from tasks import registry

    fast = 0
    for name in registry.available():
        spec = registry.get(name)
        grid = _axes(spec.params)
        if not grid:
            continue
        s = Study("s", name, grid=grid)
        got, ref = expand(s), _whole(s)
        assert len(got) == len(ref) > 1, name
        for c, (cid, label, params) in zip(got, ref, strict=True):
            assert (c.case_id, c.label) == (cid, label), name
            assert c.params == params and type(c.params) is type(params)
            assert c.params.__dict__ == params.__dict__
            assert c.params.model_fields_set == params.model_fields_set
            assert c.params.to_dict() == params.to_dict()
            assert c.params.__pydantic_extra__ == params.__pydantic_extra__
            assert c.params.__pydantic_private__ == params.__pydantic_private__
        fast += _fast_ok(spec.params)
    assert fast >= 5  # most tasks take the fast path


def test_fast_expansion_with_fixed_params_ints_for_floats_and_a_case_grid():
    s = Study("s", "demo", params={"a": 3, "mode": "extra"},
              grid={"x": [1, 2.5, -3], "n": {"start": 2, "stop": 6, "step": 2}})
    got = expand(s)
    ref = _whole(s)
    assert [(c.case_id, c.label, c.params) for c in got] == ref
    assert got[0].label == "x=1,n=2" and type(got[0].params.x) is float
    # a case's own grid: labels carry the case's label
    s2 = Study("s", "demo", params={"a": 3.0}, cases=[{"label": "c", "n": 7,
                                                         "grid": {"x": [0.5, 1.5]}}])
    c = expand(s2)
    assert [x.label for x in c] == ["c[x=0.5]", "c[x=1.5]"]
    assert c[1].case_id == case_id("demo", "1", DemoParams(a=3.0, n=7, x=1.5))
    assert c[1].params.model_fields_set == {"a", "n", "x"}


def test_cross_field_check_fails_on_one_point_only_with_the_whole_case_message():
    from tasks.hydraulics.relief import ReliefParams

    grid = {"p_R": [1e5, 5e6], "p_set": [2e6, 2e7]}
    with pytest.raises(SweepError) as err:
        expand_all([Study("relief", "hydraulic_relief", grid=grid)])
    bad = {"p_R": 5e6, "p_set": 2e6}
    with pytest.raises(ValueError) as whole:
        ReliefParams.from_mapping(bad, where="hydraulic_relief")
    assert str(err.value) == f"study 'relief', case 'p_R=5e+06,p_set=2e+06': {whole.value}"
    assert "need p_vap < p_R < p_set" in str(err.value)
    # the same values where every point is consistent pass, and make all four cases
    ok = expand(Study("relief", "hydraulic_relief", grid={"p_R": [1e5, 2e5],
                                                          "p_set": [2e7, 2.9e7]}))
    assert len(ok) == 4


def test_first_bad_point_in_order_is_named():
    # last axis fastest: x=-99 (second axis, index 1) comes before a=999 (first axis, index 1)
    s = Study("s", "demo", grid={"a": [1.0, 999.0], "x": [0.0, -99.0]})
    with pytest.raises(SweepError, match=r"case 'a=1,x=-99'.*demo\.x = -99\.0.*\[-10\.0, "
                                         r"10\.0\]"):
        expand(s)
    with pytest.raises(SweepError, match=r"case 'a=999,x=0'.*demo\.a = 999\.0"):
        expand(Study("s", "demo", grid={"a": [1.0, 999.0], "x": [0.0, 1.0]}))
    with pytest.raises(SweepError, match=r"demo\.mode = 'nope'"):
        expand(Study("s", "demo", params={"mode": "nope"}, grid={"x": [0.0, 1.0]}))
    with pytest.raises(SweepError, match=r"unknown field 'demo\.y'"):
        expand(Study("s", "demo", grid={"y": [0.0, 1.0]}))
    with pytest.raises(SweepError, match=r"demo\.n = 2\.5"):
        expand(Study("s", "demo", grid={"n": [2, 2.5]}))


def test_sweep_is_lazy_counted_and_reiterable():
    from pipeline.sweep import Sweep

    s = expand_all([Study("a", "demo", grid={"x": {"start": -1, "stop": 1, "num": 5}}),
                    Study("b", "demo", cases=[{"label": "one", "x": 0.0}])])
    assert isinstance(s, Sweep) and len(s) == 6 and s.tasks == {("demo", "1")}
    first, again = list(s), list(s)
    assert [c.case_id for c in first] == [c.case_id for c in again]
    # x=0.0 is in both studies: each study keeps its own label for it
    assert [(c.study, c.label) for c in first][-1] == ("b", "one")
    assert first[2].case_id == first[-1].case_id
    with pytest.raises(SweepError, match="max_cases"):
        expand_all([Study("a", "demo", grid={"x": {"start": 0, "stop": 1, "num": 10**9}})],
                   max_cases=10**6)


def test_long_range_axes_kept_as_arrays_give_the_same_cases():
    from pipeline.sweep import BIG_AXIS, _NumAxis, _Prepared

    n = BIG_AXIS + 1
    for grid in ({"x": {"start": -10, "stop": 10.0, "num": n}, "a": [1.0, 2]},
                 {"n": {"start": 2, "stop": n + 1, "step": 1}}):
        s = Study("s", "demo", params={"mode": "extra"}, grid=grid)
        prep = _Prepared(s)
        block = prep.items[0][1]
        assert block.fast and any(isinstance(v, _NumAxis) for v in block.values)
        got = [(c.case_id, c.label, c.params) for c in prep]
        assert got == _whole(s)
    with pytest.raises(SweepError, match=r"case 'x=10\.002'.*demo\.x = 10\.002"):
        expand(Study("s", "demo", grid={"x": {"start": -10, "stop": 10.002, "num": n}}))


def test_execute_streams_a_sweep_with_duplicates_and_resume_like_a_list(tmp_path):
    from pipeline.execute import ExecOptions, execute

    def sweep():
        return expand_all([Study("a", "demo", grid={"x": [0.0, 1.0, 2.0]},
                                 cases=[{"label": "again", "x": 1.0}]),
                           Study("b", "demo", cases=[{"label": "one", "x": 0.0},
                                                     {"label": "boom", "mode": "raise"}])])

    def opts(d, **kw):
        return ExecOptions(results_root=tmp_path / d, progress=False, backend="sequential",
                           record=False, **kw)

    for mode in ("cases", "vectorized"):
        a = execute(sweep(), opts(f"s-{mode}", mode=mode))
        b = execute(list(sweep()), opts(f"l-{mode}", mode=mode))
        assert a.counts == b.counts and a.n_run == 4 and a.counts["failed"] == 1
        assert sorted(a.rows) == sorted(b.rows)
        assert a.rows[next(c.case_id for c in sweep() if c.label == "again")]["study"] == "a"
        again = execute(sweep(), opts(f"s-{mode}", mode=mode))
        assert again.n_run == 0 and again.skipped == 4
        assert again.stored_counts == {"ok": 3, "failed": 1}
        retry = execute(sweep(), opts(f"s-{mode}", mode=mode, retry=("failed",)))
        assert retry.n_run == 1 and retry.skipped == 3


def test_execute_drops_duplicates_inside_one_study(tmp_path):
    from pipeline.execute import ExecOptions, execute

    s = expand_all([Study("a", "demo", cases=[{"label": "one", "x": 1.0}],
                          grid={"x": [0.0, 1.0]})])
    assert not s.unique and len(list(s)) == 2
    o = ExecOptions(results_root=tmp_path, progress=False, backend="sequential", record=False)
    assert execute(s, o).n_run == 2
    again = execute(s, o)
    assert again.skipped == 2 and again.stored_counts == {"ok": 2}
    assert expand_all([Study("a", "demo", grid={"x": [0.0, 1.0]})]).unique


def test_list_valued_axis_values_are_validated_like_whole_cases():
    # a grid of lists of ints for a tuple-of-floats field (conf/study/robot_weights.yaml)
    s = Study("w", "robot_design", grid={"weights": [[1, 1, 1, 1, 1, 1, 1],
                                                     [5, 1, 1, 1, 1, 1, 1]]})
    got = expand(s)
    assert [(c.case_id, c.label, c.params) for c in got] == _whole(s)
    assert got[1].params.weights == (5.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0)
    assert type(got[1].params.weights) is tuple and type(got[1].params.weights[0]) is float
