"""Reading conf/ as the tests need it: a task file's overrides, a study file's task.

Task defaults live in the Params classes (Hydra reads them through ``task_defaults``);
``conf/task/<task>.yaml`` holds notes and only the values that differ from the code, and a
study file names its task once, in its defaults list (``- /task@params: <task>``).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import yaml

CONF = Path(__file__).resolve().parents[1] / "conf"


def task_overrides(task: str) -> dict[str, Any]:
    """The values ``conf/task/<task>.yaml`` sets over the code's defaults (often none)."""
    raw = yaml.safe_load((CONF / "task" / f"{task}.yaml").read_text()) or {}
    raw.pop("defaults", None)
    return raw


def study_task(study: dict[str, Any]) -> str:
    """The task a parsed study file composes into its params."""
    tasks = [d["/task@params"] for d in study.get("defaults", [])
             if isinstance(d, dict) and "/task@params" in d]
    assert len(tasks) == 1, "a study names its task once, in its defaults list"
    return tasks[0]
