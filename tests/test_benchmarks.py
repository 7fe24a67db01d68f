"""Every benchmark's smoke mode runs (a broken benchmark fails here; its figures are not checked)."""
import os
import subprocess
import sys
from pathlib import Path

import pytest

BENCHMARKS = Path(__file__).resolve().parents[1] / "benchmarks"


@pytest.mark.parametrize("script", ["bench_simulator.py"])
def test_benchmark_smoke(script):
    root = str(BENCHMARKS.parent)
    done = subprocess.run([sys.executable, str(BENCHMARKS / script), "--smoke"], capture_output=True, text=True,
                          timeout=600, env={**os.environ, "PYTHONPATH": root})
    assert done.returncode == 0, done.stderr[-2000:]
    assert "us/step" in done.stdout
