"""Turn studies (task + base params + cases + grid) into validated, identified cases.

Everything here runs before any case is solved, so bad input fails fast with one message
naming the study, the field, the value and the allowed range.
"""

from __future__ import annotations

import contextlib
import gc
import hashlib
import inspect
import itertools
import json
import math
import threading
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field, fields
from functools import cache
from typing import Annotated, Any

import numpy as np
from pydantic import BaseModel, ValidationError, create_model

from tasks import registry
from tasks.params import ParamError, Params

_gc_lock = threading.Lock()
_gc_pauses = [0, False]  # pauses in progress (any thread), whether the collector was on


@contextlib.contextmanager
def paused_gc() -> Iterator[None]:
    """Pause Python's cyclic garbage collector (if it is on) for the block. Cases made a
    chunk at a time and a vectorised batch's results (a few objects per case, all alive
    until its rows are built) would otherwise trigger full collections that walk every
    live object of the process again and again (measured: 1/4 of a 100,000-case
    ``hydraulic_relief`` sweep). Reference counting still frees everything at once;
    cyclic garbage made meanwhile is collected after. Nested or concurrent pauses
    (threads) restore the collector once the last one ends, and only if it was on
    before the first."""
    with _gc_lock:
        if _gc_pauses[0] == 0:
            _gc_pauses[1] = gc.isenabled()
            gc.disable()
        _gc_pauses[0] += 1
    try:
        yield
    finally:
        with _gc_lock:
            _gc_pauses[0] -= 1
            if _gc_pauses[0] == 0 and _gc_pauses[1]:
                gc.enable()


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


class _NumAxis(Sequence[Any]):
    """The values of a range axis, kept as one numpy array (8 bytes a value), given out as
    Python floats (or ints for a whole-number range)."""

    def __init__(self, arr: np.ndarray, kind: type):
        self.arr, self.kind = arr, kind

    def __len__(self) -> int:
        return len(self.arr)

    def __getitem__(self, i: Any) -> Any:
        if isinstance(i, slice):
            return [self.kind(v) for v in self.arr[i]]
        return self.kind(self.arr[i])

    def __iter__(self) -> Iterator[Any]:
        for v in self.arr:
            yield self.kind(v)


def _axis(name: str, spec: Any) -> Sequence[Any]:
    """Values of one grid axis (see :func:`axis_values`), a range kept as an array."""
    if isinstance(spec, Mapping):
        start, stop, n, step = _range(name, spec)
        vals = np.linspace(start, stop, n) if step is None else start + step * np.arange(n)
        whole = all(isinstance(spec[k], int) and not isinstance(spec[k], bool)
                    for k in ("start", "stop", "step") if k in spec)
        if whole and np.all(vals == np.round(vals)):  # an integer range stays integer
            return _NumAxis(np.round(vals).astype(np.int64), int)
        return _NumAxis(np.asarray(vals, dtype=np.float64), float)
    axis_size(name, spec)
    if isinstance(spec, str) or not isinstance(spec, Sequence):
        return [spec]
    return list(spec)


def axis_values(name: str, spec: Any) -> list[Any]:
    """Values of one grid axis: a list, a scalar, {start, stop, num} or {start, stop, step}.

    A range is floats, or ints when its bounds (and step) are ints and every value is whole.
    """
    return list(_axis(name, spec))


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
    return ",".join(_label_part(k, v) for k, v in point.items())


def _label_part(k: str, v: Any) -> str:
    return f"{k}={v:.6g}" if isinstance(v, float) else f"{k}={v}"


# ------------------------------------------------------------------ fast grid expansion
#
# A grid is validated axis by axis: each axis's values once, as one list, against the field's
# type and bounds (a model of the fields only, same annotations and config as the task's
# Params, without its validators); then every point of the cross product is assembled from
# the validated values without validating it again. That is the same as validating each point
# whole when a field's validation cannot depend on another field: no field validators, no
# before/wrap model validators, no aliases, no post-init, no private attributes, no custom
# serialisers or computed fields (checked per class by ``_fast_ok``; any other class takes the
# slow path, every case validated whole). Cross-field checks (``model_validator(mode=
# "after")``) are run on every point before any case starts. Any point that fails a check is
# validated whole, so the error message is the one the slow path gives, naming the same case.

