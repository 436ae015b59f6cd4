"""Task registry: task name -> module. The only place the pipeline learns about tasks.

Each registered module defines ``TASK = TaskSpec(...)``. Modules are imported lazily, so
a sweep of one task never imports the others.
"""

from __future__ import annotations

import importlib
import os
from collections.abc import Callable, Sequence
from dataclasses import dataclass

from tasks.params import Params
from tasks.result import CaseResult, Output, RunContext

_MODULES: dict[str, str] = {
    "hydraulic_relief": "tasks.hydraulics.relief",
    "hydraulic_circuit": "tasks.hydraulics.circuit",
    "orbit_transfer": "tasks.orbit.task",
    "apt_static": "tasks.apt.static",
    "apt_trolley": "tasks.apt.trolley",
    "cam_follower": "tasks.cam.follower",
    "cam_indexing": "tasks.cam.indexing",
    "cam_identify": "tasks.cam.identify",
    "robot_design": "tasks.robot.task",
}
# Extra tasks (tests, plug-ins): MECHSWEEP_TASKS="name=module,name2=module2". Read from the
# environment so that joblib worker processes see the same registry.
for _item in filter(None, os.environ.get("MECHSWEEP_TASKS", "").split(",")):
    _name, _, _mod = _item.partition("=")
    _MODULES[_name.strip()] = _mod.strip()


@dataclass(frozen=True)
class TaskSpec:
    """What the pipeline needs to know of a task.

    ``run(params, ctx)`` solves one case. ``run_batch(list_of_params, ctx)``, if given,
    solves many cases at once (vectorised) and returns one result per input, in order.
    ``version`` enters every case_id: bump it when a change alters results or
    ``outputs``. ``outputs`` declares every scalar output (name, dtype, unit, nullable): the
    columns of the task's results dataset; ``None`` leaves the columns undeclared (types
    inferred per part file, for quick plug-ins only).
    """

    name: str
    version: str
    params: type[Params]
    run: Callable[[Params, RunContext], CaseResult]
    run_batch: Callable[[Sequence[Params], RunContext], list[CaseResult]] | None = None
    doc: str = ""
    outputs: tuple[Output, ...] | None = None


def names() -> list[str]:
    """All registered task names (whether or not their module imports)."""
    return sorted(_MODULES)


def module_of(name: str) -> str:
    """The module path a task name is registered to."""
    return _MODULES[name]


def get(name: str) -> TaskSpec:
    """The TaskSpec of a registered task; KeyError with the known names otherwise."""
    if name not in _MODULES:
        raise KeyError(f"unknown task {name!r}; known tasks: {', '.join(names())}")
    module = importlib.import_module(_MODULES[name])
    spec = getattr(module, "TASK", None)
    if not isinstance(spec, TaskSpec) or spec.name != name:
        raise KeyError(f"module {_MODULES[name]} does not define TASK for {name!r}")
    return spec


def available() -> list[str]:
    """Registered tasks whose module imports and defines its TASK."""
    out = []
    for n in names():
        try:
            get(n)
        except (ImportError, KeyError):
            continue
        out.append(n)
    return out
