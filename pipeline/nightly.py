"""``python -m pipeline nightly``: the reference suite in every parallel mode, then regress.

Runs experiment ``nightly`` (every task: paper cases plus a small sweep, each status) with
the loky process pool and recordings on, and experiment ``nightly_modes`` with the threading,
sequential and vectorised modes; compares each results dataset with the committed baselines
(the mode runs only for the tasks they contain), and builds the report from the loky run.
Exit code 1 on any drift. ``--bless`` rewrites the baselines from the loky run instead.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
from collections.abc import Sequence
from pathlib import Path

from pipeline import regress, report, store

RUNS: list[tuple[str, str, list[str]]] = [
    ("loky", "nightly", ["parallel=loky", "record=true"]),
    ("threads", "nightly_modes", ["parallel=threads", "record=false"]),
    ("sequential", "nightly_modes", ["parallel=sequential", "record=false"]),
    ("vectorized", "nightly_modes", ["parallel=vectorized", "record=false"]),
]


def run_suite(mode: str, experiment: str, overrides: list[str], out: Path) -> int:
    """One pipeline run of the suite into ``out/<mode>`` (recomputing every case)."""
    cmd = [sys.executable, "-m", "pipeline", f"experiment={experiment}", *overrides,
           f"output_dir={out / mode}", "force=true", "fail_on=[]", "progress=false"]
    print(f"== nightly[{mode}]: {' '.join(cmd[2:])}", flush=True)
    return subprocess.run(cmd, check=False).returncode


def main(argv: Sequence[str] | None = None) -> int:
    """Run the suite in each mode and compare; exit 1 on drift or a broken run."""
    ap = argparse.ArgumentParser(prog="mechsweep nightly", description=__doc__.split("\n")[0])
    ap.add_argument("--output-dir", type=Path, default=Path("outputs") / "nightly")
    ap.add_argument("--baselines", type=Path, default=regress.DEFAULT_BASELINES)
    ap.add_argument("--modes", default=",".join(m for m, _, _ in RUNS))
    ap.add_argument("--bless", action="store_true")
    a = ap.parse_args(argv)
    if not a.bless and not regress.check_baselines(a.baselines):  # before the long suite
        return 2
    modes = [m for m in a.modes.split(",") if m]
    bad = 0
    for mode, experiment, overrides in RUNS:
        if mode not in modes or (a.bless and mode != "loky"):
            continue
        if run_suite(mode, experiment, overrides, a.output_dir) != 0:
            print(f"nightly[{mode}]: the pipeline run itself failed", file=sys.stderr)
            bad += 1
            continue
        results = a.output_dir / mode / "results"
        args = ["--results", str(results), "--baselines", str(a.baselines),
                "--report", str(a.output_dir / mode / "regress")]
        if mode != "loky":
            args += ["--tasks", ",".join(store.tasks_in(results)), "--no-timing"]
        if a.bless:
            args.append("--bless")
        print(f"== regress[{mode}]", flush=True)
        bad += regress.main(args) != 0
    if "loky" in modes:
        report.main(["--output-dir", str(a.output_dir / "loky")])
    print(f"nightly: {'FAILED' if bad else 'OK'} ({bad} failing step(s))")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
