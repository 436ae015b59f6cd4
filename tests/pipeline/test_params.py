"""Parameter validation: one clear message naming field, value and allowed range."""

import math

import pytest

from tasks.params import ParamError
from tests.pipeline.demo_task import DemoParams


def test_defaults_validate():
    p = DemoParams()
    assert p.x == 1.0 and p.mode == "ok"
    assert DemoParams.units()["x"] == "m"


def test_out_of_range_names_field_value_and_range():
    with pytest.raises(ParamError) as e:
        DemoParams.from_mapping({"x": 11.0}, where="demo")
    msg = str(e.value)
    assert "demo.x" in msg and "11.0" in msg and "[-10.0, 10.0]" in msg


def test_strict_bound_shown_open():
    with pytest.raises(ParamError, match=r"demo\.a = 0\.0.*\(0\.0, 100\.0\]"):
        DemoParams.from_mapping({"a": 0.0}, where="demo")


def test_nan_rejected():
    with pytest.raises(ParamError, match="x"):
        DemoParams.from_mapping({"x": math.nan})


def test_unknown_field_suggests_close_name():
    with pytest.raises(ParamError, match=r"unknown field 'xx'.*did you mean 'x'"):
        DemoParams.from_mapping({"xx": 1.0})


def test_bad_choice():
    with pytest.raises(ParamError, match="mode"):
        DemoParams.from_mapping({"mode": "explode"})


def test_frozen():
    p = DemoParams()
    with pytest.raises(Exception):  # noqa: B017 - pydantic's frozen error type
        p.x = 2.0  # type: ignore[misc]
