"""Hydra entry point: compose config -> validate -> expand -> run -> store -> report.

The top-level switches and the ``parallel`` group are checked against typed schemas
(:class:`RunConfig`, :class:`ParallelConfig`) before anything runs: booleans are only
``true``/``false``, integers are not floats, statuses are known ones. Each Hydra job
returns a small summary; :class:`SummaryCallback` writes it into the job's folder and, at
the end of a run or multirun (in the launching process, whatever the launcher), prints
one summary of all jobs and decides the exit code.
"""

from __future__ import annotations

import json
import os
import sys
import time
from collections.abc import Mapping
from dataclasses import replace
from pathlib import Path
from typing import Any, Literal

import hydra
from hydra.core.hydra_config import HydraConfig
from hydra.core.utils import JobReturn, JobStatus
from hydra.experimental.callback import Callback
from omegaconf import DictConfig, OmegaConf
from pydantic import BaseModel, ConfigDict, Field, ValidationError

from pipeline import compact, paths, report
from pipeline.backends import BackendError
from pipeline.execute import BACKENDS, MODES, ExecOptions, RunSummary, execute
from pipeline.store import StoreError
from pipeline.sweep import (  # noqa: F401 - studies_from_config, study_names re-exported
    SweepError,
    expand_all,
    studies_from_config,
    study_names,
    study_tasks,
)
from tasks.result import STATUSES

CONF_DIR = str(paths.CONF_DIR)

# The one list of statuses a user may name (fail_on, retry): the statuses a case can have.
STATUS_NAMES: tuple[str, ...] = STATUSES
StatusName = Literal[STATUS_NAMES]  # type: ignore[valid-type]

JOB_SUMMARY = "mechsweep_job.json"      # one per Hydra job, in the job's folder
RUN_SUMMARY = "mechsweep_summary.json"  # one per run/multirun, in the run/sweep folder
EXIT_FILE_ENV = "MECHSWEEP_EXIT_FILE"   # set by the console script: where to put the code


class ParallelConfig(BaseModel):
    """The ``parallel`` group: keys and types (ranges are checked by ExecOptions)."""

    model_config = ConfigDict(extra="forbid", strict=True)

    n_jobs: int | None = Field(None, description="workers (negative: joblib count)")
    backend: Literal[BACKENDS] | None = None  # type: ignore[valid-type]
    mode: Literal[MODES] | None = None  # type: ignore[valid-type]
    batch_cases: int | None = Field(None, description="vectorized mode: cases per batch")
    inner_n_jobs: int | None = Field(None, description="workers a task may use in a case")
    write_overlap: bool | None = Field(None, description="vectorized: compute a batch while "
                                       "the one before is written")
    dask_address: str | None = None
    verbose: bool | None = Field(None, description="dask: distributed's INFO logs")
    dask_timeout_s: float | None = Field(None, description="dask: s to reach the scheduler")
    dask_workers_timeout_s: float | None = Field(None, description="dask: s to wait for a worker")


class RunConfig(BaseModel):
    """Top-level keys of ``conf/config.yaml`` (defaults live there) and their types."""

    model_config = ConfigDict(extra="forbid", strict=True)

    output_dir: str
    record: bool
    store_series: bool
    resume: bool
    force: bool
    progress: bool
    fail_on: list[StatusName]  # type: ignore[valid-type]
    retry: list[StatusName]  # type: ignore[valid-type]
    flush_every: int = Field(ge=1)
    flush_seconds: float = Field(gt=0)
    compact_min_parts: int | None = Field(64, ge=2, description="compact a dataset the run "
                                          "wrote to with this many parts under 1 MiB; null: "
                                          "never")
    max_cases: int = Field(ge=1)
    case_timeout_s: float | None = Field(None, gt=0, allow_inf_nan=False,
                                         description="s per case; null: no limit")
    cases: list[dict[str, Any]]
    grid: dict[str, Any]
    studies: dict[str, Any]
    task: dict[str, Any] | None = None
    parallel: ParallelConfig


def _explain(exc: ValidationError, values: Mapping[str, Any]) -> str:
    """One line per problem: key = value: what is allowed."""
    lines = []
    for err in exc.errors():
        loc = "".join(f"[{p}]" if isinstance(p, int) else f".{p}" for p in err["loc"])[1:]
        if err["type"] == "extra_forbidden":
            lines.append(f"unknown key '{loc}'")
            continue
        given = err.get("input")
        if err["type"] == "missing":
            lines.append(f"'{loc}' is missing")
        elif err["type"] == "bool_type":
            lines.append(f"{loc} = {given!r}: must be true or false")
        elif err["type"] == "literal_error":
            if err["loc"][0] in ("fail_on", "retry"):
                lines.append(f"{loc} = {given!r}: unknown status "
                             f"(allowed: {', '.join(STATUS_NAMES)})")
            else:
                lines.append(f"{loc} = {given!r}: {err['msg']}")
        else:
            lines.append(f"{loc} = {given!r}: {err['msg']}")
    return "; ".join(lines)


