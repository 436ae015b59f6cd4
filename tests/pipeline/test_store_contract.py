"""Schema contract: every Parquet reader sees what load_results sees; units as field metadata;
outputs enforced; per-case tables and time series in their own datasets."""

from dataclasses import replace

import numpy as np
import pandas as pd
import pyarrow as pa
import pyarrow.dataset as ds
import pyarrow.parquet as pq
import pytest

from pipeline import load_series
from pipeline.execute import ExecOptions, execute
from pipeline.store import (
    _nullable,
    contract_schema,
    dataset_dir,
    load_results,
    load_table,
    tasks_in,
)
from pipeline.sweep import Study, expand
from tasks.result import Output
from tests.pipeline import demo_task


def _opts(out, **kw):
    return ExecOptions(results_root=out / "results", recordings_root=out / "recordings",
                       progress=False, backend="sequential", record=False, **kw)


def _two_runs(out):
    """Run 1: plain cases; run 2: other options (mode=extra adds the optional output z)."""
    base = [{"label": "boom", "mode": "raise"}]
    execute(expand(Study("a", "demo", cases=base, grid={"x": [0.5, 1.0]})), _opts(out))
    execute(expand(Study("b", "demo", params={"mode": "extra"}, grid={"x": [1.5, 2.0]})),
            _opts(out))


@pytest.fixture
def two_versions(out, monkeypatch):
    """Dataset of demo v1 (two runs) and demo v2 (outputs changed: one more column)."""
    _two_runs(out)
    v2 = replace(demo_task.TASK, version="2",
                 outputs=demo_task.OUTPUTS + (Output("w", "float", "s", doc="never set"),))
    monkeypatch.setattr(demo_task, "TASK", v2)
    execute(expand(Study("c", "demo", grid={"x": [3.0, 4.0, 5.0]})), _opts(out))
    return out / "results"


def _as_contract(t: pa.Table, schema: pa.Schema) -> pd.DataFrame:
    """A reader's table cast to the contract's types, as pandas, rows in case_id order."""
    plain = pa.schema([pa.field(f.name, f.type) for f in schema])
    df = t.select(plain.names).cast(plain).to_pandas(types_mapper=_nullable)
    return df.sort_values("case_id").reset_index(drop=True)


@pytest.mark.parametrize("version", ["1", "2"])
def test_every_reader_returns_what_load_results_returns(two_versions, version, monkeypatch):
    duckdb = pytest.importorskip("duckdb")
    pl = pytest.importorskip("polars")
    root = two_versions
    d = dataset_dir("demo", version, root)
    want = load_results("demo", root, latest=False, version=version)
    assert len(want) == (5 if version == "1" else 3)
    spec = demo_task.TASK if version == "2" else replace(demo_task.TASK, outputs=(
        demo_task.OUTPUTS))
    schema = contract_schema(spec.params, spec.outputs)
    assert list(want.columns) == schema.names
    readers = {
        "pandas": pa.Table.from_pandas(pd.read_parquet(d), preserve_index=False),
        "pyarrow.dataset": ds.dataset(d).to_table(),
        "duckdb": duckdb.sql(f"SELECT * FROM read_parquet('{d}/**/*.parquet')").arrow(),
        "polars": pl.read_parquet(d).to_arrow(),
    }
    expected = want.sort_values("case_id").reset_index(drop=True)
    for name, t in readers.items():
        if not isinstance(t, pa.Table):  # duckdb may hand back a record batch reader
            t = t.read_all()
        assert t.column_names == schema.names, name
        got = _as_contract(t, schema)
        pd.testing.assert_frame_equal(got, expected, check_dtype=False, obj=name)
    assert pd.read_parquet(d).dtypes.to_dict() == want.dtypes.to_dict()


