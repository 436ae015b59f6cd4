"""Every config composes, every study expands, and task defaults come from the Params."""


import pytest
import yaml
from hydra import compose, initialize_config_dir
from omegaconf import OmegaConf

from pipeline.paths import CONF_DIR
from pipeline.sweep import expand_all, studies_from_config, study_names, study_tasks
from tasks import registry

CONF = CONF_DIR
TASK_FILES = sorted((CONF / "task").glob("*.yaml"))
EXPERIMENTS = sorted(p.stem for p in (CONF / "experiment").glob("*.yaml"))


@pytest.mark.parametrize("path", TASK_FILES, ids=[p.stem for p in TASK_FILES])
def test_task_yaml_keeps_only_what_differs_from_the_code(path):
    """The Params class is the one source of defaults: a task yaml starts from it and
    may only set fields to values other than the code's (calibration overrides)."""
    spec = registry.get(path.stem)
    values = yaml.safe_load(path.read_text()) or {}
    assert values.pop("defaults") == [{"/task_defaults@_here_": path.stem}, "_self_"]
    defaults = spec.params().to_dict()
    assert set(values) <= set(defaults), "a task yaml may only set the task's fields"
    merged = spec.params.from_mapping(values).to_dict()
    same = sorted(k for k in values if merged[k] == defaults[k])
    assert not same, f"restates the code's defaults: {same}"


@pytest.mark.parametrize("path", TASK_FILES, ids=[p.stem for p in TASK_FILES])
def test_composed_task_node_is_the_params_defaults(path):
    """`task=<t>` composes every field with the Params default (plus the yaml's overrides),
    so `task.<field>=...` overrides any field without a `+`."""
    spec = registry.get(path.stem)
    overrides = {k: v for k, v in (yaml.safe_load(path.read_text()) or {}).items()
                 if k != "defaults"}
    with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
        cfg = compose(config_name="config", overrides=[f"task={path.stem}"])
    node = OmegaConf.to_container(cfg.task)
    assert spec.params.from_mapping(node).to_dict() == \
        spec.params.from_mapping(overrides).to_dict()
    assert set(node) == set(spec.params.model_fields)


def test_a_study_names_its_task_once():
    """Study files name their task only in their defaults list, and carry no empty params."""
    for path in sorted((CONF / "study").glob("*.yaml")):
        raw = yaml.safe_load(path.read_text())
        tasks = [d["/task@params"] for d in raw["defaults"]
                 if isinstance(d, dict) and "/task@params" in d]
        assert len(tasks) == 1, path.name
        assert "task" not in raw, f"{path.name}: task named twice"
        assert raw.get("params", None) != {}, f"{path.name}: empty params"


def test_a_user_searchpath_keeps_the_task_defaults(tmp_path):
    """Overriding hydra.searchpath (as the tests' demo configs do) keeps mechsweep://."""
    with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
        cfg = compose(config_name="config", overrides=[
            "task=hydraulic_relief", f"hydra.searchpath=[file://{tmp_path}]",
            "task.Q_u=0.001"])
    assert cfg.task.Q_u == 0.001
    assert cfg.task.p_S == registry.get("hydraulic_relief").params().p_S


def test_every_registered_task_has_a_config():
    have = {p.stem for p in TASK_FILES}
    builtin = {n for n in registry.available() if registry.module_of(n).startswith("tasks.")}
    assert builtin <= have


@pytest.mark.parametrize("name", EXPERIMENTS)
def test_experiment_composes_and_expands(name):
    with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
        cfg = compose(config_name="config", overrides=[f"experiment={name}"],
                      return_hydra_config=True)
    choices = OmegaConf.to_container(cfg.hydra.runtime.choices)
    plain = {k: v for k, v in OmegaConf.to_container(cfg).items() if k != "hydra"}
    studies = studies_from_config(plain, None, study_names(choices), study_tasks(choices))
    for s in studies:
        assert (CONF / "study" / f"{s.name}.yaml").exists(), "a study is named after its file"
    cases = expand_all(studies)
    assert cases
    labels = {(c.study, c.label) for c in cases}
    for s in studies:
        for r in s.paper:
            assert (s.name, r.case) in labels, f"paper row names unknown case {r.case!r}"


def test_paper_experiment_includes_every_headline_study():
    paper = yaml.safe_load((CONF / "experiment" / "paper.yaml").read_text())
    included = {next(iter(d.values())) for d in paper["defaults"] if isinstance(d, dict)}
    headline = {p.stem for p in (CONF / "study").glob("*_paper.yaml")}
    assert headline <= included


def test_app_keeps_study_parsing_names():
    """report.py and old callers import these from pipeline.app; they live in sweep.py."""
    from pipeline import app, sweep

    assert app.studies_from_config is sweep.studies_from_config
    assert app.study_names is sweep.study_names
    assert str(CONF_DIR) == app.CONF_DIR


def test_sweep_does_not_import_app_or_report():
    import subprocess
    import sys

    code = ("import sys, pipeline.sweep, pipeline.paths; "
            "print(sorted(m for m in sys.modules if m in ('pipeline.app', 'pipeline.report')))")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                       cwd=CONF.parent, check=True)
    assert r.stdout.strip() == "[]"


def test_study_keys_come_from_the_study_type():
    from dataclasses import fields

    from pipeline.sweep import STUDY_KEYS, Study, SweepError

    assert set(STUDY_KEYS) == {f.name for f in fields(Study)} - {"name"}
    with pytest.raises(SweepError, match=r"unknown keys \['grdi'\]"):
        studies_from_config({"studies": {"s": {"task": "demo", "grdi": {}}}}, None)
    with pytest.raises(SweepError, match="grid must be a mapping"):
        studies_from_config({"studies": {"s": {"task": "demo", "grid": [1]}}}, None)
