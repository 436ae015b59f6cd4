"""Turn studies (task + base params + cases + grid) into validated, identified cases.

Everything here runs before any case is solved, so bad input fails fast with one message
naming the study, the field, the value and the allowed range.
"""

from __future__ import annotations

import hashlib
import itertools
import json
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, fields
from typing import Any

import numpy as np

from tasks import registry
from tasks.params import ParamError, Params


class SweepError(ValueError):
    """A study or sweep that cannot be expanded (unknown task, bad grid, bad value...)."""


ROW_KINDS: tuple[str, ...] = ("prediction", "calibrated", "by_construction", "qualitative")


@dataclass(frozen=True)
class PaperRow:
    """One row of the paper-vs-ours table: a column of a labelled case against a value.

    ``kind`` says what agreement the row can show: ``prediction`` (no parameter of ours was
    set from this number or its figure), ``calibrated`` (a parameter was fitted to it; the
    note names it), ``by_construction`` (follows from an input or an identity) or
    ``qualitative`` (a direction or a regime).
    """

    study: str
    case: str
    column: str
    paper: float | str | bool
    unit: str = ""
    rtol: float | None = None
    atol: float | None = None
    source: str = ""
    note: str = ""
    kind: str | None = None

    def __post_init__(self) -> None:
        if self.kind is None:
            raise TypeError(f"paper row {self.case!r}/{self.column!r}: no kind; give one of "
                            f"{ROW_KINDS}")
        if self.kind not in ROW_KINDS:
            raise TypeError(f"paper row {self.case!r}/{self.column!r}: kind = {self.kind!r}; "
                            f"allowed {ROW_KINDS}")


@dataclass
class Study:
    """A task with base parameter overrides, explicit cases, a crossed grid, paper rows."""

    name: str
    task: str
    params: dict[str, Any] = field(default_factory=dict)
    cases: list[dict[str, Any]] = field(default_factory=list)
    grid: dict[str, Any] = field(default_factory=dict)
    paper: list[PaperRow] = field(default_factory=list)
    case_timeout_s: float | None = None  # s; overrides the top-level case_timeout_s


@dataclass(frozen=True)
class Case:
    """One validated case, ready to run."""

    case_id: str
    task: str
    task_version: str
    study: str
    label: str
    params: Params


def case_id(task: str, version: str, params: Params) -> str:
    """Stable id: hash of task name, task version and canonical validated params."""
    canon = json.dumps({"task": task, "version": version, "params": params.to_dict()},
                       sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(canon.encode()).hexdigest()[:16]


RANGE_KEYS = ("start", "stop", "num", "step")
DEFAULT_MAX_CASES = 1_000_000


def _number(name: str, key: str, v: Any) -> float:
    """A range bound: a real number (not a bool, not a string), finite."""
    if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v):
        raise SweepError(f"grid axis {name!r}: {key} = {v!r} must be a finite number")
    return float(v)


def _range(name: str, spec: Mapping[str, Any]) -> tuple[float, float, int, float | None]:
    """Check a {start, stop, num} / {start, stop, step} axis: (start, stop, size, step)."""
    unknown = sorted(set(spec) - set(RANGE_KEYS))
    if unknown:
        raise SweepError(f"grid axis {name!r}: unknown keys {unknown} "
                         f"(allowed: {', '.join(RANGE_KEYS)})")
    if "start" not in spec or "stop" not in spec:
        raise SweepError(f"grid axis {name!r}: a range needs 'start' and 'stop', "
                         f"got keys {sorted(spec)}")
    start, stop = _number(name, "start", spec["start"]), _number(name, "stop", spec["stop"])
    if ("num" in spec) == ("step" in spec):
        raise SweepError(f"grid axis {name!r}: give exactly one of 'num' or 'step'")
    if "num" in spec:
        num = spec["num"]
        if (isinstance(num, bool) or not isinstance(num, int | float)
                or not math.isfinite(num) or num != int(num)):
            raise SweepError(f"grid axis {name!r}: num = {num!r} must be a whole number")
        if num < 1:
            raise SweepError(f"grid axis {name!r}: num must be >= 1, got {int(num)}")
        return start, stop, int(num), None
    step = _number(name, "step", spec["step"])
    if not (step > 0 if stop >= start else step < 0):
        raise SweepError(f"grid axis {name!r}: step {step} does not go from {start} to {stop}")
    return start, stop, int(math.floor((stop - start) / step + 1e-9)) + 1, step