def test_pandas_metadata_lists_only_the_columns_it_restores(two_versions):
    """Each part's pandas metadata names just the nullable int/bool columns (the others come
    back from their Arrow types alone), and plain pandas still restores every dtype."""
    import json

    part = next(dataset_dir("demo", "2", two_versions).glob("part-*.parquet"))
    schema = pq.read_schema(part)
    listed = {c["name"]: c["numpy_type"] for c in json.loads(schema.metadata[b"pandas"])[
        "columns"]}
    want = {f.name: {pa.int64(): "Int64", pa.bool_(): "boolean"}[f.type] for f in schema
            if f.type in (pa.int64(), pa.bool_())}
    assert listed == want and "iterations" in listed and "x" not in listed
    plain = pd.read_parquet(part)
    assert str(plain["iterations"].dtype) == "Int64" and plain["x"].dtype == np.float64
    assert list(plain.columns) == schema.names


def test_old_version_rows_stay_readable(two_versions):
    root = two_versions
    both = load_results("demo", root)
    assert set(both.task_version) == {"1", "2"} and len(both) == 8
    assert "w" in both and both.loc[both.task_version == "2", "w"].isna().all()
    assert tasks_in(root) == ["demo"]


def test_parts_share_one_schema_with_units_as_field_metadata(two_versions):
    d = dataset_dir("demo", "1", two_versions)
    parts = sorted(d.glob("part-*.parquet"))
    assert len(parts) >= 2
    schemas = [pq.read_schema(p) for p in parts]
    assert all(s.equals(schemas[0], check_metadata=False) for s in schemas)
    assert all([f.metadata for f in s] == [f.metadata for f in schemas[0]] for s in schemas)
    pa.unify_schemas(schemas)  # never a type clash between parts
    s = schemas[0]
    assert all(b"unit" in (f.metadata or {}) for f in s)
    assert s.field("y").metadata[b"unit"] == b"m" and s.field("x").metadata[b"unit"] == b"m"
    assert s.field("wall_time_s").metadata[b"unit"] == b"s"
    assert s.field("y").type == pa.float64() and s.field("z").type == pa.int64()
    assert s.field("y_positive").type == pa.bool_() and s.field("n").type == pa.int64()
    assert s.field("z").metadata[b"role"] == b"output"


def test_contract_breaks_fail_the_case_and_ints_fit_float_columns(out):
    cases = expand(Study("s", "demo", cases=[{"label": m, "mode": m} for m in
                                             ("undeclared", "badtype", "int_y")]))
    s = execute(cases, _opts(out))
    assert s.counts["failed"] == 2 and s.counts["ok"] == 1
    df = load_results("demo", out / "results").set_index("label")
    assert "undeclared output(s) ['q']" in df.at["undeclared", "message"]
    assert "'z' = 'three' (str) is not of declared type int" in df.at["badtype", "message"]
    assert pd.isna(df.at["badtype", "y"]) and "q" not in df
    assert df.at["int_y", "status"] == "ok" and df.at["int_y", "y"] == 2.0
    assert load_table("demo", "front", out / "results").case_id.nunique() == 1


def test_tables_are_their_own_dataset_outside_the_task_folder(out):
    cases = expand(Study("s", "demo", grid={"x": [1.0, 2.0]}))
    execute(cases, _opts(out))
    d = dataset_dir("demo", "1", out / "results", "tables", "front")
    assert d == out / "tables" / "demo" / "front" / "v1"
    t = load_table("demo", "front", out / "results")
    got = pd.read_parquet(d).sort_values(["case_id", "row"]).reset_index(drop=True)
    pd.testing.assert_frame_equal(got, t, check_dtype=False)
    assert t.attrs["units"]["yk"] == "m" and len(t) == 6
    assert pq.read_schema(next(d.glob("part-*.parquet"))).field("yk").metadata[b"unit"] == b"m"
    # the task's dataset holds case rows only
    assert len(pd.read_parquet(dataset_dir("demo", "1", out / "results"))) == 2


