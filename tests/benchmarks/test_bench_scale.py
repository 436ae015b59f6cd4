"""The scale benchmark script runs (a smoke run at 1/100 of its sizes; figures not checked)."""

import re
import subprocess
import sys
from pathlib import Path

BENCH = Path(__file__).with_name("bench_scale.py")


def test_bench_scale_quick_prints_every_figure():
    r = subprocess.run([sys.executable, str(BENCH), "--quick"], capture_output=True,
                       text=True, timeout=300, check=False)
    assert r.returncode == 0, r.stderr
    vals = dict(line.split(": ", 1) for line in r.stdout.splitlines() if ": " in line)
    for name in ("peak_rss_2k_vs_200_alike_ratio", "peak_rss_2k_vs_200_wide_ratio",
                 "e2e_vs_bare_throughput_ratio_series_on",
                 "e2e_vs_bare_throughput_ratio_series_off",
                 "e2e_vs_bare_throughput_ratio_series_on_no_overlap",
                 "peak_rss_2k_no_overlap_vs_200_wide_ratio",
                 "noop_resume_1k_s", "load_results_3cols_1k_100parts_s",
                 "load_results_3cols_1k_after_compact_s"):
        assert name in vals, r.stdout
        assert re.fullmatch(r"\d+\.\d+", vals[name]), (name, vals[name])
    assert vals["stored_parts"] == "100" and vals["parts_after_compact"] == "1"
