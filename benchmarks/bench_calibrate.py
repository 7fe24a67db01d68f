"""Time of ``datagen calibrate`` for one rig from 10 recordings of 10 s (figures printed, nothing asserted).

    python benchmarks/bench_calibrate.py [--recordings 10] [--duration 10] [--jobs 2] [--max-modes N] [--smoke]

The recordings are simulated from ``uestc_rig`` with three fixed path modes instead of its drawn path
and housing modes, a coloured background and a 50 Hz line, at speeds spread over +-5 % (a measured
tacho each), and imported; then the command runs from the preset as it is, in a fresh process
(``python -m datagen.cli calibrate ... --machine uestc_rig --jobs N``), after one warm-up run that
fills the JIT cache. Prints the wall time of the command (goal: under a minute on 2 cores) and of its
parts (the simulation of the structure, the fit), and the recovered modes against the true ones.
``--smoke``: 2 recordings of 1 s on 1 job, at most 2 path modes fitted (``--max-modes 2``), no
warm-up, for the test suite.
"""
from __future__ import annotations

import argparse
import dataclasses
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from datagen.dataset.importers import Source, import_recordings  # noqa: E402
from datagen.machines.load import load_machine  # noqa: E402
from datagen.machines.schema import PathMode  # noqa: E402
from datagen.sim.scenario import LoadProfile, Scenario, SpeedProfile  # noqa: E402
from datagen.sim.sensors import coloured_noise, tones  # noqa: E402
from datagen.sim.simulate import simulate  # noqa: E402

MODES = (PathMode(1500.0, 0.03, 0.5), PathMode(3200.0, 0.02, 0.8), PathMode(5200.0, 0.04, 1.0))
DRAWN = {"sensors.accel.path.n_modes": 0, "sensors.accel.path.housing.n_modes": 0}  # what the known machine lacks


def measured(folder: Path, n: int, duration: float) -> Path:
    base = load_machine("uestc_rig", DRAWN)
    s = base.sensors["accel"]
    machine = dataclasses.replace(base, sensors={"accel": dataclasses.replace(
        s, path=dataclasses.replace(s.path, modes=MODES))})
    sources = []
    for i, speed in enumerate(np.linspace(0.95, 1.05, n) * base.operating.speed_hz):
        rec = simulate(machine, Scenario(SpeedProfile(speed), LoadProfile(0.2), ()), duration, i)
        t = np.arange(len(rec.tacho)) / rec.fs
        x = rec.accel["accel"] + coloured_noise(np.random.default_rng(i), len(t), rec.fs, 0.3, 1.0) + tones(
            t, [50.0, 100.0], [0.2, 0.1], [0.0, 1.0])
        np.savez(folder / f"r{i}.npz", accel=x, tacho=rec.tacho)
        sources.append(Source(str(folder / f"r{i}.npz"), label="healthy", fs_hz=rec.fs, speed_hz=16.0, load_nm=0.2,
                              key="accel", tacho_key="tacho"))
    import_recordings(sources, str(folder / "measured"), progress=False)
    return folder / "measured"


def timed_run(data: Path, out: Path, jobs: int, max_modes: int | None = None) -> tuple[float, str]:
    cmd = [sys.executable, "-m", "datagen.cli", "calibrate", str(data), "--machine", "uestc_rig",
           "--out", str(out / "m.yaml"), "--manifest-out", str(out / "f.yaml"), "--jobs", str(jobs)]
    if max_modes is not None:
        cmd += ["--max-modes", str(max_modes)]
    start = time.perf_counter()
    done = subprocess.run(cmd, capture_output=True, text=True, cwd=ROOT, check=True)
    return time.perf_counter() - start, done.stdout


def parts(data: Path, jobs: int, max_modes: int | None = None) -> dict:
    """The command's two costly steps timed in this process."""
    from datagen.calibrate import pipeline

    times = {}
    real_sim, real_fit = pipeline.simulate_recordings, pipeline.fit_path

    def sim(*a, **k):
        t = time.perf_counter()
        out = real_sim(*a, **k)
        times["simulate"] = times.get("simulate", 0.0) + time.perf_counter() - t
        return out

    def fit(*a, **k):
        t = time.perf_counter()
        out = real_fit(*a, **k)
        times["fit"] = times.get("fit", 0.0) + time.perf_counter() - t
        return out

    pipeline.simulate_recordings, pipeline.fit_path = sim, fit
    c = pipeline.calibrate(str(data), "uestc_rig", jobs=jobs,
                           **({} if max_modes is None else {"max_modes": max_modes}))
    pipeline.simulate_recordings, pipeline.fit_path = real_sim, real_fit
    return {**times, "modes": c.joint.modes}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--recordings", type=int, default=10)
    ap.add_argument("--duration", type=float, default=10.0)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--max-modes", type=int, help="most path modes fitted (default: the command's, 12)")
    ap.add_argument("--smoke", action="store_true", help="2 recordings of 1 s on 1 job, at most 2 path modes, no warm-up")
    args = ap.parse_args()
    n, duration = (2, 1.0) if args.smoke else (args.recordings, args.duration)
    if args.smoke:
        args.jobs, args.max_modes = 1, 2  # the greedy fit's cost grows with each mode it adds
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        data = measured(tmp, n, duration)
        if not args.smoke:
            timed_run(data, tmp, args.jobs, args.max_modes)  # warm-up: the JIT cache of the workers
        wall, stdout = timed_run(data, tmp, args.jobs, args.max_modes)
        p = parts(data, args.jobs, args.max_modes)
    print(f"calibrate {n} recordings of {duration:g} s on {args.jobs} jobs: {wall:.1f} s wall (goal < 60 s for 10 x 10 s "
          f"on 2 cores); structure simulated in {p['simulate']:.1f} s, PSD fits {p['fit']:.1f} s")
    for got, want in zip(p["modes"], MODES):
        print(f"  mode {want.frequency:g} Hz, zeta {want.damping_ratio:g}: fitted {got.frequency:.1f} Hz "
              f"({100 * (got.frequency / want.frequency - 1):+.2f} %), zeta {got.damping_ratio:.4f} "
              f"({100 * (got.damping_ratio / want.damping_ratio - 1):+.1f} %)")
    print(stdout.strip().splitlines()[0])


if __name__ == "__main__":
    main()
