"""Task defaults served to Hydra straight from the Params classes (one source of truth).

Every task's defaults, units, ranges and notes live in its :class:`~tasks.params.Params`
class. Hydra reads them through this config source (scheme ``mechsweep://``), which serves
one config group, ``task_defaults``: ``task_defaults/<task>`` is the node of that task's
field defaults, built on demand (only the tasks a composition names are imported).
``conf/task/<task>.yaml`` starts from it and keeps only what differs from the code, beside
the notes on why::

    defaults:
      - /task_defaults@_here_: hydraulic_relief
      - _self_

The source is registered with Hydra by :func:`register` (called by :mod:`pipeline.paths`,
which everything that composes ``conf/`` imports), with a search-path plugin that appends
``mechsweep://task-defaults`` to Hydra's search path, also to one a user overrides.
"""

from __future__ import annotations

from typing import Any

from hydra.core.config_search_path import ConfigSearchPath
from hydra.core.object_type import ObjectType
from hydra.core.plugins import Plugins
from hydra.plugins.config_source import ConfigLoadError, ConfigResult, ConfigSource
from hydra.plugins.search_path_plugin import SearchPathPlugin
from omegaconf import OmegaConf

GROUP = "task_defaults"
SCHEME = "mechsweep"


def task_defaults(name: str) -> dict[str, Any]:
    """Default value of every field of task ``name`` (from its Params class)."""
    from tasks import registry

    return registry.get(name).params().to_dict()


class TaskDefaultsSource(ConfigSource):
    """Hydra config source of the group ``task_defaults``: one config per registered task."""

    @staticmethod
    def scheme() -> str:
        return SCHEME

    def _task(self, config_path: str) -> str | None:
        path = self._normalize_file_name(config_path.strip("/"))
        group, _, name = path.removesuffix(".yaml").partition("/")
        if group != GROUP or not name or "/" in name:
            return None
        from tasks import registry

        return name if name in registry.names() else None

    def load_config(self, config_path: str) -> ConfigResult:
        name = self._task(config_path)
        if name is None:
            raise ConfigLoadError(f"{SCHEME}://: no config {config_path!r}")
        return ConfigResult(config=OmegaConf.create(task_defaults(name)),
                            path=f"{SCHEME}://{self.path}", provider="mechsweep",
                            header={"package": None})

    def available(self) -> bool:
        return True

    def is_group(self, config_path: str) -> bool:
        return config_path.strip("/") in ("", GROUP)

    def is_config(self, config_path: str) -> bool:
        return self._task(config_path) is not None

    def list(self, config_path: str, results_filter: ObjectType | None) -> list[str]:
        from tasks import registry

        path = config_path.strip("/")
        if path == "":
            return [GROUP] if results_filter in (None, ObjectType.GROUP) else []
        if path != GROUP or results_filter == ObjectType.GROUP:
            return []
        return registry.names()


class TaskDefaultsSearchPath(SearchPathPlugin):
    """Appends ``mechsweep://task-defaults`` to every search path (also one a user sets)."""

    def manipulate_search_path(self, search_path: ConfigSearchPath) -> None:
        search_path.append(provider="mechsweep", path=f"{SCHEME}://task-defaults")


def register() -> None:
    """Make the config source and its search-path entry known to Hydra (idempotent)."""
    Plugins.instance().register(TaskDefaultsSource)
    Plugins.instance().register(TaskDefaultsSearchPath)
