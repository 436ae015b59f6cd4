"""The case-creation / batch-assembly benchmark runs (a small size; figures not checked)."""

import re
import subprocess
import sys
from pathlib import Path

import pytest

BENCH = Path(__file__).with_name("bench_case_rows.py")


@pytest.mark.slow
def test_bench_case_rows_prints_every_figure():
    r = subprocess.run([sys.executable, str(BENCH), "--n", "20000", "--rounds", "1"],
                       capture_output=True, text=True, timeout=600, check=False)
    assert r.returncode == 0, r.stderr
    vals = dict(line.split(": ", 1) for line in r.stdout.splitlines() if ": " in line)
    for name in ("make_cases_before_vs_now_ratio", "prepare_sweep_before_vs_now_ratio",
                 "batch_build_series_on_before_vs_now_ratio",
                 "batch_build_series_off_before_gc_on_vs_now_ratio",
                 "series_block_before_vs_now_ratio"):
        assert re.fullmatch(r"\d+\.\d+", vals[name]), (name, r.stdout)
