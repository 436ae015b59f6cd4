"""The package installs anywhere: configs ship in the wheel, one case runs from an empty folder."""

import os
import subprocess
import sys
import tomllib
import venv
import zipfile
from pathlib import Path

import pytest
from setuptools import find_packages

from pipeline import paths
from tests.conftest import ROOT

PYPROJECT = tomllib.loads((ROOT / "pyproject.toml").read_text())


def test_every_package_is_listed_for_the_wheel():
    listed = set(PYPROJECT["tool"]["setuptools"]["packages"])
    found = set(find_packages(where=str(ROOT), include=["pipeline*", "tasks*"]))
    assert found | {"pipeline.conf"} == listed
    assert PYPROJECT["tool"]["setuptools"]["package-dir"] == {"pipeline.conf": "conf"}


def test_conf_dir_in_a_checkout_is_the_top_level_conf():
    assert paths.CONF_DIR == ROOT / "conf"
    assert (paths.CONF_DIR / "config.yaml").is_file()


def test_metadata_python_versions_license_typed():
    proj = PYPROJECT["project"]
    assert proj["requires-python"] == ">=3.11"
    for v in ("3.11", "3.12", "3.13"):
        assert f"Programming Language :: Python :: {v}" in proj["classifiers"]
    assert "MIT License" in (ROOT / "LICENSE").read_text()
    assert (ROOT / "pipeline" / "py.typed").exists() and (ROOT / "tasks" / "py.typed").exists()


def _run(cmd, cwd, timeout=1800, env=None):
    r = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True, timeout=timeout, env=env)
    assert r.returncode == 0, f"{cmd}\n{r.stdout[-3000:]}\n{r.stderr[-3000:]}"
    return r


@pytest.mark.slow
def test_wheel_installs_into_fresh_venv_and_runs_from_empty_folder(tmp_path):
    wheels = tmp_path / "wheels"
    _run([sys.executable, "-m", "pip", "wheel", "--no-deps", "-w", str(wheels), str(ROOT)],
         cwd=tmp_path)
    (whl,) = wheels.glob("mechsweep-*.whl")
    names = zipfile.ZipFile(whl).namelist()
    assert "pipeline/conf/config.yaml" in names and "pipeline/py.typed" in names
    shipped = {n.removeprefix("pipeline/conf/") for n in names if n.startswith("pipeline/conf/")}
    repo = {str(p.relative_to(ROOT / "conf")) for p in (ROOT / "conf").rglob("*.yaml")}
    assert repo <= shipped, f"configs missing from the wheel: {sorted(repo - shipped)}"
    env_dir = tmp_path / "venv"
    venv.create(env_dir, with_pip=True)
    py = env_dir / "bin" / "python"
    # nothing of the checkout on the path (PYTHONPATH would make pip see it as installed)
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "MECHSWEEP_TASKS")}
    _run([str(py), "-m", "pip", "install", "-q", str(whl), "-c", str(ROOT / "constraints.txt")],
         cwd=tmp_path, env=env)
    empty = tmp_path / "empty"
    empty.mkdir()
    r = _run([str(py), "-c", "import pipeline.paths as p; print(p.CONF_DIR)"], cwd=empty,
             env=env)
    assert Path(r.stdout.strip()).is_relative_to(env_dir), "configs come from the install"
    r = _run([str(py), "-m", "pipeline", "task=hydraulic_relief", "progress=false"],
             cwd=empty, env=env)
    assert "ran 1 case(s)" in r.stdout and "ok=1" in r.stdout
    assert list((empty / "outputs" / "results" / "hydraulic_relief").rglob("*.parquet"))
    assert list((empty / "outputs" / "hydra" / "runs").iterdir())
    r = _run([str(py), "-m", "pipeline", "--help"], cwd=empty, env=env)
    assert r.stdout.startswith("mechsweep: ")
