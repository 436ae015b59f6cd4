"""Hydra entry point: compose config -> validate -> expand -> run -> store -> report."""

from __future__ import annotations

import sys
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import hydra
from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig, OmegaConf

from pipeline import report
from pipeline.execute import ExecOptions, RunSummary, execute
from pipeline.sweep import PaperRow, Study, SweepError, expand_all

EXIT_CODES: list[int] = []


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


def studies_from_config(cfg: dict[str, Any], task_choice: str | None,
                        names: Mapping[str, str] | None = None) -> list[Study]:
    """Studies of the experiment, or one study made of ``task`` + ``cases`` + ``grid``."""
    studies = []
    names = names or {}
    for key, node in (cfg.get("studies") or {}).items():
        key = names.get(key, key)
        node = dict(node or {})
        unknown = set(node) - {"task", "params", "cases", "grid", "paper"}
        if unknown:
            raise SweepError(f"study {key!r}: unknown keys {sorted(unknown)} "
                             "(allowed: task, params, cases, grid, paper)")
        if "task" not in node:
            raise SweepError(f"study {key!r}: no 'task' given")
        try:
            paper = [PaperRow(study=key, **dict(r)) for r in node.get("paper") or []]
        except TypeError as exc:
            raise SweepError(f"study {key!r}: bad paper row: {exc}") from None
        studies.append(Study(name=key, task=str(node["task"]),
                             params=dict(node.get("params") or {}),
                             cases=[dict(c) for c in node.get("cases") or []],
                             grid=dict(node.get("grid") or {}), paper=paper))
    if task_choice:
        if studies:
            raise SweepError("give either task=... or experiment=..., not both")
        studies.append(Study(name=task_choice, task=task_choice,
                             params=dict(cfg.get("task") or {}),
                             cases=[dict(c) for c in cfg.get("cases") or []],
                             grid=dict(cfg.get("grid") or {})))
    return studies


def options_from_config(cfg: dict[str, Any]) -> ExecOptions:
    """Execution options from the ``parallel`` group and the top-level switches."""
    par = dict(cfg.get("parallel") or {})
    known = {"n_jobs", "backend", "mode", "batch_cases", "inner_n_jobs", "dask_address"}
    unknown = set(par) - known
    if unknown:
        raise SweepError(f"parallel: unknown keys {sorted(unknown)} (allowed: {sorted(known)})")
    out = Path(cfg.get("output_dir", "outputs"))
    return ExecOptions(
        **par, record=bool(cfg.get("record", True)), resume=bool(cfg.get("resume", True)),
        force=bool(cfg.get("force", False)), progress=bool(cfg.get("progress", True)),
        flush_every=int(cfg.get("flush_every", 200)),
        flush_seconds=float(cfg.get("flush_seconds", 10.0)),
        results_root=out / "results", recordings_root=out / "recordings",
    ).checked()


def print_summary(summary: RunSummary, table_text: str | None) -> None:
    """Counts per status, skipped cases and the paper table."""
    counts = ", ".join(f"{k}={v}" for k, v in summary.counts.items())
    print(f"\nmechsweep: ran {summary.n_run} case(s) in {summary.wall_time_s:.1f} s "
          f"({counts}); skipped {summary.skipped} already stored"
          + ("; INTERRUPTED" if summary.interrupted else ""))
    if table_text:
        print("\nPaper vs ours\n" + table_text)


CONF_DIR = str(Path(__file__).resolve().parent.parent / "conf")


@hydra.main(version_base="1.3", config_path=CONF_DIR, config_name="config")
def app(dcfg: DictConfig) -> int:
    """Run the composed experiment; records the exit code for the console script."""
    cfg = OmegaConf.to_container(dcfg, resolve=True)
    assert isinstance(cfg, dict)
    choices = HydraConfig.get().runtime.choices
    try:
        studies = studies_from_config(cfg, choices.get("task"), study_names(choices))
        opts = options_from_config(cfg)
        cases = expand_all(studies)
    except (SweepError, ValueError, TypeError) as exc:
        print(f"mechsweep: error: {exc}", file=sys.stderr)
        EXIT_CODES.append(2)
        return 2
    summary = execute(cases, opts)
    table = report.paper_table(studies, cases, summary.rows, opts.results_root)
    text = None
    if len(table):
        out = Path(cfg.get("output_dir", "outputs")) / "report"
        report.save_paper_table(table, out)
        text = report.format_table(table, report.SHORT_COLUMNS)
    print_summary(summary, text)
    fail_on = set(cfg.get("fail_on") or [])
    bad = sum(n for s, n in summary.counts.items() if s in fail_on)
    code = 130 if summary.interrupted else (1 if bad else 0)
    if bad:
        print(f"mechsweep: {bad} case(s) with status in {sorted(fail_on)}", file=sys.stderr)
    EXIT_CODES.append(code)
    return code
