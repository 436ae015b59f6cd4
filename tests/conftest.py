"""Shared test setup: register the demo task (also for worker processes and subprocesses)."""

from __future__ import annotations

import os
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
DEMO_CONF = ROOT / "tests" / "pipeline" / "conf"
_demo = "demo=tests.pipeline.demo_task"
if _demo not in os.environ.get("MECHSWEEP_TASKS", ""):
    os.environ["MECHSWEEP_TASKS"] = ",".join(
        filter(None, [os.environ.get("MECHSWEEP_TASKS", ""), _demo]))
os.environ["PYTHONPATH"] = os.pathsep.join(
    filter(None, [str(ROOT), os.environ.get("PYTHONPATH", "")]))
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))


@pytest.fixture
def out(tmp_path: Path) -> Path:
    """A fresh output_dir for one test."""
    return tmp_path / "outputs"
