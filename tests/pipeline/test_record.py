"""Recordings: series round trip, readable blueprints (one unit and one timeline per view,
case text), one blueprint per layout built when first opened, no temporary file survives,
the writer does without rerun's slow Python import."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from rerun.chunk import RrdReader

from pipeline import record
from tasks.result import Series

PROPS = {"task": "demo", "label": "x=1", "status": "ok", "message": "converged"}


def _series() -> dict[str, Series]:
    t = np.linspace(0.0, 0.5, 41)
    it = np.arange(7.0)
    return {
        "wheel/load": Series(t, np.c_[np.sin(t), np.cos(t)], "N", labels=("L", "R")),
        "wheel/side_force": Series(t, 3.0 * t, "N"),
        "wheel/displacement": Series(t, 1e-3 * t**2, "m"),
        "chassis/heave": Series(t, -t, "m"),
        "trajectory/path": Series(t, np.c_[t, 2 * t, t**2], "m", kind="points3d"),
        "solver/residual": Series(it, 10.0 ** -it, "1", axis="iteration"),
        "solver/mu": Series(it, 1.0 / (it + 1.0), "1", axis="iteration"),
        "solver/x": Series(it, np.c_[it, it**2], "m", axis="iteration", labels=("a", "b")),
    }


def _blueprint(rbl: Path) -> tuple[list[dict], str]:
    """(views as {class, name, contents}, time panel timeline) read from a saved .rbl."""
    reader = RrdReader(rbl)
    (store,) = reader.blueprints()
    views: dict[str, dict] = {}
    timeline = ""
    for ch in reader.stream(store=store):
        d = ch.to_record_batch().to_pydict()
        path = ch.entity_path
        if path.startswith("/view/") and path.endswith("/ViewContents"):
            views.setdefault(path.split("/")[2], {})["contents"] = d["ViewContents:query"][-1]
        elif path.startswith("/view/") and path.count("/") == 2:
            v = views.setdefault(path.split("/")[2], {})
            v["class"] = d["ViewBlueprint:class_identifier"][-1]
            v["name"] = d["ViewBlueprint:display_name"][-1]
        elif path == "/time_panel" and d.get("TimePanelBlueprint:timeline"):
            timeline = d["TimePanelBlueprint:timeline"][-1]
            timeline = timeline[0] if isinstance(timeline, list) else timeline
    for v in views.values():  # components may come as one-element lists
        for k in ("class", "name"):
            if isinstance(v[k], list):
                v[k] = v[k][0]
    return list(views.values()), timeline


def test_roundtrip_of_every_series_kind(tmp_path):
    series = _series()
    path = record.write_recording("demo", "c1", series, PROPS, root=tmp_path)
    assert path == record.recording_path("demo", "c1", tmp_path) and path.exists()
    rec = record.read_recording(path)
    for name, s in series.items():
        got = rec[name]
        rtol = 1e-6 if s.kind == "points3d" else 0.0  # positions are float32 in rerun
        np.testing.assert_allclose(got["values"], s.values, rtol=rtol, atol=0.0)
        np.testing.assert_allclose(got[s.axis], s.x, atol=1e-9)  # durations in whole ns
    assert list(rec["wheel/load"]["names"]) == ["load L [N]", "load R [N]"]
    assert list(rec["chassis/heave"]["names"]) == ["heave [m]"]


def test_case_metadata_is_a_text_document(tmp_path):
    path = record.write_recording("demo", "c1", _series(), PROPS, root=tmp_path)
    text = str(record.read_recording(path)["case"]["text"][0])
    for k, v in PROPS.items():
        assert f"{k}: {v}" in text
    assert "case_id: c1" in text
    bp = record.recording_blueprint(path)
    assert bp is not None and bp.parent == path.parent and f"blueprint: {bp.name}" in text
    views, _ = _blueprint(bp)
    assert any(v["class"] == "TextDocument" and v["contents"] == ["$origin/**"]
               for v in views)


def test_blueprint_one_unit_and_one_timeline_per_view(tmp_path):
    series = _series()
    path = record.write_recording("demo", "c1", series, PROPS, root=tmp_path)
    views, timeline = _blueprint(record.recording_blueprint(path))
    assert timeline == "t"  # the case has time histories: the viewer opens on t
    by_entity = {f"/{n}": s for n, s in series.items()}
    plots = [v for v in views if v["class"] == "TimeSeries"]
    # the wheel group holds N and m series: two views, each of one unit, named with it
    wheel = sorted((v for v in plots if "/wheel/" in v["contents"][0]),
                   key=lambda v: len(v["contents"]))
    assert [set(v["contents"]) for v in wheel] == [{"/wheel/displacement"},
                                                  {"/wheel/load", "/wheel/side_force"}]
    assert wheel[0]["name"].startswith("wheel [m]") and wheel[1]["name"].startswith("wheel [N]")
    for v in plots:
        units = {by_entity[e].unit for e in v["contents"]}
        axes = {by_entity[e].axis for e in v["contents"]}
        assert len(units) == 1 and f"[{units.pop()}]" in v["name"]
        assert axes == {"t"}  # a time series view only shows the active timeline
    # iteration-timeline data are static bar charts, so the views are never empty
    bars = [v for v in views if v["class"] == "BarChart"]
    assert sorted(sorted(v["contents"]) for v in bars) == [
        ["/bars/solver/mu"], ["/bars/solver/residual"],  # dimensionless: one view each
        ["/bars/solver/x/a", "/bars/solver/x/b"]]
    assert all("vs iteration" in v["name"] for v in bars)
    rec = RrdReader(path)
    static = {ch.entity_path for ch in rec.stream() if ch.is_static}
    assert {"/bars/solver/residual", "/bars/solver/x/a", "/case"} <= static
    (space,) = [v for v in views if v["class"] == "3D"]
    assert set(space["contents"]) == {"/trajectory/path", "/trajectory/path_path"}


def test_iteration_only_case_opens_on_iteration(tmp_path):
    it = np.arange(5.0)
    series = {"pressure/p": Series(it, it, "Pa", axis="iteration"),
              "flow": Series(it, np.c_[it, it], "m^3/s", axis="iteration", labels=("a", "b"))}
    path = record.write_recording("demo", "c2", series, PROPS, root=tmp_path)
    views, timeline = _blueprint(record.recording_blueprint(path))
    assert timeline == "iteration"
    assert sorted(v["name"] for v in views if v["class"] == "TimeSeries") == [
        "flow [m^3/s]", "pressure [Pa]: p"]
    assert not [v for v in views if v["class"] == "BarChart"]


def test_many_views_go_to_tabs_by_group(tmp_path):
    t = np.linspace(0.0, 1.0, 5)
    series = {f"g{i}/{u}": Series(t, t, u) for i in range(4) for u in ("m", "N", "rad")}
    path = record.write_recording("demo", "c3", series, PROPS, root=tmp_path)
    views, _ = _blueprint(record.recording_blueprint(path))
    assert len([v for v in views if v["class"] == "TimeSeries"]) == 12
    reader = RrdReader(record.recording_blueprint(path))
    names = [ch.to_record_batch().to_pydict()["ContainerBlueprint:display_name"][-1]
             for ch in reader.stream(store=reader.blueprints()[0])
             if "ContainerBlueprint:display_name" in ch.to_record_batch().schema.names]
    flat = sorted(n[0] if isinstance(n, list) else n for n in names)
    assert flat == ["case, g0, g1", "g2, g3"]  # 7 and 6 views: no group cut in two


def test_blueprint_built_once_per_layout_when_first_opened(tmp_path, monkeypatch):
    calls = []
    real = record.build_blueprint
    monkeypatch.setattr(record, "build_blueprint", lambda s: calls.append(1) or real(s))
    monkeypatch.setattr(record, "_LAYOUTS", {})
    series = _series()
    paths = [record.write_recording("demo", f"c{i}", series, PROPS, root=tmp_path)
             for i in range(4)]
    other = {"only/one": Series(np.arange(3.0), np.ones(3), "s")}
    others = [record.write_recording("demo", f"d{i}", other, PROPS, root=tmp_path)
              for i in range(2)]
    folder = tmp_path / "demo"
    assert not calls and not list(folder.glob("*.rbl"))  # writers only describe the layout
    specs = sorted(folder.glob("blueprint-*.json"))
    assert len(specs) == 2
    texts = [p.read_text() for p in specs]
    bps = {record.recording_blueprint(p) for p in paths + others}
    assert len(calls) == 2 and len(bps) == 2  # one per layout, the first time it is opened
    assert sorted(bp.with_suffix(".json") for bp in bps) == specs
    # a second process (empty cache) neither rewrites the layout nor rebuilds its blueprint
    monkeypatch.setattr(record, "_LAYOUTS", {})
    record.write_recording("demo", "c9", series, PROPS, root=tmp_path)
    assert record.recording_blueprint(folder / "c9.rrd") in bps and len(calls) == 2
    assert [p.read_text() for p in specs] == texts


def test_layout_description_gives_the_same_blueprint(tmp_path):
    """The stand-in series read back from blueprint-<layout>.json give the views of the
    real series; a (n, 1) series is another layout than a (n,) one."""
    series = _series()
    record.write_recording("demo", "c1", series, PROPS, root=tmp_path)
    (spec,) = (tmp_path / "demo").glob("blueprint-*.json")
    data = json.loads(spec.read_text())
    key = tuple((n, k, u, a, tuple(sh), tuple(lb)) for n, k, u, a, sh, lb in data["series"])
    assert key == record._layout_key(series)
    stand_in = record._spec_series(key)
    assert record.view_specs(stand_in) == record.view_specs(series)
    assert record._bars_of(stand_in) == record._bars_of(series)
    t = np.arange(3.0)
    one = record._layout_key({"a/b": Series(t, t, "1", axis="iteration")})
    col = record._layout_key({"a/b": Series(t, t[:, None], "1", axis="iteration")})
    assert one != col


def test_blueprints_command_builds_every_missing_blueprint(tmp_path, capsys):
    record.write_recording("demo", "c1", _series(), PROPS, root=tmp_path)
    t = np.arange(3.0)
    record.write_recording("other", "c1", {"x": Series(t, t, "m")}, PROPS, root=tmp_path)
    assert record.main(["--blueprints", str(tmp_path)]) == 0
    built = sorted(tmp_path.rglob("blueprint-*.rbl"))
    assert [p.parent.name for p in built] == ["demo", "other"]
    assert capsys.readouterr().out.split() == [str(p) for p in built]
    assert record.build_blueprints([tmp_path]) == []  # nothing left to build


def test_read_only_folder_gets_a_temporary_blueprint(tmp_path, monkeypatch):
    path = record.write_recording("demo", "c1", _series(), PROPS, root=tmp_path)
    real = record._atomic_write

    def refuse_beside(target, write):
        if Path(target).parent == path.parent:
            raise PermissionError(13, "Read-only file system")
        real(target, write)

    monkeypatch.setattr(record, "_atomic_write", refuse_beside)
    bp = record.recording_blueprint(path)
    assert bp is not None and bp.parent != path.parent and bp.exists()
    views, timeline = _blueprint(bp)
    assert timeline == "t" and any(v["class"] == "TextDocument" for v in views)


def test_writing_does_not_import_rerun(tmp_path):
    """The writer needs only rerun's native module: ``import rerun`` takes 0.3-1 s."""
    code = ("import sys, numpy as np\n"
            "from pipeline import record\n"
            "from tasks.result import Series\n"
            "t = np.linspace(0, 1, 5)\n"
            "s = {'a/x': Series(t, np.c_[t, t], 'm', labels=('p', 'q')),\n"
            "     'a/it': Series(np.arange(3.0), np.ones(3), '1', axis='iteration'),\n"
            "     'p': Series(t, np.c_[t, t, t], 'm', kind='points3d')}\n"
            f"record.write_recording('demo', 'c1', s, {{'task': 'demo'}}, root={str(tmp_path)!r})\n"
            "print(sorted(m for m in sys.modules if m.split('.')[0] == 'rerun'))\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True, cwd=Path(__file__).resolve().parents[2])
    assert out.stdout.strip() == "[]"
    rec = record.read_recording(tmp_path / "demo" / "c1.rrd")
    np.testing.assert_array_equal(rec["a/x"]["values"][:, 1], np.linspace(0, 1, 5))


def _dead_pid() -> int:
    p = subprocess.Popen([sys.executable, "-c", "pass"])
    p.wait()
    return p.pid


def test_stale_temp_files_are_cleaned_on_next_write(tmp_path, monkeypatch):
    monkeypatch.setattr(record, "_CLEANED", {})
    folder = tmp_path / "demo"
    folder.mkdir()
    host = record._HOST
    dead = folder / f".tmp-{_dead_pid()}-0a1b2c3d@{host}@x.rrd"
    old = folder / f".tmp-{os.getpid()}-0a1b2c3e@{host}@y.rrd"  # live pid but too old
    legacy = folder / ".tmp-12345-z.rrd"  # the former name scheme, old
    fresh = folder / f".tmp-{os.getpid()}-0a1b2c3f@{host}@z.rrd"  # being written now
    other_host = folder / f".tmp-{_dead_pid()}-0a1b2c40@not-{host}@w.rrd"
    for p in (dead, old, legacy, fresh, other_host):
        p.write_bytes(b"partial")
    past = time.time() - 2 * record.STALE_TMP_S
    os.utime(old, (past, past))
    os.utime(legacy, (past, past))
    record.write_recording("demo", "c1", _series(), PROPS, root=tmp_path)
    left = {p.name for p in folder.iterdir() if p.name.startswith(".tmp-")}
    assert left == {fresh.name, other_host.name}  # another host's pid cannot be checked


def test_failed_write_leaves_no_temp_file(tmp_path, monkeypatch):
    def broken(chunks, path, *args):
        Path(path).write_bytes(b"half a file")
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(record, "_write_rrd", broken)
    with pytest.raises(OSError, match="No space left"):
        record.write_recording("demo", "c1", _series(), PROPS, root=tmp_path)
    names = [p.name for p in (tmp_path / "demo").iterdir()]
    assert not [n for n in names if n.startswith(".tmp-")]
    assert "c1.rrd" not in names


def test_no_series_writes_nothing(tmp_path):
    assert record.write_recording("demo", "c1", {}, PROPS, root=tmp_path) is None
    assert not (tmp_path / "demo").exists()


def test_viewer_command_adds_the_blueprint_once(tmp_path):
    series = _series()
    a = record.write_recording("demo", "a", series, PROPS, root=tmp_path)
    b = record.write_recording("demo", "b", series, PROPS, root=tmp_path)
    cmd = record.viewer_command([str(a), str(b), "--renderer", "vulkan"])
    assert Path(cmd[0]).name == "rerun"
    assert cmd[1:] == [str(a), str(b), "--renderer", "vulkan",
                       str(record.recording_blueprint(a))]


def test_bar_chart_columns_are_rerun_s_own():
    """The bar-chart components built with pyarrow equal rerun's ``rr.BarChart`` ones
    (types and values), so the writer needs no ``import rerun``."""
    import rerun as rr

    x = np.arange(5.0)
    v = 10.0 ** -x
    ours = record._bar_components(v, x, 1, 2)
    w = 0.8 / 2
    ref = rr.BarChart(v, abscissa=x + 0.5 * w, widths=np.full(5, w, dtype=np.float32),
                      color=record._PALETTE[1])
    for b in ref.as_component_batches():
        name = b.component_descriptor().component.split(":")[-1]
        (key,) = [k for k in ours if k[1] == name]
        got = ours[key]
        d = b.component_descriptor()
        assert (d.archetype, d.component_type) == ("rerun.archetypes.BarChart",
                                                   f"rerun.components.{key[2]}")
        assert got.type.value_type == b.as_arrow_array().type
        assert got.to_pylist() == [b.as_arrow_array().to_pylist()]
