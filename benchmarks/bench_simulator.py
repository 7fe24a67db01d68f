"""Speed and memory of the lumped-parameter simulator on the default machine (figures printed).

    python benchmarks/bench_simulator.py [--duration 10] [--skip-reference] [--skip-memory] [--smoke]

Prints: JIT compilation (cold, and loading the cache in a new process); microseconds per integration
step of the compiled loop at the internal rate and its real-time factor (simulated seconds per CPU second,
one core), end to end including set-up and decimation, for the default machine as shipped and idealised
(without its realism: background, race surfaces, healthy-machine forces, transfer path) in the same run; the step's flop count and the
fraction of this core's measured peak (single-threaded DGEMM); the ratio to scipy's solve_ivp on the
same model at matched accuracy (both against a tight-tolerance reference on a short segment); and the
peak memory of a 60 s recording.
"""
from __future__ import annotations

import argparse
import os
import resource
import subprocess
import sys
import tempfile
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.dirname(HERE))

from datagen.machines.load import load_machine  # noqa: E402
from datagen.sim import integrate  # noqa: E402
from datagen.sim.simulate import Settings, default_scenario, simulate  # noqa: E402


def _timed_subprocess(code: str, env: dict) -> float:
    t = time.perf_counter()
    subprocess.run([sys.executable, "-c", code], check=True, env={**os.environ, **env})
    return time.perf_counter() - t


def jit_warmup() -> None:
    code = ("import time; t=time.perf_counter();"
            "from datagen.machines.load import load_machine; from datagen.sim.simulate import simulate, default_scenario;"
            "m=load_machine(); simulate(m, default_scenario(m, 'healthy'), 0.01, 0);"
            "print(f'{time.perf_counter()-t:.2f}')")
    with tempfile.TemporaryDirectory() as cache:
        env = {"NUMBA_CACHE_DIR": cache, "PYTHONPATH": os.path.dirname(HERE)}
        cold = _timed_subprocess(code, env)
        warm = _timed_subprocess(code, env)
    print(f"JIT: first run in a new process with an empty cache {cold:.2f} s, with the cache {warm:.2f} s "
          f"(Python start-up and imports included)")


def step_flops(system, machine) -> int:
    """Floating-point operations of one step of :func:`datagen.sim.integrate.run_block`: predictor and
    corrector per mode, readout and projection of the nonlinear forces (real rows over [Re z; Im z]),
    the external forces' modal input, ~17 per ball and ~30 more for its race-surface lookups, the mesh,
    the tangent correction, the sensor rows."""
    m, n_r, n_s = len(system.lam), system.R.shape[0], system.S.shape[0]
    n_m = len(machine.meshes)
    n_g = 2 * len(machine.bearings) + n_m
    balls = sum(b.n_rows * b.n_balls for b in machine.bearings.values())
    return (14 * m + 4 * m * n_r + 47 * balls + 20 * n_m + 2 * n_g * n_g + 4 * m * n_g + 12 * m
            + n_s * (4 * m + 2 * n_g))


def peak_gflops() -> float:
    from threadpoolctl import threadpool_limits

    a = np.random.default_rng(0).random((1500, 1500))
    with threadpool_limits(1):
        a @ a
        t = time.perf_counter()
        for _ in range(3):
            a @ a
        dt = (time.perf_counter() - t) / 3
    return 2 * 1500**3 / dt / 1e9


def timed_simulate(machine, scenario, duration, seed=0, settings=Settings()):
    """simulate() with the compiled loop's own time measured: (recording, loop s, steps, wall s, CPU s)."""
    import datagen.sim.simulate as simmod

    calls = []

    def timed(*args):
        t = time.perf_counter()
        out = integrate.run_block(*args)
        calls.append(time.perf_counter() - t)
        return out

    simmod.run_block = timed
    try:
        t0, c0 = time.perf_counter(), time.process_time()
        rec = simulate(machine, scenario, duration, seed, settings)
        wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    finally:
        simmod.run_block = integrate.run_block
    steps = round(rec.params["settings"]["oversampling"] * rec.fs * (duration + rec.params["settings"]["settle_s"]))
    return rec, sum(calls), steps, wall, cpu