_SEP = (",", ":")


def _fast_ok(cls: type[Params]) -> bool:
    """True if validating a point field by field equals validating it whole (see above)."""
    dec = cls.__pydantic_decorators__
    if (dec.validators or dec.field_validators or dec.root_validators or dec.field_serializers
            or dec.model_serializers or dec.computed_fields):
        return False
    if any(d.info.mode != "after" or len(inspect.signature(d.func).parameters) != 1
           for d in dec.model_validators.values()):
        return False
    if cls.model_post_init is not BaseModel.model_post_init or cls.__private_attributes__:
        return False
    return all(f.alias is None and f.validation_alias is None and f.serialization_alias is None
               and f.discriminator is None for f in cls.model_fields.values())


@cache
def _fields_model(cls: type[Params]) -> type[BaseModel]:
    """The fields of ``cls`` (same annotations, bounds, defaults and config), no validators."""
    return create_model(f"{cls.__name__}Fields", __config__=cls.model_config,  # type: ignore
                        **{n: (f.annotation, f) for n, f in cls.model_fields.items()})


@cache
def _axis_model(cls: type[Params], name: str) -> type[BaseModel]:
    """A model of one list: the values of field ``name`` of ``cls`` (its type and bounds)."""
    f = cls.model_fields[name]
    item = Annotated[f.annotation, *f.metadata] if f.metadata else f.annotation
    return create_model(f"{cls.__name__}Axis", __config__=cls.model_config,  # type: ignore
                        v=(list[item], ...))  # type: ignore[valid-type]


def _after_validators(cls: type[Params]) -> list[Any]:
    return [d.func for d in cls.__pydantic_decorators__.model_validators.values()]


def _json(value: Any) -> str:
    """``json.dumps(value, sort_keys=True, separators=(",", ":"))``, quicker for scalars."""
    t = type(value)
    if t is float and math.isfinite(value):
        return float.__repr__(value)  # what json writes for a finite float
    if t is bool:
        return "true" if value else "false"
    if t is int:
        return int.__repr__(value)
    return json.dumps(value, sort_keys=True, separators=_SEP)


def _frag(name: str, value: Any) -> str:
    """``"name":value`` as ``json.dumps(..., sort_keys=True, separators=(",", ":"))`` has it."""
    return f"{json.dumps(name)}:{_json(value)}"


BIG_AXIS = 10_000  # longer range axes: JSON values and labels made a chunk at a time
CHUNK = 100_000  # axis values validated this many at a time
CASE_CHUNK = 4096  # cases of the fastest axis hashed and made a chunk at a time


def _escaped(text: str) -> str:
    """``text`` as literal text of a ``str.format`` pattern."""
    return text.replace("{", "{{").replace("}", "}}")


_SCALARS = (float, int, bool, str)  # a value of these, validated unchanged, is itself


def _validated(model: type[BaseModel], raw: Sequence[Any]) -> tuple[Sequence[Any], set[int]]:
    """(validated values, indices of refused values) of one axis, checked CHUNK at a time.
    The values stay ``raw`` itself when validation returns every value unchanged (a scalar of
    the same type and value: e.g. floats for a float field); containers are always replaced
    by their validated form (a list of ints becomes a tuple of floats)."""
    out: list[Any] | None = None
    bad: set[int] = set()
    for start in range(0, len(raw), CHUNK):
        chunk = [tuple(v) if isinstance(v, list) else v for v in raw[start:start + CHUNK]]
        try:
            got = model.model_validate({"v": chunk}, strict=True).v  # type: ignore[attr-defined]
        except ValidationError as exc:
            bad |= {start + int(e["loc"][1]) for e in exc.errors() if len(e["loc"]) > 1}
            continue
        if out is None and not all(type(r) in _SCALARS and type(g) is type(r) and g == r
                                   for g, r in zip(got, chunk, strict=True)):
            out = list(raw[:start])
        if out is not None:
            out.extend(got)
    if bad:
        return raw, bad  # only the error path uses them: the refused points are re-checked
    return (raw if out is None else out), bad


