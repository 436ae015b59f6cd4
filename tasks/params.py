"""Typed, validated parameter objects for tasks.

Every task declares its parameters as a subclass of :class:`Params` with fields made by
:func:`P`, which records the SI unit, a one-line description and the allowed range.
Bad input (unknown field, wrong type, NaN/inf, out of range) raises :class:`ParamError`
with one message naming the field, the value and the allowed range.
"""

from __future__ import annotations

import difflib
from typing import Any

from pydantic import BaseModel, ConfigDict, Field, ValidationError


class ParamError(ValueError):
    """A parameter value that a task refuses, with a message naming field, value, range."""


def P(
    default: Any,
    unit: str,
    doc: str,
    *,
    ge: float | None = None,
    le: float | None = None,
    gt: float | None = None,
    lt: float | None = None,
) -> Any:
    """A parameter field: default value, SI unit ("1" if dimensionless), doc and bounds."""
    return Field(
        default,
        ge=ge,
        le=le,
        gt=gt,
        lt=lt,
        description=doc,
        json_schema_extra={"unit": unit},
    )


def _range_text(info: Any) -> str:
    lo, hi = "-inf", "inf"
    lo_b, hi_b = "[", "]"
    for m in info.metadata:
        for attr, is_lo, strict in (("ge", True, False), ("gt", True, True),
                                    ("le", False, False), ("lt", False, True)):
            v = getattr(m, attr, None)
            if v is None:
                continue
            if is_lo:
                lo, lo_b = repr(v), "(" if strict else "["
            else:
                hi, hi_b = repr(v), ")" if strict else "]"
    if lo == "-inf" and hi == "inf":
        return ""
    return f"{lo_b}{lo}, {hi}{hi_b}"


class Params(BaseModel):
    """Base of every task's parameter object: frozen, no extra fields, no NaN/inf."""

    model_config = ConfigDict(frozen=True, extra="forbid", allow_inf_nan=False,
                              validate_default=True)

    @classmethod
    def units(cls) -> dict[str, str]:
        """SI unit of every field."""
        return {name: (f.json_schema_extra or {}).get("unit", "")  # type: ignore[union-attr]
                for name, f in cls.model_fields.items()}

    @classmethod
    def describe(cls) -> list[dict[str, str]]:
        """One row per field: name, default, unit, allowed range, description."""
        return [
            {"field": n, "default": repr(f.default), "unit": cls.units()[n],
             "range": _range_text(f), "doc": f.description or ""}
            for n, f in cls.model_fields.items()
        ]

    @classmethod
    def from_mapping(cls, values: dict[str, Any], where: str = "") -> Params:
        """Build from a plain mapping (user input), strictly typed; problems -> ParamError.

        Unlike the constructor, no value is coerced: ``true`` is not a number, ``2.7`` (or
        ``2.0``) is not an integer, ``"1.5"`` is not a float; an int is accepted for a float.
        """
        prefix = f"{where}." if where else ""
        unknown = [k for k in values if k not in cls.model_fields]
        if unknown:
            k = unknown[0]
            close = difflib.get_close_matches(k, list(cls.model_fields), n=1)
            hint = f"; did you mean {close[0]!r}?" if close else ""
            raise ParamError(
                f"unknown field '{prefix}{k}' for {cls.__name__}{hint} "
                f"(known: {', '.join(cls.model_fields)})"
            )
        # Strict: no bool -> number, no float -> int, no str -> number; YAML lists -> tuples.
        plain = {k: tuple(v) if isinstance(v, list) else v for k, v in values.items()}
        try:
            return cls.model_validate(plain, strict=True)
        except ValidationError as exc:
            raise ParamError(cls._explain(exc, prefix, values)) from None

    @classmethod
    def _explain(cls, exc: ValidationError, prefix: str, values: dict[str, Any]) -> str:
        lines = []
        for err in exc.errors():
            loc = err.get("loc") or ("?",)
            name = str(loc[0])
            info = cls.model_fields.get(name)
            unit = cls.units().get(name, "")
            rng = _range_text(info) if info is not None else ""
            value = values.get(name, err.get("input"))
            where_txt = f"{prefix}{'.'.join(str(p) for p in loc)}"
            allowed = f"; allowed range {rng}" if rng else ""
            unit_txt = f" {unit}" if unit and unit != "1" else ""
            lines.append(f"{where_txt} = {value!r}{unit_txt}: {err['msg']}{allowed}")
        return "; ".join(lines)

    def to_dict(self) -> dict[str, Any]:
        """Plain dict of field values (tuples become lists)."""
        return self.model_dump(mode="json")
