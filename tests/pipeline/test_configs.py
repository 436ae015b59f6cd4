"""Every config composes, every study expands, and task yamls equal the Params defaults."""


import pytest
import yaml
from hydra import compose, initialize_config_dir
from omegaconf import OmegaConf

from pipeline.paths import CONF_DIR
from pipeline.sweep import expand_all, studies_from_config, study_names
from tasks import registry

CONF = CONF_DIR
TASK_FILES = sorted((CONF / "task").glob("*.yaml"))
EXPERIMENTS = sorted(p.stem for p in (CONF / "experiment").glob("*.yaml"))


@pytest.mark.parametrize("path", TASK_FILES, ids=[p.stem for p in TASK_FILES])
def test_task_yaml_matches_params_defaults(path):
    spec = registry.get(path.stem)
    values = yaml.safe_load(path.read_text()) or {}
    defaults = spec.params().to_dict()
    assert set(values) == set(defaults), "task yaml must list every field, and only fields"
    params = spec.params.from_mapping(values)
    assert params.to_dict() == defaults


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
    studies = studies_from_config(plain, None, study_names(choices))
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