class _Block:
    """One grid of a study (its own, or an explicit case's), prepared for fast expansion."""

    def __init__(self, cls: type[Params], task: str, version: str, fixed: dict[str, Any],
                 grid: Mapping[str, Any], prefix: str | None):
        self.cls, self.fixed, self.prefix = cls, fixed, prefix
        self.names = list(grid)
        self.raw = [_axis(n, grid[n]) for n in self.names]
        self.fast = _fast_ok(cls) and all(n in cls.model_fields for n in self.names)
        self.bad: list[set[int]] = [set() for _ in self.names]
        self.base_ok = True
        if not self.fast:
            return
        # fixed fields (not on an axis): validated once, with the defaults
        plain = {k: tuple(v) if isinstance(v, list) else v for k, v in fixed.items()}
        try:
            base = _fields_model(cls).model_validate(plain, strict=True)
            self.base = dict(base.__dict__)
            dumped = base.model_dump(mode="json")
        except ValidationError:
            self.base_ok, self.base, dumped = False, {}, {}
        self.fields_set = frozenset(fixed) | frozenset(self.names)
        self.values: list[Sequence[Any]] = []
        # per axis: its values' canonical JSON texts and label parts ("name=value"), or
        # None for a long range kept as an array (made a chunk at a time, see _chunk)
        self.jsons: list[list[str] | None] = []
        self.labels: list[list[str] | None] = []
        self.keys = [json.dumps(n) for n in self.names]
        self.unique = True
        for i, (n, raw) in enumerate(zip(self.names, self.raw, strict=True)):
            vals, self.bad[i] = _validated(_axis_model(cls, n), raw)
            self.values.append(vals)
            if isinstance(vals, _NumAxis) and len(vals) > BIG_AXIS:
                # float/int values as they are (vals is raw): texts made when used
                self.jsons.append(None)
                self.labels.append(None)
                self.unique = self.unique and len(np.unique(vals.arr)) == len(vals)
                continue
            js = _axis_model(cls, n).model_construct(v=list(vals)).model_dump(mode="json")["v"] \
                if not self.bad[i] else [None] * len(raw)
            texts = [_json(v) for v in js]
            self.jsons.append(texts)
            self.labels.append([_label_part(n, v) for v in raw])
            self.unique = self.unique and len(set(texts)) == len(texts)
        # canonical JSON of a point: constant fragments and one slot per axis, key order
        keys = sorted(cls.model_fields)
        self.slot = {n: keys.index(n) for n in self.names}
        self.template = [_frag(k, dumped.get(k)) if k not in self.slot else "" for k in keys]
        self.head = '{"params":{'
        self.tail = f'}},"task":{json.dumps(task)},"version":{json.dumps(version)}}}'

    @property
    def size(self) -> int:
        return math.prod(len(r) for r in self.raw)

    def _make(self, combo: tuple[int, ...]) -> Params:
        """The Params object of one point, from validated values (no validation)."""
        d = self.base.copy()
        for n, vals, i in zip(self.names, self.values, combo, strict=True):
            d[n] = vals[i]
        return _unvalidated(self.cls, d, self.fields_set)

    def suspects(self) -> Iterator[tuple[int, ...]]:
        """Points (index tuples, in order) that fail a field or cross-field check."""
        if not self.fast:
            return
        combos = itertools.product(*(range(len(r)) for r in self.raw))
        if not self.base_ok:
            yield from combos
            return
        checks = _after_validators(self.cls)
        if not checks and not any(self.bad):
            return
        probe = self._make(tuple(0 for _ in self.names))  # its __dict__ is swapped per point
        last = len(self.names) - 1
        name, bad_last, size = self.names[last], self.bad[last], len(self.raw[last])
        for outer in itertools.product(*(range(len(r)) for r in self.raw[:last])):
            base = self.base.copy()
            flagged = False
            for k, i in enumerate(outer):
                base[self.names[k]] = self.values[k][i]
                flagged = flagged or i in self.bad[k]
            for lo in range(0, size, CASE_CHUNK):
                for j, v in enumerate(self._values(last, lo, min(size, lo + CASE_CHUNK)), lo):
                    if flagged or j in bad_last:
                        yield (*outer, j)
                        continue
                    if not checks:
                        continue
                    d = base.copy()
                    d[name] = v
                    _setattr(probe, "__dict__", d)
                    try:
                        for check in checks:
                            if check(probe) is not probe:
                                self.fast = False  # a validator that replaces the object
                                return
                    except Exception:  # the whole-case validation gives its message
                        yield (*outer, j)

    def point(self, combo: tuple[int, ...]) -> tuple[str, dict[str, Any]]:
        """(label, overrides) of one point, as the slow path builds them."""
        pt = {n: raw[i] for n, raw, i in zip(self.names, self.raw, combo, strict=True)}
        lab = _label(pt)
        return (f"{self.prefix}[{lab}]" if self.prefix is not None else lab), {**self.fixed,
                                                                               **pt}

    def _values(self, k: int, lo: int, hi: int) -> list[Any]:
        """Values [lo, hi) of axis ``k`` (validated ones, unless some were refused)."""
        vals = self.values[k]
        return vals.arr[lo:hi].tolist() if isinstance(vals, _NumAxis) else list(vals[lo:hi])

    def _chunk(self, k: int, lo: int, hi: int) -> tuple[list[Any], list[str], list[str]]:
        """Values [lo, hi) of axis ``k``: (validated values, their canonical JSON texts,
        label parts "name=value"), as Python lists."""
        vals, texts, labels = self.values[k], self.jsons[k], self.labels[k]
        if texts is not None and labels is not None:
            return list(vals[lo:hi]), texts[lo:hi], labels[lo:hi]
        assert isinstance(vals, _NumAxis)  # a long range: values as they are (raw too)
        arr = vals.arr[lo:hi]
        got = arr.tolist()  # Python floats (or ints): what vals[i] gives
        name = _escaped(self.names[k])
        if vals.kind is float:
            texts = list(map(float.__repr__, got)) if np.isfinite(arr).all() else \
                list(map(_json, got))
            labels = list(map((name + "={:.6g}").format, got))
        else:
            texts = list(map(int.__repr__, got))
            labels = list(map((name + "={}").format, got))
        return got, texts, labels

    def cases(self, study: str, task: str, version: str,
              drop: Drop | None = None) -> Iterator[Case]:
        """Every point as a Case, in order (last axis fastest), built without validation;
        a point whose case_id ``drop`` refuses is not made further (no label, no params).

        For each point of the other axes, the canonical JSON before and after the last
        axis's fragment is made once, then the last axis's cases a chunk at a time: their
        ids hashed from the hash state of the constant head, their labels and params from
        lists of its values.
        """
        names, slot, keys = self.names, self.slot, self.keys
        last = len(names) - 1
        name = names[last]
        s = slot[name]
        size = len(self.raw[last])
        parts = self.template.copy()
        cls, fields_set = self.cls, self.fields_set
        new, sha = object.__new__, hashlib.sha256
        left = "" if self.prefix is None else f"{self.prefix}["
        right = "" if self.prefix is None else "]"
        for combo in itertools.product(*(range(len(r)) for r in self.raw[:last])):
            base = self.base.copy()
            lead = left
            for k, i in enumerate(combo):
                val, text, lab = (x[0] for x in self._chunk(k, i, i + 1))
                parts[slot[names[k]]] = f"{keys[k]}:{text}"
                base[names[k]] = val
                lead += lab + ","
            head = sha((self.head + "".join(p + "," for p in parts[:s])
                        + f"{keys[last]}:").encode())
            tail = ("".join("," + p for p in parts[s + 1:]) + self.tail).encode()
            for lo in range(0, size, CASE_CHUNK):
                made: list[Case] = []  # (made with the collector paused, then given out)
                with paused_gc():
                    vals, texts, labels = self._chunk(last, lo, min(size, lo + CASE_CHUNK))
                    if lead or right:
                        labels = [lead + lab + right for lab in labels]
                    encoded = "\n".join(texts).encode().split(b"\n")  # (JSON: no newline)
                    for v, t, lab in zip(vals, encoded, labels, strict=True):
                        h = head.copy()
                        h.update(t + tail)
                        cid = h.hexdigest()[:16]
                        if drop is not None and drop(cid, task, version):
                            continue
                        d = base.copy()
                        d[name] = v
                        p = _unvalidated(cls, d, fields_set)
                        c = new(Case)  # what Case(...) gives: its fields in its __dict__
                        _setattr(c, "__dict__", {"case_id": cid, "task": task,
                                                 "task_version": version, "study": study,
                                                 "label": lab, "params": p})
                        made.append(c)
                yield from made
                del made


