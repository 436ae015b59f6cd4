"""A tiny task for pipeline tests: y = a x^2 with switchable failure modes."""

from __future__ import annotations

import os
import signal
import time
from typing import Literal

import numpy as np

from tasks.params import P, Params
from tasks.registry import TaskSpec
from tasks.result import CaseResult, Output, RunContext, Series, Table


class DemoParams(Params):
    """Parameters of the demo task."""

    x: float = P(1.0, "m", "input", ge=-10.0, le=10.0)
    a: float = P(2.0, "1/m", "gain", gt=0.0, le=100.0)
    n: int = P(50, "1", "history length", ge=2, le=100000)
    mode: Literal["ok", "raise", "not_converged", "sleep", "extra", "undeclared", "badtype",
                  "int_y", "kill", "exit", "spin"] = P(
        "ok", "", "behaviour (extra: also the optional output z; undeclared/badtype: break "
                  "the output contract; kill / exit: SIGKILL / os._exit(3) the process "
                  "running the case; spin: a C loop holding the GIL for minutes)")
    sleep_s: float = P(0.0, "s", "sleep in mode=sleep", ge=0.0, le=60.0)


def run(p: DemoParams, ctx: RunContext = RunContext()) -> CaseResult:
    """y = a x^2; the history relaxes to y."""
    if p.mode == "raise":
        raise RuntimeError("demo failure on purpose")
    if p.mode == "sleep":
        time.sleep(p.sleep_s)
    if p.mode == "kill":
        os.kill(os.getpid(), signal.SIGKILL)
    if p.mode == "exit":
        os._exit(3)
    if p.mode == "spin":
        sum(range(10**10))  # one C call of minutes: no signal handler runs until it returns
    y = p.a * p.x**2
    t = np.linspace(0.0, 1.0, p.n)
    hist = y * (1.0 - np.exp(-5.0 * t))
    status = "not_converged" if p.mode == "not_converged" else "ok"
    res = CaseResult(status=status, message="demo", iterations=p.n, nfev=p.n,
                     residual=abs(hist[-1] - y))
    res.add("y", round(y) if p.mode == "int_y" else y, "m")
    res.add("y_positive", bool(y > 0), "")
    if p.mode == "extra":
        res.add("z", int(p.n), "1")
    if p.mode == "undeclared":
        res.add("q", 1.0, "m")
    if p.mode == "badtype":
        res.add("z", "three", "1")
    res.series["out/y"] = Series(x=t, values=hist, unit="m")
    res.series["out/both"] = Series(x=t, values=np.c_[hist, -hist], unit="m",
                                    labels=("plus", "minus"))
    res.series["path"] = Series(x=t, values=np.c_[t, hist, t], unit="m", kind="points3d")
    res.series["solver/res"] = Series(x=np.arange(p.n), values=np.abs(hist - y), unit="m",
                                      axis="iteration")
    k = np.arange(3.0)
    res.tables["front"] = Table({"k": k, "yk": y * k}, units={"k": "1", "yk": "m"})
    return res


def run_batch(ps: list[DemoParams], ctx: RunContext = RunContext()) -> list[CaseResult]:
    """Vectorised form of run for mode=ok cases."""
    return [run(p, ctx) for p in ps]


OUTPUTS = (Output("y", "float", "m", nullable=False, doc="a x^2"),
           Output("y_positive", "bool", "", nullable=False, doc="y > 0"),
           Output("z", "int", "1", doc="history length, only in mode=extra"))

TASK = TaskSpec(name="demo", version="1", params=DemoParams, run=run, run_batch=run_batch,
                outputs=OUTPUTS)