def check_config(cfg: Mapping[str, Any]) -> RunConfig:
    """Validate the composed config (without ``hydra``) against :class:`RunConfig`."""
    try:
        return RunConfig.model_validate(dict(cfg))
    except ValidationError as exc:
        raise SweepError(_explain(exc, cfg)) from None


def options_from_config(cfg: Mapping[str, Any]) -> ExecOptions:
    """Execution options from the ``parallel`` group and the top-level switches."""
    rc = check_config(cfg)
    out = Path(rc.output_dir).resolve()  # absolute: remote (Dask) workers write below it too
    return ExecOptions(
        **rc.parallel.model_dump(exclude_none=True), retry=tuple(rc.retry),
        record=rc.record, store_series=rc.store_series, resume=rc.resume, force=rc.force,
        progress=rc.progress, case_timeout_s=rc.case_timeout_s,
        flush_every=rc.flush_every, flush_seconds=rc.flush_seconds,
        compact_min_parts=rc.compact_min_parts,
        results_root=out / "results", recordings_root=out / "recordings",
    ).checked()


def _counts_text(counts: Mapping[str, int], nonzero: bool = False) -> str:
    return ", ".join(f"{k}={v}" for k, v in counts.items() if v or not nonzero) or "none"


def _unreached_text(n: int | None) -> str:
    if n is None:
        return ""
    return (f": {n} case(s) of the sweep not reached (not run now, not checked against the "
            "store); run again to resume")


def print_summary(summary: RunSummary, table_text: str | None) -> None:
    """Counts per status, skipped cases (with their stored statuses) and the paper table."""
    stored = {k: v for k, v in summary.stored_counts.items() if v}
    print(f"\nmechsweep: ran {summary.n_run} case(s) in {summary.wall_time_s:.1f} s "
          f"({_counts_text(summary.counts)}); skipped {summary.skipped} already stored"
          + (f" ({_counts_text(stored)})" if stored else "")
          + (f"; INTERRUPTED{_unreached_text(summary.not_reached)}"
             if summary.interrupted else ""))
    if summary.compacted:
        merged = ", ".join(f"{compact.label(c.dataset)} {c.parts_before} -> {c.parts_after}"
                           for c in summary.compacted)
        print(f"mechsweep: compacted {len(summary.compacted)} dataset(s) in "
              f"{summary.compact_s:.1f} s (parts: {merged})")
    for note in summary.compact_notes:
        print(f"mechsweep: {note}", file=sys.stderr)
    if table_text:
        print("\nPaper vs ours\n" + table_text)


def exit_code(summary: RunSummary, fail_on: set[str]) -> tuple[int, int]:
    """(exit code, number of covered cases whose status is in ``fail_on``).

    Covered cases are the ones run now and the ones skipped because they are stored
    (``RunSummary.stored_counts``, their latest stored status).
    """
    stored = summary.stored_counts
    bad = sum(n for s, n in summary.counts.items() if s in fail_on)
    bad += sum(n for s, n in stored.items() if s in fail_on)
    return (130 if summary.interrupted else (1 if bad else 0)), bad


def _job(**values: Any) -> dict[str, Any]:
    """A job summary (JSON-able): exit code, error, counts; ``values`` override the empty one."""
    return {"code": 0, "error": None, "counts": {}, "stored_counts": {}, "skipped": 0,
            "n_run": 0, "bad": 0, "interrupted": False, "not_reached": 0, **values}