def kernel_speed(duration: float, machines=(("default", {}), ("idealised", None))) -> None:
    """The default machine as shipped and idealised (no background, race surfaces, healthy-machine
    forces, transfer path: the model before the realism work), in the same run."""
    sys.path.insert(0, os.path.join(os.path.dirname(HERE), "tests"))
    from idealised import ideal_overrides  # noqa: E402

    for label, overrides in machines:
        m = load_machine("unsw_spur_gearbox", ideal_overrides("unsw_spur_gearbox") if overrides is None else overrides)
        for fault in ("healthy", "bearing_outer_race", "gear_crack"):
            sc = default_scenario(m, fault)
            simulate(m, sc, 0.05, 0)  # compile / load the cache
            rec, loop, steps, wall, cpu = timed_simulate(m, sc, duration)
            us = loop / steps * 1e6
            fl = step_flops(rec.diagnostics["modal"], m)
            ovs = rec.params["settings"]["oversampling"]
            print(f"{label:9s} {fault:20s} {len(rec.diagnostics['operating_point'].model.dofs)} DOF, "
                  f"{len(rec.diagnostics['modal'].lam)} modes: {us:.3f} us/step (~{steps} steps at "
                  f"{rec.fs * ovs / 1e3:.0f} kHz), loop {duration / loop:.1f}x real time, end to end "
                  f"{duration / cpu:.1f}x real time on one core ({cpu:.2f} s CPU, {wall:.2f} s wall); "
                  f"{fl} flop/step = {fl / us / 1e3:.2f} GFLOP/s")
    peak = peak_gflops()
    print(f"single-core DGEMM peak here: {peak:.1f} GFLOP/s -> the loop runs at {fl / us / 1e3 / peak:.1%} of it")


def reference_ratio(segment: float = 0.05, rtols=(1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9)) -> None:
    """solve_ivp (DOP853) on the same model in physical coordinates (tests/reference_model.py): the
    time it needs to match the accuracy of the compiled loop, both measured against solve_ivp at
    rtol 1e-10 with steps no longer than the loop's."""
    sys.path.insert(0, os.path.join(os.path.dirname(HERE), "tests"))
    from reference_model import Reference, rel_rms, steady  # noqa: E402

    m = load_machine("bearing_rig", steady("bearing_rig"))
    sc = default_scenario(m, "bearing_outer_race")
    settings = Settings(record_forces=True, settle_s=0.0)
    simulate(m, sc, segment, 1, settings)
    rec, t_loop, _, t_ours, _ = timed_simulate(m, sc, segment, 1, settings)
    ref = Reference(m, rec)
    t_int = rec.diagnostics["t_internal"]
    truth, _ = ref.solve(t_int, max_step=t_int[1] - t_int[0], rtol=1e-10)
    e_ours = float(rel_rms(rec.diagnostics["accel_internal"][:, 0], truth[:, 0]))
    for rtol in rtols:
        t = time.perf_counter()
        cand, _ = ref.solve(t_int, rtol=rtol, atol_scale=rtol / 1e-9)
        t_ivp = time.perf_counter() - t
        e = float(rel_rms(cand[:, 0], truth[:, 0]))
        print(f"  solve_ivp DOP853 rtol {rtol:.0e}: error {e:.2e} in {t_ivp:.2f} s")
        if e <= e_ours:
            break
    print(f"bearing_rig outer race, {segment * 1e3:.0f} ms: compiled loop error {e_ours:.2e}; "
          f"solve_ivp at matched accuracy {t_ivp:.2f} s vs {t_ours:.3f} s for simulate() with its set-up "
          f"(ratio {t_ivp / t_ours:.0f}x) and {t_loop:.4f} s for the loop alone (ratio {t_ivp / t_loop:.0f}x)")


def memory() -> None:
    code = ("import resource; from datagen.machines.load import load_machine;"
            "from datagen.sim.simulate import simulate, default_scenario; m=load_machine();"
            "simulate(m, default_scenario(m, 'healthy'), 0.01, 0); base=resource.getrusage(resource.RUSAGE_SELF).ru_maxrss;"
            "r=simulate(m, default_scenario(m, 'bearing_outer_race'), 60.0, 0);"
            "print(base, resource.getrusage(resource.RUSAGE_SELF).ru_maxrss)")
    out = subprocess.run([sys.executable, "-c", code], check=True, capture_output=True, text=True,
                         env={**os.environ, "PYTHONPATH": os.path.dirname(HERE)}).stdout.split()
    base, peak = int(out[0]) / 1024, int(out[1]) / 1024
    print(f"60 s recording of the default machine: peak RSS {peak:.0f} MB ({peak - base:.0f} MB above the "
          f"{base:.0f} MB of the imported, warmed-up process); output signals {60 * 48e3 * 2 * 8 / 1e6:.0f} MB")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--duration", type=float, default=10.0)
    ap.add_argument("--skip-reference", action="store_true")
    ap.add_argument("--skip-memory", action="store_true")
    ap.add_argument("--smoke", action="store_true", help="a quick run of every measurement, figures meaningless")
    a = ap.parse_args()
    print(f"python {sys.version.split()[0]}, numpy {np.__version__}, {os.cpu_count()} cores; "
          f"max RSS so far {resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024:.0f} MB")
    if a.smoke:
        kernel_speed(0.02)
        reference_ratio(0.002, (1e-5,))
        return
    jit_warmup()
    kernel_speed(a.duration)
    if not a.skip_reference:
        reference_ratio()
    if not a.skip_memory:
        memory()


if __name__ == "__main__":
    main()
