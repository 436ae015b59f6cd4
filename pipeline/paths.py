"""Where the shipped configuration lives, in a checkout and in an installed package.

The repository keeps its configs in the top-level ``conf/`` folder; the wheel maps that
folder into the package as ``pipeline/conf/`` (see ``pyproject.toml``). Everything that
reads a config file (the Hydra app, the report pages, the regression tolerances) takes
its path from :data:`CONF_DIR`.
"""

from __future__ import annotations

import os
import secrets
from pathlib import Path

PACKAGE_DIR = Path(__file__).resolve().parent


def _conf_dir() -> Path:
    """``pipeline/conf`` when installed from a wheel, else the checkout's ``conf/``."""
    shipped = PACKAGE_DIR / "conf"
    if (shipped / "config.yaml").is_file():
        return shipped
    return PACKAGE_DIR.parent / "conf"


CONF_DIR: Path = _conf_dir()


def run_token() -> str:
    """A short token unique to one run (pid and 4 random hex digits), for run folder names.

    With the microseconds of the start time it keeps two runs apart that start together,
    also on two hosts writing into one shared ``output_dir``.
    """
    return f"{os.getpid()}-{secrets.token_hex(2)}"


def register_resolvers() -> None:
    """Register ``${run_token:}`` with OmegaConf (cached: one value per composed config)."""
    from omegaconf import OmegaConf

    if not OmegaConf.has_resolver("run_token"):
        OmegaConf.register_new_resolver("run_token", run_token, use_cache=True)


def register_configs() -> None:
    """``${run_token:}`` and the task-defaults config source (:mod:`pipeline.task_configs`)."""
    from pipeline import task_configs

    register_resolvers()
    task_configs.register()


register_configs()  # whoever composes conf/ (app, report, tests) finds resolvers and defaults