def run(cfg: dict[str, Any], choices: Mapping[str, Any]) -> dict[str, Any]:
    """One Hydra job: validate, expand, execute, report; a JSON-able summary with ``code``."""
    try:
        opts = options_from_config(cfg)
        studies = studies_from_config(cfg, choices.get("task"), study_names(choices),
                                      study_tasks(choices))
        opts = replace(opts, study_timeouts=tuple(
            (s.name, s.case_timeout_s) for s in studies if s.case_timeout_s is not None)).checked()
        report.check_paper_rows(studies)  # a too wide prediction row stops before any work
        cases = expand_all(studies, max_cases=int(cfg["max_cases"]))
    except (SweepError, ValueError, TypeError) as exc:
        print(f"mechsweep: error: {exc}", file=sys.stderr)
        return _job(code=2, error=str(exc))
    try:
        summary = execute(cases, opts)
    except BackendError as exc:
        print(f"mechsweep: error: {exc}", file=sys.stderr)
        return _job(code=2, error=str(exc))
    except StoreError as exc:
        print(f"mechsweep: error: {exc}", file=sys.stderr)
        return _job(code=1, error=str(exc))
    table = report.paper_table(studies, cases, summary.rows, opts.results_root)
    text = None
    if len(table):
        out = Path(cfg["output_dir"]) / "report"
        report.save_paper_table(table, out)
        text = report.summary_counts(table) + "\n\n" + report.format_table(
            table, report.SHORT_COLUMNS)
    print_summary(summary, text)
    fail_on = set(cfg.get("fail_on") or [])
    code, bad = exit_code(summary, fail_on)
    if bad:
        print(f"mechsweep: {bad} case(s) with status in {sorted(fail_on)}", file=sys.stderr)
    return _job(code=code, counts=dict(summary.counts),
                stored_counts=dict(summary.stored_counts), skipped=summary.skipped,
                n_run=summary.n_run, bad=bad, interrupted=summary.interrupted,
                not_reached=summary.not_reached if summary.interrupted else 0)


@hydra.main(version_base="1.3", config_path=CONF_DIR, config_name="config")
def app(dcfg: DictConfig) -> dict[str, Any]:
    """Run the composed experiment; returns the job summary (see :func:`run`)."""
    cfg = OmegaConf.to_container(dcfg, resolve=True)
    assert isinstance(cfg, dict)
    hc = HydraConfig.get()
    job = run(cfg, hc.runtime.choices)
    job["overrides"] = list(hc.overrides.task)
    return job


# -- the callback: per-job summary files, one summary and exit code per (multi)run ---------


def _job_from_return(job_return: JobReturn) -> dict[str, Any]:
    if job_return.status == JobStatus.COMPLETED and isinstance(job_return._return_value,
                                                               dict):
        return dict(job_return._return_value)
    exc = job_return._return_value
    return _job(code=1, error=f"{type(exc).__name__}: {exc}",
                overrides=list(job_return.overrides or []))


def _add(total: dict[str, int], counts: Mapping[str, int]) -> None:
    for k, v in counts.items():
        total[k] = total.get(k, 0) + int(v)


def aggregate(jobs: list[dict[str, Any]]) -> dict[str, Any]:
    """One summary of many job summaries; the exit code is the largest job's code."""
    counts: dict[str, int] = {}
    stored: dict[str, int] = {}
    for j in jobs:
        _add(counts, j.get("counts") or {})
        _add(stored, j.get("stored_counts") or {})
    return {"code": max((int(j["code"]) for j in jobs), default=0), "jobs": len(jobs),
            "failed_jobs": sum(int(j["code"]) != 0 for j in jobs),
            "n_run": sum(int(j.get("n_run", 0)) for j in jobs),
            "skipped": sum(int(j.get("skipped", 0)) for j in jobs),
            "bad": sum(int(j.get("bad", 0)) for j in jobs),
            "not_reached": sum(int(j.get("not_reached") or 0) for j in jobs),
            "counts": counts, "stored_counts": stored}


def format_multirun(jobs: list[dict[str, Any]], total: dict[str, Any]) -> str:
    """The multirun summary: one line per job, then the totals and the exit code."""
    lines = ["", f"mechsweep: multirun of {total['jobs']} job(s)"]
    for j in jobs:
        what = (f"error: {j['error']}" if j.get("error") else
                f"ran {j.get('n_run', 0)} ({_counts_text(j.get('counts') or {}, True)}), "
                f"skipped {j.get('skipped', 0)}")
        lines.append(f"  #{j.get('num', '?')} {' '.join(j.get('overrides') or [])}: "
                     f"exit {j['code']}, {what}")
    stored = {k: v for k, v in total["stored_counts"].items() if v}
    lines.append(f"mechsweep: all jobs: ran {total['n_run']} case(s) "
                 f"({_counts_text(total['counts'], True)}); skipped {total['skipped']} already "
                 f"stored" + (f" ({_counts_text(stored)})" if stored else "")
                 + (f"; {total['not_reached']} case(s) not reached (interrupted)"
                    if total.get("not_reached") else "")
                 + f"; {total['failed_jobs']} job(s) exited non-zero; exit code "
                 f"{total['code']}")
    return "\n".join(lines)


