"""Shape of the code: function length in tasks/ and pipeline/, one unit vocabulary.

Issue 16: no function in ``tasks/`` or ``pipeline/`` longer than 80 lines, and every unit a
task declares (its Params fields and its outputs) spelled in one vocabulary: SI symbols
with ``^n`` exponents, separated by spaces (products) or ``/`` (quotients), plus ``1`` and
``""`` for dimensionless values and flags.
"""

from __future__ import annotations

import ast
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
MAX_LINES = 80
# Functions known to be longer, each with who is shortening it. Listed, never skipped
# silently: the test below fails as soon as one of them is short, so the list shrinks.
KNOWN_LONG: dict[tuple[str, str], str] = {}  # empty since the orbit functions were split


def long_functions(base: Path = ROOT, roots: tuple[str, ...] = ("tasks", "pipeline")
                   ) -> dict[tuple[str, str], int]:
    """(file, function) -> length in lines (def line to last line, docstring included) for
    every function or method longer than MAX_LINES under ``base/roots``."""
    out = {}
    for root in roots:
        for f in sorted((base / root).rglob("*.py")):
            for node in ast.walk(ast.parse(f.read_text(), str(f))):
                if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                    n = node.end_lineno - node.lineno + 1  # type: ignore[operator]
                    if n > MAX_LINES:
                        out[(f.relative_to(base).as_posix(), node.name)] = n
    return out


def test_no_function_longer_than_80_lines() -> None:
    found = long_functions()
    unexpected = {k: v for k, v in found.items() if k not in KNOWN_LONG}
    assert not unexpected, f"functions longer than {MAX_LINES} lines: {unexpected}"


def test_known_long_functions_are_still_long() -> None:
    """An entry of KNOWN_LONG that was shortened must leave the list."""
    found = long_functions()
    fixed = [k for k in KNOWN_LONG if k not in found]
    assert not fixed, f"shortened, remove from KNOWN_LONG: {fixed}"


def test_the_length_walk_finds_long_functions_and_methods(tmp_path: Path) -> None:
    (tmp_path / "pkg").mkdir()
    body = "\n".join(f"        x{i} = {i}" for i in range(MAX_LINES - 1))
    (tmp_path / "pkg" / "m.py").write_text(
        f"def short():\n    return 1\n\n\nclass K:\n    def exactly_80(self):\n{body}\n\n"
        f"    def eighty_one(self):\n{body}\n        return 0\n")
    assert long_functions(tmp_path, ("pkg",)) == {("pkg/m.py", "eighty_one"): MAX_LINES + 1}


# ----------------------------------------------------------------------------- units
# SI base and derived symbols (and rad, sr); a unit is products (space-separated) of
# symbols with integer exponents, divided by further products with "/".
SI_SYMBOLS = {"m", "kg", "s", "A", "K", "mol", "cd", "rad", "sr", "Hz", "N", "Pa", "J",
              "W", "C", "V", "F", "ohm", "S", "Wb", "T", "H"}
# Outside SI, allowed only on a field whose name ends in the unit's suffix (speed_rpm).
SUFFIXED = {"rpm": "_rpm", "deg": "_deg", "MPa": "_MPa"}
_FACTOR = re.compile(r"^([A-Za-z]+)(\^-?[1-9][0-9]*)?$")


def unit_ok(unit: str, name: str = "") -> bool:
    """Whether ``unit`` is in the vocabulary ("" flags/text, "1" dimensionless, SI symbols
    with ^n, spaces for products, / for quotients; rpm, deg, MPa only on a suffixed name)."""
    if unit in ("", "1"):
        return True
    if unit in SUFFIXED:
        return name.endswith(SUFFIXED[unit])
    for i, term in enumerate(unit.split("/")):
        if i and term == "":
            return False
        factors = term.split(" ")
        if term == "1" and i == 0:
            continue
        for f in factors:
            mm = _FACTOR.match(f)
            if not mm or mm.group(1) not in SI_SYMBOLS:
                return False
    return True


@pytest.mark.parametrize("unit", ["", "1", "m", "N m", "N s/m", "kg m^2", "m/s^2", "rad/s",
                                  "kg/s/m^4", "m^3/s/Pa", "N m s/rad", "N^2 s", "1/s",
                                  "m^-1"])
def test_vocabulary_accepts(unit: str) -> None:
    assert unit_ok(unit)


@pytest.mark.parametrize("unit", ["N*m", "kg*m^2", "N.m", "m/", "/s", "m^", "m^0", "kg  m",
                                  "l/s", "rpm", "deg", "mm", "Nm", " m", "m s^1.5"])
def test_vocabulary_rejects(unit: str) -> None:
    assert not unit_ok(unit)


def test_non_si_units_only_on_suffixed_names() -> None:
    assert unit_ok("rpm", "speed_rpm") and unit_ok("deg", "alpha_max_deg")
    assert not unit_ok("rpm", "holdout_speed") and not unit_ok("deg", "alpha")


def _declared_units() -> list[tuple[str, str, str, str]]:
    """(task, 'param' or 'output', name, unit) of every task's declarations."""
    from tasks import registry

    out = []
    for task in registry.names():
        spec = registry.get(task)
        out += [(task, "param", n, u) for n, u in spec.params.units().items()]
        out += [(task, "output", o.name, o.unit) for o in spec.outputs or ()]
    return out


def test_every_declared_unit_is_in_the_vocabulary() -> None:
    decl = _declared_units()
    assert len({t for t, *_ in decl}) >= 10 and len(decl) > 500  # every task was seen
    bad = [d for d in decl if not unit_ok(d[3], d[2])]
    assert not bad, f"units outside the vocabulary: {bad}"


def test_every_output_without_a_unit_suffix_is_si() -> None:
    """rpm/deg outputs are suffixed extras of the SI column named without the suffix."""
    decl = [d for d in _declared_units() if d[1] == "output"]
    units = {(t, n): u for t, _, n, u in decl}
    missing = []
    for task, _, name, unit in decl:
        if unit in SUFFIXED:
            base = name.removesuffix(SUFFIXED[unit])
            want = {"rpm": "rad/s", "deg": "rad", "MPa": "Pa"}[unit]
            if units.get((task, base)) != want:
                missing.append(f"{task}.{name} ({unit}) needs {base} ({want})")
    assert not missing, missing
