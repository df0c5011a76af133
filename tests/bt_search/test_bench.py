"""The benchmark command runs and reports its figures (their values are not asserted: speed
targets live in the benchmark's output, never in timed tests)."""

from __future__ import annotations

import json
import os
import pathlib
import subprocess
import sys

ROOT = pathlib.Path(__file__).resolve().parents[2]


def test_bench_quick_json_on_multiplication() -> None:
    res = subprocess.run([sys.executable, "-m", "bt_search", "bench",
                          str(ROOT / "scenarios" / "multiplication.yaml"), "--quick", "--json"],
                         capture_output=True, text=True, timeout=600, check=False,
                         env=dict(os.environ, PYTHONPATH=str(ROOT)))
    assert res.returncode == 0, res.stderr
    figures = json.loads(res.stdout)
    for key in ("runtime_speedup", "parallel_speedup", "executor_overhead_ms_process",
                "peak_rss_mb"):
        assert isinstance(figures[key], float), key
    assert figures["runtime_speedup"] > 1.0  # compiled closures beat py_trees by far