_setattr = object.__setattr__
# the slots of a pydantic model besides __dict__ (their descriptors: quicker than _setattr)
_set_fields = BaseModel.__pydantic_fields_set__.__set__  # type: ignore[attr-defined]
_set_extra = BaseModel.__pydantic_extra__.__set__  # type: ignore[attr-defined]
_set_private = BaseModel.__pydantic_private__.__set__  # type: ignore[attr-defined]


def _unvalidated(cls: type[Params], values: dict[str, Any],
                 fields_set: frozenset[str]) -> Params:
    """A ``cls`` object holding ``values`` (already validated) as its fields, built without
    validation: what ``cls(**values)`` gives for them."""
    p = object.__new__(cls)
    _setattr(p, "__dict__", values)
    _set_fields(p, set(fields_set))
    _set_extra(p, None)
    _set_private(p, None)
    return p


# drop(case_id, task, version) -> True: leave the case out (a duplicate, or stored)
Drop = Callable[[str, str, str], bool]


class _Prepared:
    """A study checked for expansion: its explicit cases and grids, every point validated."""

    def __init__(self, study: Study):
        try:
            self.spec = registry.get(study.task)
        except (KeyError, ImportError) as exc:
            raise SweepError(f"study {study.name!r}: {exc}") from None
        self.study = study
        cls = self.spec.params
        # items in order: ("one", label, overrides) or ("grid", block)
        self.items: list[tuple[str, Any, Any]] = []
        for i, c in enumerate(study.cases):
            c = dict(c)
            label = str(c.pop("label", f"case{i}"))
            sub = c.pop("grid", None)
            if sub:
                self.items.append(("grid", _Block(cls, self.spec.name, self.spec.version,
                                                  {**study.params, **c}, sub, label), None))
            else:
                self.items.append(("one", label, c))
        if study.grid:
            self.items.append(("grid", _Block(cls, self.spec.name, self.spec.version,
                                              dict(study.params), study.grid, None), None))
        if not self.items:
            if study.cases or study.grid:
                raise SweepError(f"study {study.name!r}: the sweep is empty")
            self.items = [("one", "default", {})]
        for kind, a, b in self.items:  # every case checked before any runs
            if kind == "one":
                self._params(a, b)
                continue
            for combo in a.suspects():
                self._params(*a.point(combo))  # raises the whole-case error
            if not a.fast:
                for combo in itertools.product(*(range(len(r)) for r in a.raw)):
                    self._params(*a.point(combo))

    def _params(self, label: str, over: Mapping[str, Any]) -> Params:
        values = {**self.study.params, **over}
        try:
            return self.spec.params.from_mapping(values, where=self.study.task)
        except ParamError as exc:
            raise SweepError(f"study {self.study.name!r}, case {label!r}: {exc}") from None

    def __len__(self) -> int:
        return sum(1 if kind == "one" else a.size for kind, a, _ in self.items)

    def _all(self, drop: Drop | None = None) -> Iterator[Case]:
        name, ver, study = self.spec.name, self.spec.version, self.study.name
        for kind, a, b in self.items:
            if kind == "one":
                params = self._params(a, b)
                cid = case_id(name, ver, params)
                if drop is None or not drop(cid, name, ver):
                    yield Case(cid, name, ver, study, a, params)
            elif a.fast:
                yield from a.cases(study, name, ver, drop)
            else:
                for combo in itertools.product(*(range(len(r)) for r in a.raw)):
                    label, over = a.point(combo)
                    params = self._params(label, over)
                    cid = case_id(name, ver, params)
                    if drop is None or not drop(cid, name, ver):
                        yield Case(cid, name, ver, study, label, params)

    @property
    def unique(self) -> bool:
        """True if no two cases can share a case_id: one grid, distinct values on each axis."""
        return len(self.items) == 1 and self.items[0][0] == "grid" and self.items[0][1].fast \
            and self.items[0][1].unique

    def __iter__(self) -> Iterator[Case]:
        """The study's cases, duplicates (same case_id) kept once with the first label."""
        if self.unique:
            yield from self._all()  # distinct values on every axis: distinct cases
            return
        seen: set[str] = set()
        for c in self._all():
            if c.case_id not in seen:
                seen.add(c.case_id)
                yield c