def _write_exit_code(code: int, summary_path: Path | None) -> None:
    target = os.environ.get(EXIT_FILE_ENV)
    if target:
        Path(target).write_text(json.dumps({"code": code, "summary": str(summary_path or "")}))


class SummaryCallback(Callback):
    """Job summaries to files, one summary per multirun, the run's exit code.

    ``on_job_end`` runs where the job ran (a joblib or submitit worker too) and writes
    ``mechsweep_job.json`` into the job's folder; ``on_multirun_end`` runs in the
    launching process, reads every job's file below the sweep folder, prints one summary
    and writes the exit code for the console script (``$MECHSWEEP_EXIT_FILE``).
    """

    def on_job_end(self, config: DictConfig, job_return: JobReturn, **kwargs: Any) -> None:
        """Write the job's summary next to its ``.hydra`` folder."""
        job = _job_from_return(job_return)
        job["num"] = int(config.hydra.job.get("num") or 0)
        out = Path(str(config.hydra.runtime.output_dir))
        out.mkdir(parents=True, exist_ok=True)
        (out / JOB_SUMMARY).write_text(json.dumps(job, indent=1, default=str))

    def on_run_end(self, config: DictConfig, job_return: JobReturn | None = None,
                   **kwargs: Any) -> None:
        """Single run: the job's code is the run's code."""
        if job_return is None:
            return
        job = _job_from_return(job_return)
        _write_exit_code(int(job["code"]), None)

    def on_multirun_start(self, config: DictConfig, **kwargs: Any) -> None:
        """Note the start: job files older than it (a reused sweep folder) are not ours."""
        self._started = time.time() - 1.0

    def on_multirun_end(self, config: DictConfig, **kwargs: Any) -> None:
        """Aggregate every job's summary, print it, record the exit code."""
        sweep = Path(str(config.hydra.sweep.dir))
        started = getattr(self, "_started", 0.0)
        jobs = [json.loads(p.read_text()) for p in sweep.glob(f"**/{JOB_SUMMARY}")
                if p.stat().st_mtime >= started]
        jobs.sort(key=lambda j: int(j.get("num", 0)))
        total = aggregate(jobs)
        if not jobs:  # no job reported: something outside the jobs went wrong
            total["code"] = 1
        print(format_multirun(jobs, total), flush=True)
        if total["code"]:
            print(f"mechsweep: multirun exit code {total['code']} "
                  f"({total['failed_jobs']} of {total['jobs']} job(s) non-zero)",
                  file=sys.stderr)
        path = sweep / RUN_SUMMARY
        sweep.mkdir(parents=True, exist_ok=True)
        path.write_text(json.dumps({**total, "job_summaries": jobs}, indent=1, default=str))
        _write_exit_code(int(total["code"]), path)


# -- describe -----------------------------------------------------------------------------


def describe(argv: list[str]) -> int:
    """``python -m pipeline describe [task=<t>]``: a task's fields, or the list of tasks."""
    from tasks import registry

    names = [a.split("=", 1)[1] if a.startswith("task=") else a for a in argv
             if not a.startswith("-")]
    if any(a in ("-h", "--help") for a in argv):
        print("usage: mechsweep describe [task=<task>]\n"
              "  without a task: list the tasks; with one: every field with its default, "
              "unit, allowed range and description")
        return 0
    if not names:
        print("tasks (python -m pipeline describe task=<task> lists the fields):")
        for n in registry.available():
            try:
                spec = registry.get(n)
            except Exception as exc:  # a broken plugin task must not hide the others
                print(f"  {n:20s} (cannot load: {exc})")
                continue
            doc = (spec.doc or spec.params.__doc__ or "").strip().splitlines()
            print(f"  {n:20s} v{spec.version:6s} {len(spec.params.model_fields):3d} fields  "
                  f"{doc[0] if doc else ''}")
        return 0
    code = 0
    for n in names:
        try:
            spec = registry.get(n)
        except (KeyError, ImportError) as exc:
            print(f"mechsweep describe: {exc}", file=sys.stderr)
            code = 2
            continue
        rows = spec.params.describe()
        print(f"task {spec.name} (version {spec.version}): {len(rows)} fields, SI units")
        heads = ("field", "default", "unit", "range", "doc")
        widths = [min(40, max(len(h), *(len(r[h]) for r in rows))) for h in heads[:-1]]
        print("  ".join(h.ljust(w) for h, w in zip(heads, widths, strict=False)) + "  doc")
        for r in rows:
            print("  ".join(r[h].ljust(w) for h, w in zip(heads, widths, strict=False))
                  + "  " + r["doc"])
    return code