def test_series_round_trip_equals_what_the_task_returned(out):
    cases = expand(Study("s", "demo", params={"n": 7}, grid={"x": [1.5, 0.5]}))
    execute(cases, _opts(out))
    case = cases[0]
    df = load_series("demo", case_id=case.case_id, root=out / "results")
    assert set(df.case_id) == {case.case_id}
    res = demo_task.run(case.params)
    assert set(df.series) == set(res.series)
    for name, s in res.series.items():
        part = df[df.series == name]
        assert set(part.unit) == {s.unit} and set(part.timeline) == {s.axis}
        comps = [""] if s.values.ndim == 1 else list(s.labels or ("x", "y", "z"))
        assert sorted(set(part.component)) == sorted(comps)
        for j, comp in enumerate(comps):
            c = part[part.component == comp]
            np.testing.assert_array_equal(c.timeline_value.to_numpy(), s.x)
            want = s.values if s.values.ndim == 1 else s.values[:, j]
            np.testing.assert_array_equal(c.value.to_numpy(), want)
    assert set(load_series("demo", root=out / "results").case_id) == {c.case_id for c in cases}
    # a forced rerun stores the series again; load_series gives the latest run only
    execute(cases, _opts(out, force=True))
    again = load_series("demo", case_id=case.case_id, root=out / "results")
    assert len(again) == len(df)


def test_store_series_off_writes_no_series(out):
    execute(expand(Study("s", "demo", grid={"x": [1.0]})), _opts(out, store_series=False))
    assert not (out / "series").exists()
    assert load_series("demo", root=out / "results").empty


# ------------------------------------------------ columnar batches store the same rows

TIMING = ["wall_time_s", "started_at", "worker_pid"]


def _stored(root, task):
    """Results, series and tables of a run as Arrow tables in case_id order (timing dropped)."""
    out = {}
    rdir = root / "results" / task
    res = pa.concat_tables([pq.read_table(p) for p in sorted(rdir.rglob("part-*.parquet"))])
    out["results"] = res.drop_columns(TIMING).sort_by("case_id")
    sdir = root / "series" / task
    parts = sorted(sdir.rglob("part-*.parquet"))
    if parts:
        s = pa.concat_tables([pq.read_table(p) for p in parts]).drop_columns(["started_at"])
        out["series"] = s.sort_by([("case_id", "ascending"), ("series", "ascending"),
                                   ("component", "ascending"),
                                   ("timeline_value", "ascending")])
    tdir = root / "tables" / task
    for p in sorted(tdir.glob("*")):
        t = pa.concat_tables([pq.read_table(q) for q in sorted(p.rglob("part-*.parquet"))])
        out[p.name] = t.drop_columns(["started_at"]).sort_by([("case_id", "ascending"),
                                                              ("row", "ascending")])
    return out


@pytest.mark.parametrize("task,study", [
    ("demo", Study("s", "demo", cases=[{"label": m, "mode": m} for m in
                                       ("extra", "undeclared", "badtype", "int_y",
                                        "not_converged")],
                   grid={"x": [0.5, -1.0, 2.0], "n": [3, 7]})),
    ("hydraulic_relief", Study("s", "hydraulic_relief",
                               grid={"Q_u": {"start": -0.003, "stop": 0.007, "num": 40}})),
])
def test_vectorized_columnar_rows_equal_case_by_case_rows(tmp_path, task, study):
    from pipeline.execute import BatchFinished, run_batch
    from tasks.result import RunContext

    cases = expand(study)
    a = execute(cases, _opts(tmp_path / "a"))
    b = execute(cases, _opts(tmp_path / "b", mode="vectorized", batch_cases=7))
    got, ref = _stored(tmp_path / "b", task), _stored(tmp_path / "a", task)
    assert set(got) == set(ref)
    for k in ref:
        assert got[k].schema == ref[k].schema, k
        assert got[k].equals(ref[k]), k
    assert a.counts == b.counts
    for cid, row in a.rows.items():  # the rows the summary keeps, as _row makes them
        assert {k: v for k, v in b.rows[cid].items() if k not in TIMING} == \
            {k: v for k, v in row.items() if k not in TIMING}
    # the vectorised path really was columnar
    assert isinstance(run_batch(cases[-3:], _opts(tmp_path / "c"), RunContext()),
                      BatchFinished)
    # a wrong output type or name breaks the contract of that case only
    if task == "demo":
        st = dict(zip(got["results"]["label"].to_pylist(),
                      got["results"]["status"].to_pylist(), strict=True))
        assert st["undeclared"] == st["badtype"] == "failed"
        assert st["extra"] == st["int_y"] == "ok" and st["not_converged"] == "not_converged"