def expand(study: Study) -> list[Case]:
    """All cases of a study: explicit cases first, then the grid, validated and hashed.

    An explicit case may also carry a grid of its own under ``grid`` (crossed with it).
    Duplicate cases (same case_id) are kept once, with the first label.
    """
    return list(_Prepared(study))


class Sweep:
    """The cases of some studies, made lazily as they are iterated (each pass makes them anew).

    Every case was checked when the sweep was built; ``len()`` is the number of cases before
    duplicates are dropped (known without making any), ``tasks`` the (task, version) pairs,
    ``task_counts`` the cases per task (before duplicates are dropped).
    Iterating gives each study's cases in order, each study's duplicates dropped (a case that
    two studies share comes once from each, under its labels there).
    """

    def __init__(self, prepared: Sequence[_Prepared]):
        self._prepared = list(prepared)
        self.total = sum(len(p) for p in self._prepared)
        self.tasks = {(p.spec.name, str(p.spec.version)) for p in self._prepared}
        self.task_counts: dict[str, int] = {}
        for p in self._prepared:
            self.task_counts[p.spec.name] = self.task_counts.get(p.spec.name, 0) + len(p)
        # no two cases share a case_id (one study, one grid of distinct values per axis)
        self.unique = len(self._prepared) == 1 and self._prepared[0].unique

    def __len__(self) -> int:
        return self.total

    def __iter__(self) -> Iterator[Case]:
        for p in self._prepared:
            yield from p

    def iterate(self, drop: Drop) -> Iterator[Case]:
        """Every case of every study in order, except those ``drop(case_id, task, version)``
        refuses, which are not made further (no label, no params object). No duplicate is
        dropped here: ``drop`` decides (it sees each case's id, duplicates included)."""
        for p in self._prepared:
            yield from p._all(drop)

    def __bool__(self) -> bool:
        return self.total > 0


def expand_all(studies: Sequence[Study], max_cases: int = DEFAULT_MAX_CASES) -> Sweep:
    """Check every study and return their cases as a lazy :class:`Sweep`; fails before
    anything runs if any study is bad or too big.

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
    return Sweep([_Prepared(s) for s in studies])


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
