"""The robot study files name valid cases, and their paper rows name stored columns."""

import itertools
from pathlib import Path

import numpy as np
import pytest
import yaml

from tasks.registry import get
from tasks.robot.params import RobotParams
from tests.confread import study_task, task_overrides

CONF = Path(__file__).resolve().parents[3] / "conf"
STUDIES = sorted((CONF / "study").glob("robot_*.yaml"))
TASK = get("robot_design")


@pytest.mark.parametrize("path", STUDIES, ids=lambda p: p.stem)
def test_study_cases_validate(path: Path) -> None:
    study = yaml.safe_load(path.read_text())
    assert study_task(study) == "robot_design"
    base = {**task_overrides("robot_design"), **(study.get("params") or {})}
    cases = [{k: v for k, v in c.items() if k != "label"} for c in study.get("cases", [])]
    grid = study.get("grid") or {}
    cases += [dict(zip(grid, combo, strict=True))
              for combo in itertools.product(*grid.values())]
    assert cases
    for c in cases:
        RobotParams.from_mapping({**base, **c})
    labels = {c["label"] for c in study.get("cases", [])}
    for row in study.get("paper", []):
        assert row["case"] in labels


def test_paper_rows_name_outputs_of_their_mode() -> None:
    study = yaml.safe_load((CONF / "study" / "robot_design_paper.yaml").read_text())
    cases = {c["label"]: c for c in study["cases"]}
    # the evaluate cases are cheap: run them and check every column they are compared on
    for label, c in cases.items():
        if c.get("mode") != "evaluate":
            continue
        over = {k: v for k, v in c.items() if k != "label"}
        res = TASK.run(RobotParams.from_mapping(over))
        for row in study["paper"]:
            if row["case"] == label:
                assert row["column"] in res.scalars
                assert res.units[row["column"]] == row["unit"]
                assert np.isfinite(res.scalars[row["column"]])


def test_output_names_do_not_clash_with_params() -> None:
    """The store puts params and outputs in one row: names must differ."""
    res = TASK.run(RobotParams(mode="pareto", pop_size=4, n_gen=1, max_iter=3))
    assert not set(res.scalars) & set(RobotParams.model_fields)