def test_series_batch_equals_series_parts():
    from datetime import UTC, datetime

    from pipeline.store import series_batch, series_part

    items = []
    for k, p in enumerate([demo_task.DemoParams(x=0.5, n=4), demo_task.DemoParams(x=2.0)]):
        items.append((f"c{k}", datetime(2026, 1, 1, k, tzinfo=UTC), demo_task.run(p).series))
    ref = pa.concat_tables([series_part(*i) for i in items])
    got = series_batch(items)
    assert got.schema == ref.schema and got.equals(ref)


def test_batch_series_written_in_slices_hold_the_same_rows(tmp_path, monkeypatch):
    from pipeline import execute as ex

    cases = expand(Study("s", "demo", grid={"x": [0.5, -1.0, 2.0], "n": [3, 7]}))
    execute(cases, _opts(tmp_path / "a", mode="vectorized"))
    monkeypatch.setattr(ex, "SERIES_ROWS", 40)  # a case has 3 * n + 2 * n + ... rows
    execute(cases, _opts(tmp_path / "b", mode="vectorized"))
    parts = list((tmp_path / "b" / "series").rglob("part-*.parquet"))
    assert len(parts) > 3
    got, ref = _stored(tmp_path / "b", "demo"), _stored(tmp_path / "a", "demo")
    assert got["series"].equals(ref["series"])


def _mixed_series_items():
    """Cases with different series layouts: 1-D, labelled, unlabelled and points3d
    components, empty histories, no series at all, a series of no component."""
    from datetime import UTC, datetime

    from tasks.result import Series

    rng = np.random.default_rng(7)
    kinds = [
        lambda n: Series(rng.normal(size=n), rng.normal(size=n), "Pa"),
        lambda n: Series(np.arange(n, dtype=float), rng.normal(size=(n, 2)), "N",
                         axis="iteration", labels=("u", "v")),
        lambda n: Series(rng.normal(size=n), rng.normal(size=(n, 4)), "1"),
        lambda n: Series(np.arange(n, dtype=float), rng.normal(size=(n, 3)), "m",
                         kind="points3d"),
        lambda n: Series(rng.normal(size=n), np.zeros((n, 0)), "1"),
    ]
    items = []
    for k in range(40):
        names = rng.permutation(["a", "b", "c", "d"])[: rng.integers(0, 5)]
        series = {str(nm): kinds[rng.integers(0, len(kinds))](int(rng.integers(0, 6)))
                  for nm in names}
        items.append((f"case{k:02d}", datetime(2026, 1, 1, k % 24, tzinfo=UTC), series))
    return items


def test_series_block_equals_series_parts_for_mixed_layouts():
    from pipeline.store import SeriesBlock, series_part

    items = _mixed_series_items()
    ref = pa.concat_tables([series_part(*i) for i in items])
    block = SeriesBlock(items)
    assert block.num_rows == ref.num_rows > 100 and len(block) == len(items)
    assert block.table().equals(ref)
    for max_rows in (1, 17, 60, 10_000):
        slices = block.slices(max_rows)
        assert slices[0][0] == 0 and slices[-1][1] == len(items)
        assert all(a[1] == b[0] for a, b in zip(slices, slices[1:], strict=False))
        tables = [block.table(lo, hi) for lo, hi in slices]
        assert all(t.num_rows <= max_rows or hi - lo == 1
                   for t, (lo, hi) in zip(tables, slices, strict=True))
        assert pa.concat_tables(tables).equals(ref)
        dic = pa.concat_tables([block.table(lo, hi, dictionary=True).cast(ref.schema)
                                for lo, hi in slices])
        assert dic.equals(ref)
    assert block.slices(17, start=5)[0][0] == 5
    import pickle  # a worker process sends it arranged

    assert pickle.loads(pickle.dumps(SeriesBlock(items))).table().equals(ref)