def axis_size(name: str, spec: Any) -> int:
    """Number of values of one grid axis, checked but without making them."""
    if isinstance(spec, Mapping):
        return _range(name, spec)[2]
    if isinstance(spec, str) or not isinstance(spec, Sequence):
        return 1
    if not spec:
        raise SweepError(f"grid axis {name!r} is empty")
    return len(spec)


def axis_values(name: str, spec: Any) -> list[Any]:
    """Values of one grid axis: a list, a scalar, {start, stop, num} or {start, stop, step}.

    A range is floats, or ints when its bounds (and step) are ints and every value is whole.
    """
    if isinstance(spec, Mapping):
        start, stop, n, step = _range(name, spec)
        vals = np.linspace(start, stop, n) if step is None else start + step * np.arange(n)
        whole = all(isinstance(spec[k], int) and not isinstance(spec[k], bool)
                    for k in ("start", "stop", "step") if k in spec)
        if whole and np.all(vals == np.round(vals)):  # an integer range stays integer
            return [int(round(v)) for v in vals]
        return [float(v) for v in vals]
    axis_size(name, spec)
    if isinstance(spec, str) or not isinstance(spec, Sequence):
        return [spec]
    return list(spec)


def grid_size(grid: Mapping[str, Any]) -> int:
    """Number of points of a crossed grid (0 for no grid), computed from the axis sizes."""
    if not grid:
        return 0
    return math.prod(axis_size(n, spec) for n, spec in grid.items())


def count_cases(study: Study) -> int:
    """Cases a study expands to, before duplicates are dropped (no case is made)."""
    n = 0
    for c in study.cases:
        sub = c.get("grid") if isinstance(c, Mapping) else None
        n += grid_size(sub) if sub else 1
    n += grid_size(study.grid)
    return n or 1


def grid_points(grid: Mapping[str, Any]) -> list[dict[str, Any]]:
    """Cartesian product of the grid axes, in declaration order (last axis fastest)."""
    if not grid:
        return []
    names = list(grid)
    axes = [axis_values(n, grid[n]) for n in names]
    return [dict(zip(names, combo, strict=True)) for combo in itertools.product(*axes)]


def _label(point: Mapping[str, Any]) -> str:
    return ",".join(f"{k}={v:.6g}" if isinstance(v, float) else f"{k}={v}"
                    for k, v in point.items())


def expand(study: Study) -> list[Case]:
    """All cases of a study: explicit cases first, then the grid, validated and hashed.

    An explicit case may also carry a grid of its own under ``grid`` (crossed with it).
    Duplicate cases (same case_id) are kept once, with the first label.
    """
    try:
        spec = registry.get(study.task)
    except (KeyError, ImportError) as exc:
        raise SweepError(f"study {study.name!r}: {exc}") from None
    overrides: list[tuple[str, dict[str, Any]]] = []
    for i, c in enumerate(study.cases):
        c = dict(c)
        label = str(c.pop("label", f"case{i}"))
        sub = c.pop("grid", None)
        if sub:
            for point in grid_points(sub):
                overrides.append((f"{label}[{_label(point)}]", {**c, **point}))
        else:
            overrides.append((label, c))
    overrides += [(_label(p), p) for p in grid_points(study.grid)]
    if not overrides:
        if study.cases or study.grid:
            raise SweepError(f"study {study.name!r}: the sweep is empty")
        overrides = [("default", {})]
    cases: list[Case] = []
    seen: set[str] = set()
    for label, over in overrides:
        values = {**study.params, **over}
        try:
            params = spec.params.from_mapping(values, where=study.task)
        except ParamError as exc:
            raise SweepError(f"study {study.name!r}, case {label!r}: {exc}") from None
        cid = case_id(spec.name, spec.version, params)
        if cid in seen:
            continue
        seen.add(cid)
        cases.append(Case(cid, spec.name, spec.version, study.name, label, params))
    return cases


