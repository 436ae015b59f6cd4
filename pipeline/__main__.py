"""``python -m pipeline`` / ``mechsweep``: with no task or experiment chosen, run ``paper``.

Subcommands (``regress``, ``nightly``, ``report``, ``describe``, ``compact``) go to their
module's ``main(argv) -> int``; anything else is a Hydra run of :func:`pipeline.app.app`,
whose exit code the summary callback writes into a temporary file read here.
"""

from __future__ import annotations

import importlib
import json
import os
import sys
import tempfile
from pathlib import Path

# subcommand -> (module, function taking argv and returning the exit code)
SUBCOMMANDS: dict[str, tuple[str, str]] = {
    "regress": ("pipeline.regress", "main"),
    "nightly": ("pipeline.nightly", "main"),
    "report": ("pipeline.report", "main"),
    "describe": ("pipeline.app", "describe"),
    "compact": ("pipeline.compact", "main"),
}
# Flags that only show something: no experiment is added for Hydra's help pages.
HELP_FLAGS = ("--help", "-h", "--hydra-help", "--info", "-i", "--shell-completion", "-sc")


def _subcommand(name: str, argv: list[str]) -> int:
    mod, fn = SUBCOMMANDS[name]
    try:
        func = getattr(importlib.import_module(mod), fn)
    except (ImportError, AttributeError):
        print(f"mechsweep {name}: not available in this installation ({mod}.{fn})",
              file=sys.stderr)
        return 2
    return int(func(argv) or 0)


# parallel presets and backends whose cases do not run in the process pool of pipeline.pool
NO_POOL = ("sequential", "threads", "vectorized", "dask")


def _may_use_pool(args: list[str]) -> bool:
    """Whether this run will likely start the process pool (the default ``parallel=loky``,
    no launcher that runs the jobs in other processes, not only a help page)."""
    for a in args:
        key, _, value = a.lstrip("+~").partition("=")
        if key in HELP_FLAGS or key == "hydra/launcher" or key in (
                "parallel", "parallel.backend") and value in NO_POOL:
            return False
    return True


def main() -> None:
    """Console entry point; exits with the run's (or multirun's) exit code."""
    args = sys.argv[1:]
    if args and args[0] in SUBCOMMANDS:
        sys.exit(_subcommand(args[0], args[1:]))
    chosen = any(a.lstrip("+~").split("=")[0] in ("task", "experiment") for a in args)
    if not chosen and not any(a.split("=")[0] in HELP_FLAGS for a in args):
        sys.argv.append("experiment=paper")
    if _may_use_pool(args):
        from pipeline import pool
        from tasks import registry

        # the fork server imports the tasks while Hydra composes the config (~1 s): the
        # chosen task's module, or for an experiment every registered one
        chosen_task = [v for k, _, v in (a.lstrip("+~").partition("=") for a in args)
                       if k == "task"]
        names = [t for t in chosen_task if t in registry.names()] or registry.names()
        pool.prestart([registry.module_of(n) for n in names])
    from pipeline.app import EXIT_FILE_ENV, app

    fd, name = tempfile.mkstemp(prefix="mechsweep-exit-", suffix=".json")
    os.close(fd)
    exit_file = Path(name)
    os.environ[EXIT_FILE_ENV] = str(exit_file)
    try:
        app()
        text = exit_file.read_text()
        code = int(json.loads(text)["code"]) if text else 0
    finally:
        exit_file.unlink(missing_ok=True)
    sys.exit(code)


if __name__ == "__main__":
    main()
