"""Strict switches, strict task fields and grids, max_cases: errors before any work."""

import time

import pytest
from hydra import compose, initialize_config_dir
from omegaconf import OmegaConf

from pipeline import paths
from pipeline.app import CONF_DIR, check_config, options_from_config
from pipeline.execute import ExecOptions
from pipeline.sweep import (
    Study,
    SweepError,
    count_cases,
    expand_all,
    studies_from_config,
)
from tests.conftest import DEMO_CONF
from tests.pipeline.test_app import cli


def composed(*overrides: str) -> dict:
    """The job config as the app sees it (Hydra's own override parsing)."""
    with initialize_config_dir(config_dir=CONF_DIR, version_base="1.3"):
        cfg = compose(config_name="config",
                      overrides=[f"hydra.searchpath=[file://{DEMO_CONF}]", *overrides])
    plain = OmegaConf.to_container(cfg, resolve=True)
    return {k: v for k, v in plain.items() if k != "hydra"}


def test_defaults_pass_the_schema():
    opts = options_from_config(composed("task=demo"))
    assert isinstance(opts, ExecOptions) and opts.resume and not opts.force
    assert opts.n_jobs == 2 and opts.backend == "loky"


@pytest.mark.parametrize("override,key", [
    ("force=no", "force"), ("record=off", "record"), ("resume=no", "resume"),
    ("progress=1", "progress"), ("force=yes", "force"), ("resume=True1", "resume")])
def test_booleans_only_true_or_false(override, key):
    with pytest.raises(SweepError) as e:
        check_config(composed("task=demo", override))
    msg = str(e.value)
    assert msg.startswith(f"{key} = ") and "must be true or false" in msg
    assert "\n" not in msg


@pytest.mark.parametrize("override", ["force=true", "force=false", "record=False",
                                      "resume=TRUE"])
def test_hydra_booleans_accepted(override):
    check_config(composed("task=demo", override))


@pytest.mark.parametrize("override,text", [
    ("fail_on=[faild]", "fail_on[0] = 'faild': unknown status"),
    ("retry=[failed,bogus]", "retry[1] = 'bogus': unknown status"),
    ("flush_every=2.5", "flush_every = 2.5"),
    ("flush_every=0", "flush_every = 0"),
    ("compact_min_parts=1", "compact_min_parts = 1"),
    ("compact_min_parts=many", "compact_min_parts = 'many'"),
    ("max_cases=true", "max_cases = True"),
    ("flush_seconds=fast", "flush_seconds = 'fast'"),
    ("parallel.n_jobs=true", "parallel.n_jobs = True"),
    ("parallel.backend=rocket", "parallel.backend = 'rocket'"),
    ("+parallel.n_job=2", "unknown key 'parallel.n_job'"),
    ("+verbose=true", "unknown key 'verbose'"),
])
def test_bad_switches_name_the_key(override, text):
    with pytest.raises(SweepError) as e:
        options_from_config(composed("task=demo", override))
    assert text in str(e.value)


def test_statuses_listed_in_error():
    with pytest.raises(SweepError,
                       match="allowed: ok, not_converged, infeasible, failed, timeout\\)"):
        check_config(composed("task=demo", "fail_on=[faild]"))


def test_retry_config_is_validated_and_mapped():
    cfg = composed("task=demo", "retry=[failed,not_converged]")
    assert check_config(cfg).retry == ["failed", "not_converged"]
    assert options_from_config(cfg).retry == ("failed", "not_converged")
    with pytest.raises(SweepError, match="unknown status"):
        check_config(composed("task=demo", "retry=[faild]"))
    assert options_from_config(composed("task=demo")).force is False  # retry=[] is fine


def _cases(*overrides):
    cfg = composed("task=demo", *overrides)
    return expand_all(studies_from_config(cfg, "demo"), max_cases=cfg["max_cases"])


@pytest.mark.parametrize("override,text", [
    ("task.x=true", "demo.x = True m: Input should be a valid number"),
    ("task.n=2.7", "demo.n = 2.7"),
    ("task.n=20.0", "demo.n = 20.0"),
    ("task.x='1.5'", "demo.x = '1.5'"),
    ("+grid.n={start:2,stop:10,num:2.7}", "num = 2.7 must be a whole number"),
    ("+grid.x={start:0,stop:1,nmu:4}", "unknown keys ['nmu']"),
    ("+grid.x={start:true,stop:1,num:4}", "start = True must be a finite number"),
    ("+grid.x={start:0,stop:1,num:true}", "num = True must be a whole number"),
    ("+grid.n=[10,20.5]", "demo.n = 20.5"),
])
def test_strict_task_fields_and_grids(override, text):
    with pytest.raises(SweepError) as e:
        _cases(override)
    assert text in str(e.value)


def test_int_for_float_and_integral_num_accepted():
    cases = _cases("task.x=1", "+grid.n={start:10,stop:20,num:3.0}")
    assert [c.params.n for c in cases] == [10, 15, 20]
    assert all(isinstance(c.params.x, float) and c.params.x == 1.0 for c in cases)


def test_max_cases_counts_before_making_cases():
    t0 = time.perf_counter()
    with pytest.raises(SweepError, match=r"1,000,000,000 cases .* max_cases = 1,000,000"):
        _cases("+grid.x={start:0,stop:1,num:1e9}")
    assert time.perf_counter() - t0 < 30  # no billion-element array was made
    with pytest.raises(SweepError, match=r"has 6 cases .* max_cases = 5; set max_cases=6"):
        _cases("+grid.x=[0,1,2]", "+grid.n=[10,20]", "max_cases=5")
    assert len(_cases("+grid.x=[0,1,2]", "+grid.n=[10,20]", "max_cases=6")) == 6


def test_count_cases_matches_expansion():
    s = Study("s", "demo", cases=[{"label": "c", "grid": {"x": [1.0, 2.0]}}, {"x": 3.0}],
              grid={"x": {"start": 0, "stop": 1, "step": 0.25}, "n": [10, 20]})
    assert count_cases(s) == 2 + 1 + 5 * 2
    assert len(expand_all([s])) == count_cases(s)


def test_strict_switch_on_the_command_line_is_one_line_error(out):
    r = cli(out, "task=demo", "force=no")
    assert r.returncode == 2
    assert r.stderr.strip() == "mechsweep: error: force = 'no': must be true or false"
    assert not (out / "results").exists()
    r = cli(out, "task=demo", "+grid.x={start:0,stop:1,num:1e9}")
    assert r.returncode == 2 and "more than max_cases" in r.stderr


def test_parallel_schema_maps_onto_exec_options_and_every_preset_passes():
    from pipeline.app import ParallelConfig

    assert set(ParallelConfig.model_fields) <= set(ExecOptions.__dataclass_fields__)
    presets = sorted(p.stem for p in (paths.CONF_DIR / "parallel").glob("*.yaml"))
    assert "loky" in presets
    for name in presets:
        opts = options_from_config(composed("task=demo", f"parallel={name}"))
        assert isinstance(opts, ExecOptions)
