"""The one result type shared by tasks and pipeline.

A task's ``run(params, ctx)`` returns a :class:`CaseResult`. The pipeline turns its
``scalars`` into one Parquet row and its ``series`` into one rerun recording; the task
never sees either format.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Literal

import numpy as np

Status = Literal["ok", "not_converged", "infeasible", "failed", "timeout"]
# timeout: set by the pipeline when a case exceeds case_timeout_s (a task never returns it)
STATUSES: tuple[str, ...] = ("ok", "not_converged", "infeasible", "failed", "timeout")
Scalar = float | int | bool | str

SeriesKind = Literal["scalar", "points3d"]
OutputType = Literal["float", "int", "bool", "str"]
OUTPUT_TYPES: tuple[str, ...] = ("float", "int", "bool", "str")


@dataclass(frozen=True)
class Output:
    """One declared scalar output of a task: a column of its results dataset.

    ``dtype`` is the column type (``float`` also takes ints); ``unit`` its SI unit
    (``"1"`` dimensionless, ``""`` text/flags). ``nullable=False`` means every ``ok``
    case produces it; any output may be missing from a case that did not succeed.
    """

    name: str
    dtype: OutputType
    unit: str
    nullable: bool = True
    doc: str = ""

    def __post_init__(self) -> None:
        if self.dtype not in OUTPUT_TYPES:
            raise ValueError(f"Output {self.name!r}: dtype {self.dtype!r} not in {OUTPUT_TYPES}")

    def accepts(self, value: object) -> bool:
        """Whether a value fits this column (ints fit a float column; bools fit only bool)."""
        if self.dtype == "bool":
            return isinstance(value, bool)
        if isinstance(value, bool):
            return False
        if self.dtype == "float":
            return isinstance(value, (int, float))
        return isinstance(value, int if self.dtype == "int" else str)


def check_outputs(outputs: tuple[Output, ...], res: CaseResult) -> str | None:
    """Why a result breaks its task's output declaration (None if it keeps it)."""
    declared = {o.name: o for o in outputs}
    extra = sorted(set(res.scalars) - set(declared))
    if extra:
        return f"undeclared output(s) {extra}: add them to the task's outputs"
    for k, v in res.scalars.items():
        o = declared[k]
        if not o.accepts(v):
            return f"output {k!r} = {v!r} ({type(v).__name__}) is not of declared type {o.dtype}"
        if res.units.get(k, o.unit) != o.unit:
            return f"output {k!r} has unit {res.units[k]!r}, declared {o.unit!r}"
    if res.status == "ok":
        missing = sorted(o.name for o in outputs if not o.nullable and o.name not in res.scalars)
        if missing:
            return f"declared output(s) {missing} missing from an ok case"
    return None


@dataclass
class Series:
    """One history: values against a timeline.

    ``axis`` names the timeline (``"t"`` in s, or ``"iteration"``, dimensionless);
    ``x`` holds its values, shape (n,). ``values`` is shape (n,) or (n, k): k components
    (named by ``labels``) plotted together. ``kind="points3d"`` means (n, 3) positions
    in ``unit`` to be drawn as a path.
    """

    x: np.ndarray
    values: np.ndarray
    unit: str
    axis: str = "t"
    labels: tuple[str, ...] = ()
    kind: SeriesKind = "scalar"

    def __post_init__(self) -> None:
        self.x = np.asarray(self.x, dtype=float)
        self.values = np.asarray(self.values, dtype=float)
        if self.x.ndim != 1:
            raise ValueError(f"Series.x must be 1-D, got shape {self.x.shape}")
        if self.values.shape[0] != self.x.shape[0] or self.values.ndim > 2:
            raise ValueError(
                f"Series.values must be (n,) or (n, k) with n={self.x.shape[0]}, "
                f"got shape {self.values.shape}"
            )
        if self.kind == "points3d" and (self.values.ndim != 2 or self.values.shape[1] != 3):
            raise ValueError("points3d series need values of shape (n, 3)")
        if self.labels and (self.values.ndim != 2 or len(self.labels) != self.values.shape[1]):
            raise ValueError("labels must name each column of a (n, k) series")


@dataclass
class Table:
    """Many rows produced by one case (a Pareto front, a spectrum...): equal-length columns.

    Stored by the pipeline as its own Parquet dataset, one row per entry, keyed by the
    case's ``case_id`` and the ``row`` index. ``units`` gives each column's SI unit.
    """

    columns: dict[str, np.ndarray]
    units: dict[str, str] = field(default_factory=dict)

    def __post_init__(self) -> None:
        self.columns = {k: np.asarray(v) for k, v in self.columns.items()}
        lengths = {len(v) for v in self.columns.values()}
        if len(lengths) > 1:
            raise ValueError(f"Table columns differ in length: {sorted(lengths)}")
        if any(v.ndim != 1 for v in self.columns.values()):
            raise ValueError("Table columns must be 1-D")
        missing = [k for k in self.columns if k not in self.units]
        if missing:
            raise ValueError(f"table columns without a unit: {missing}")
        clash = {"case_id", "row", "started_at"} & set(self.columns)
        if clash:
            raise ValueError(f"table columns may not be named {sorted(clash)}")

    def __len__(self) -> int:
        return len(next(iter(self.columns.values()))) if self.columns else 0


@dataclass(frozen=True)
class RunContext:
    """How a task may parallelise inside one case (set by the pipeline's nesting rules).

    ``inner_n_jobs``: workers a task may use for its own independent pieces (shooting
    segments, ...). ``inner_prefer``: ``"threads"`` when the case already runs inside a
    worker process (no processes inside processes), else ``"processes"`` is allowed.
    """

    inner_n_jobs: int = 1
    inner_prefer: Literal["threads", "processes"] = "threads"


@dataclass
class CaseResult:
    """Outcome of one case.

    ``scalars`` become Parquet columns; ``tables`` (optional) become rows of their own
    datasets; ``units`` gives the SI unit of each scalar
    (``"1"`` for dimensionless, ``""`` for text/flags). ``iterations``, ``nfev`` and
    ``residual`` are the solver figures (iterations or steps, residual-function
    evaluations, final residual or constraint violation in the task's stated unit).
    """

    status: Status
    message: str = ""
    scalars: dict[str, Scalar] = field(default_factory=dict)
    units: dict[str, str] = field(default_factory=dict)
    series: dict[str, Series] = field(default_factory=dict)
    tables: dict[str, Table] = field(default_factory=dict)
    iterations: int | None = None
    nfev: int | None = None
    residual: float | None = None

    def __post_init__(self) -> None:
        if self.status not in STATUSES:
            raise ValueError(f"status must be one of {STATUSES}, got {self.status!r}")
        missing = [k for k in self.scalars if k not in self.units]
        if missing:
            raise ValueError(f"scalars without a unit: {missing}")
        for k, v in self.scalars.items():
            if isinstance(v, np.generic):
                self.scalars[k] = v.item()
            elif not isinstance(v, (int, float, bool, str)):
                raise TypeError(f"scalar {k!r} must be a number, bool or str, got {type(v)}")
        if self.residual is not None and not math.isnan(self.residual):
            self.residual = float(self.residual)

    @classmethod
    def failure(cls, message: str, status: Status = "failed") -> CaseResult:
        """A result carrying only a status and its message."""
        return cls(status=status, message=message)

    def add(self, name: str, value: Scalar, unit: str) -> None:
        """Add one scalar output with its unit."""
        self.units[name] = unit
        self.scalars[name] = value.item() if isinstance(value, np.generic) else value