def test_vectorised_series_parts_read_as_plain_strings_by_every_reader(tmp_path, monkeypatch):
    duckdb = pytest.importorskip("duckdb")
    pl = pytest.importorskip("polars")
    from pipeline import execute as ex

    cases = expand(Study("s", "demo", grid={"x": [0.5, -1.0, 2.0], "n": [3, 7]}))
    execute(cases, _opts(tmp_path / "a"))  # case by case: plain string tables
    monkeypatch.setattr(ex, "SERIES_ROWS", 40)
    execute(cases, _opts(tmp_path / "b", mode="vectorized"))
    plain = pq.read_schema(next((tmp_path / "a" / "series").rglob("part-*.parquet")))
    d = dataset_dir("demo", "1", tmp_path / "b" / "results", kind="series")
    parts = sorted(d.glob("part-*.parquet"))
    assert len(parts) > 3
    for p in parts:  # the contract schema: strings, units as field metadata
        schema = pq.read_schema(p)
        assert schema.equals(plain, check_metadata=False)
        assert [f.metadata for f in schema] == [f.metadata for f in plain]
        assert json_meta(schema)["units"] == json_meta(plain)["units"]
    want = load_series("demo", root=tmp_path / "b" / "results")
    key = ["case_id", "series", "component", "timeline_value"]
    case_by_case = load_series("demo", root=tmp_path / "a" / "results")
    pd.testing.assert_frame_equal(
        want.drop(columns="started_at").sort_values(key).reset_index(drop=True),
        case_by_case.drop(columns="started_at").sort_values(key).reset_index(drop=True))
    expected = want.sort_values(key).reset_index(drop=True)
    readers = {
        "pandas": pd.read_parquet(d),
        "pyarrow.dataset": ds.dataset(d).to_table().to_pandas(),
        "duckdb": duckdb.sql(f"SELECT * FROM read_parquet('{d}/*.parquet')").df(),
        "polars": pl.read_parquet(d).to_pandas(),
    }
    for name, df in readers.items():
        assert list(df.columns) == list(want.columns), name
        assert not isinstance(df["case_id"].dtype, pd.CategoricalDtype), name
        got = df.sort_values(key).reset_index(drop=True)
        for c in ("case_id", "series", "component", "timeline", "unit"):
            assert got[c].tolist() == expected[c].tolist(), (name, c)
        for c in ("timeline_value", "value"):  # bit for bit
            assert got[c].to_numpy().tobytes() == expected[c].to_numpy().tobytes(), (name, c)
        assert (pd.to_datetime(got.started_at, utc=True) == expected.started_at).all(), name


def json_meta(schema):
    import json

    return json.loads(schema.metadata[b"mechsweep"])


def test_cases_run_one_by_one_store_the_rows_series_part_makes(tmp_path):
    """The writer makes the tidy series rows of the cases it holds at once (a SeriesBlock);
    stored, each case's rows are those series_part makes of it, in the same order, with
    the same schema and metadata."""
    from pipeline.store import series_part

    cases = expand(Study("s", "demo", grid={"x": [0.5, -1.0, 2.0], "n": [3, 7]}))
    execute(cases, _opts(tmp_path, flush_every=100))
    parts = sorted((tmp_path / "series").rglob("part-*.parquet"))
    stored = pa.concat_tables([pq.read_table(p) for p in parts])
    rows = pa.concat_tables([pq.read_table(p, columns=["case_id", "started_at"])
                             for p in (tmp_path / "results").rglob("part-*.parquet")])
    starts = dict(zip(*rows.to_pydict().values(), strict=True))
    by_case = {c.case_id: demo_task.run(c.params).series for c in cases}
    order = list(dict.fromkeys(stored.column("case_id").to_pylist()))
    assert sorted(order) == sorted(by_case)
    ref = pa.concat_tables([series_part(cid, starts[cid], by_case[cid]) for cid in order])
    assert stored.select(ref.column_names).cast(ref.schema).equals(ref)
    assert stored.schema.field("value").metadata == ref.schema.field("value").metadata
