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
from dataclasses import dataclass, field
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
        if self.kind is not None and self.kind not in ROW_KINDS:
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


def axis_values(name: str, spec: Any) -> list[Any]:
    """Values of one grid axis: a list, a scalar, {start, stop, num} or {start, stop, step}."""
    if isinstance(spec, Mapping):
        keys = set(spec)
        try:
            start, stop = float(spec["start"]), float(spec["stop"])
        except KeyError:
            raise SweepError(f"grid axis {name!r}: a range needs 'start' and 'stop', "
                             f"got keys {sorted(keys)}") from None
        if "num" in spec and "step" not in spec:
            num = int(spec["num"])
            if num < 1:
                raise SweepError(f"grid axis {name!r}: num must be >= 1, got {num}")
            vals = np.linspace(start, stop, num)
        elif "step" in spec and "num" not in spec:
            step = float(spec["step"])
            if not (step > 0 if stop >= start else step < 0):
                raise SweepError(f"grid axis {name!r}: step {step} does not go from "
                                 f"{start} to {stop}")
            n = int(math.floor((stop - start) / step + 1e-9)) + 1
            vals = start + step * np.arange(n)
        else:
            raise SweepError(f"grid axis {name!r}: give exactly one of 'num' or 'step'")
        return [float(v) for v in vals]
    if isinstance(spec, str) or not isinstance(spec, Sequence):
        return [spec]
    vals = list(spec)
    if not vals:
        raise SweepError(f"grid axis {name!r} is empty")
    return vals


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


def expand_all(studies: Sequence[Study]) -> list[Case]:
    """Expand every study; fails before anything runs if any study is bad."""
    if not studies:
        raise SweepError("nothing to run: no task and no experiment with studies "
                         "(try experiment=paper or task=hydraulic_relief)")
    out: list[Case] = []
    for s in studies:
        out += expand(s)
    return out