def expand_all(studies: Sequence[Study], max_cases: int = DEFAULT_MAX_CASES) -> list[Case]:
    """Expand every study; fails before anything runs if any study is bad or too big.

    The size check uses the grid sizes only, so an oversized sweep stops at once.
    """
    if not studies:
        raise SweepError("nothing to run: no task and no experiment with studies "
                         "(try experiment=paper or task=hydraulic_relief)")
    sizes = {s.name: count_cases(s) for s in studies}
    total = sum(sizes.values())
    if total > max_cases:
        big = ", ".join(f"{k}: {v:,}" for k, v in sorted(sizes.items(), key=lambda kv: -kv[1])[:3])
        raise SweepError(f"the sweep has {total:,} cases ({big}), more than max_cases = "
                         f"{max_cases:,}; set max_cases={total} to run it anyway")
    out: list[Case] = []
    for s in studies:
        out += expand(s)
    return out


STUDY_KEYS: tuple[str, ...] = tuple(f.name for f in fields(Study) if f.name != "name")


def study_names(choices: Mapping[str, Any]) -> dict[str, str]:
    """Study key -> study file name, from Hydra's choices (``study@studies.<key>: <file>``).

    A study is named after its file, so the same study carries the same name (the ``study``
    column, the paper-table rows) in every experiment that includes it; a file included
    twice in one experiment keeps its keys as names.
    """
    files = {k.removeprefix("study@studies."): str(v) for k, v in choices.items()
             if k.startswith("study@studies.") and v}
    counts: dict[str, int] = {}
    for f in files.values():
        counts[f] = counts.get(f, 0) + 1
    return {k: f for k, f in files.items() if counts[f] == 1}


def study_tasks(choices: Mapping[str, Any]) -> dict[str, str]:
    """Study key -> task, from Hydra's choices (``task@studies.<key>.params: <task>``).

    A study file names its task once, in its defaults list (``/task@params: <task>``),
    which also composes the task's defaults into ``params``.
    """
    return {k.removeprefix("task@studies.").removesuffix(".params"): str(v)
            for k, v in choices.items()
            if k.startswith("task@studies.") and k.endswith(".params") and v}


def _mapping(where: str, v: Any) -> dict[str, Any]:
    if v is None:
        return {}
    if not isinstance(v, Mapping):
        raise SweepError(f"{where} must be a mapping, got {type(v).__name__} {v!r}")
    return dict(v)


def _case_list(where: str, v: Any) -> list[dict[str, Any]]:
    if v is None:
        return []
    if isinstance(v, str) or not isinstance(v, Sequence):
        raise SweepError(f"{where} must be a list of mappings, got {v!r}")
    return [_mapping(f"{where}[{i}]", c) for i, c in enumerate(v)]


def studies_from_config(cfg: Mapping[str, Any], task_choice: str | None,
                        names: Mapping[str, str] | None = None,
                        tasks: Mapping[str, str] | None = None) -> list[Study]:
    """Studies of the experiment, or one study made of ``task`` + ``cases`` + ``grid``.

    A study's keys are the fields of :class:`Study` (its name is its key or file name);
    its task is its ``task`` key or, for a study file, the task its defaults list composes
    into ``params`` (``tasks``: study key -> task, see :func:`study_tasks`).
    """
    studies = []
    names, tasks = names or {}, tasks or {}
    for key, node in _mapping("studies", cfg.get("studies")).items():
        node = _mapping(f"study {key!r}", node)
        if "task" not in node and key in tasks:
            node["task"] = tasks[key]
        key = names.get(key, key)
        unknown = set(node) - set(STUDY_KEYS)
        if unknown:
            raise SweepError(f"study {key!r}: unknown keys {sorted(unknown)} "
                             f"(allowed: {', '.join(STUDY_KEYS)})")
        if "task" not in node:
            raise SweepError(f"study {key!r}: no 'task' given")
        try:
            paper = [PaperRow(study=key, **_mapping(f"study {key!r}: paper row", r))
                     for r in node.get("paper") or []]
        except TypeError as exc:
            raise SweepError(f"study {key!r}: bad paper row: {exc}") from None
        studies.append(Study(name=key, task=str(node["task"]),
                             params=_mapping(f"study {key!r}: params", node.get("params")),
                             cases=_case_list(f"study {key!r}: cases", node.get("cases")),
                             grid=_mapping(f"study {key!r}: grid", node.get("grid")),
                             paper=paper, case_timeout_s=node.get("case_timeout_s")))
    if task_choice:
        if studies:
            raise SweepError("give either task=... or experiment=..., not both")
        studies.append(Study(name=task_choice, task=task_choice,
                             params=_mapping("task", cfg.get("task")),
                             cases=_case_list("cases", cfg.get("cases")),
                             grid=_mapping("grid", cfg.get("grid"))))
    return studies
