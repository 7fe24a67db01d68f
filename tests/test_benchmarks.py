"""Every benchmark's smoke mode runs (a broken benchmark fails here; its figures are not checked)."""
import os
import subprocess
import sys
from pathlib import Path

import pytest

BENCHMARKS = Path(__file__).resolve().parents[1] / "benchmarks"


@pytest.mark.parametrize("script, printed", [
    ("bench_simulator.py", "us/step"),
    ("bench_builder.py", "recordings per hour on 2 jobs"),
    ("bench_training.py", "windows/s"),
    ("bench_reduction.py", "reduced vs full"),
    ("bench_cms.py", "cms with impulse_response"),
    ("bench_calibrate.py", "PSD fits"),
    ("bench_step.py", "steps/period (default)"),
])
def test_benchmark_smoke(script, printed, tmp_path):
    root = str(BENCHMARKS.parent)
    env = {**os.environ, "PYTHONPATH": root, "GEARBOX_DATAGEN_CACHE": str(tmp_path / "fe_cache")}
    done = subprocess.run([sys.executable, str(BENCHMARKS / script), "--smoke"], capture_output=True, text=True,
                          timeout=600, env=env)
    assert done.returncode == 0, done.stderr[-2000:]
    assert printed in done.stdout
