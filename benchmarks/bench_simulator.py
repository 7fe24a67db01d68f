"""Speed and memory of the lumped-parameter simulator on the default machine (figures printed).

    python benchmarks/bench_simulator.py [--duration 10] [--skip-reference] [--skip-memory] [--smoke]
    python benchmarks/bench_simulator.py --baseline main [--duration 5] [--rounds 3]

Prints: JIT compilation (cold, and loading the cache in a new process); microseconds per integration
step of the compiled loop at the internal rate and its real-time factor (simulated seconds per CPU second,
one core), end to end including set-up and decimation, for the default machine as shipped and idealised
(without its realism: background, race surfaces, healthy-machine forces, transfer path) in the same run; the step's flop count and the
fraction of this core's measured peak (single-threaded DGEMM); the ratio to scipy's solve_ivp on the
same model at matched accuracy (both against a tight-tolerance reference on a short segment); and the
peak memory of a 60 s recording; and the named inputs of the compiled loop (its arrays grouped in
named tuples) against the same loop taking every array as an argument of its own, the calling
convention before them, on the same recordings in the same run. With ``--baseline REV``: the loop's and the end-to-end figures of
the git revision (or checkout) REV, the baseline, and of this tree, the candidate, in fresh processes
taking turns, the best of ``--rounds`` each, and their ratios.
"""
from __future__ import annotations

import argparse
import ast
import inspect
import json
import os
import resource
import subprocess
import sys
import tempfile
import time

import numba
import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.environ.get("BENCH_TREE", os.path.dirname(HERE))  # the tree measured (--baseline: each in turn)
sys.path.insert(0, ROOT)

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


def timed_simulate(machine, scenario, duration, seed=0, settings=Settings(), kernel=integrate.run_block):
    """simulate() with the compiled loop (``kernel``, by default ``run_block``) and its own time
    measured: (recording, loop CPU s, steps, wall s, CPU s)."""
    import datagen.sim.simulate as simmod

    calls = []

    def timed(*args):
        t = time.thread_time()  # CPU time: the machine may be shared
        out = kernel(*args)
        calls.append(time.thread_time() - t)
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


CASES = [("default", "unsw_spur_gearbox", {}, fault) for fault in ("healthy", "bearing_outer_race", "gear_crack")]
IDEALISED = [("idealised", "unsw_spur_gearbox", None, fault) for fault in ("healthy", "bearing_outer_race", "gear_crack")]
RIG = [("rig 48 kHz", "bearing_rig", {}, "bearing_outer_race"),
       ("rig 12 kHz", "bearing_rig", {"operating.fs_out": "12 kHz"}, "bearing_outer_race")]


def kernel_figures(duration: float, cases) -> list[dict]:
    """Per case (label, machine, overrides or None for the idealised machine, fault): the loop's and
    the end-to-end times of one ``duration`` recording after a warm-up."""
    sys.path.insert(0, os.path.join(ROOT, "tests"))
    from idealised import ideal_overrides  # noqa: E402

    out = []
    for label, name, overrides, fault in cases:
        m = load_machine(name, ideal_overrides(name) if overrides is None else overrides)
        sc = default_scenario(m, fault)
        simulate(m, sc, 0.05, 0)  # compile / load the cache
        rec, loop, steps, wall, cpu = timed_simulate(m, sc, duration)
        out.append(dict(label=label, fault=fault, loop=loop, steps=steps, wall=wall, cpu=cpu,
                        dof=len(rec.diagnostics["operating_point"].model.dofs), modes=len(rec.diagnostics["modal"].lam),
                        khz=rec.fs * rec.params["settings"]["oversampling"] / 1e3,
                        flops=step_flops(rec.diagnostics["modal"], m)))
    return out


def kernel_speed(duration: float, cases=CASES + IDEALISED) -> None:
    """The default machine as shipped and idealised (no background, race surfaces, healthy-machine
    forces, transfer path: the model before the realism work), in the same run."""
    for f in kernel_figures(duration, cases):
        us = f["loop"] / f["steps"] * 1e6
        print(f"{f['label']:9s} {f['fault']:20s} {f['dof']} DOF, {f['modes']} modes: {us:.3f} us/step (~{f['steps']} "
              f"steps at {f['khz']:.0f} kHz), loop {duration / f['loop']:.1f}x real time, end to end "
              f"{duration / f['cpu']:.1f}x real time on one core ({f['cpu']:.2f} s CPU, {f['wall']:.2f} s wall); "
              f"{f['flops']} flop/step = {f['flops'] / us / 1e3:.2f} GFLOP/s")
    peak = peak_gflops()
    print(f"single-core DGEMM peak here: {peak:.1f} GFLOP/s -> the loop runs at {f['flops'] / us / 1e3 / peak:.1%} of it")


def positional_kernel():
    """``run_block`` rewritten to take each field of its named-tuple inputs (``md``, ``fm``, ``inp``,
    ``st``) as an argument of its own, ``md.E_re`` becoming ``md_E_re``: the loop's calling convention
    before the named inputs (one positional argument per array), the same body compiled with the same options.
    Returned behind ``run_block``'s signature (the named tuples are unpacked at the call)."""
    groups = {"md": integrate.Modal, "fm": integrate.ForceModel, "inp": integrate.Inputs, "st": integrate.State}

    class Flatten(ast.NodeTransformer):
        def visit_Attribute(self, node):
            self.generic_visit(node)
            if isinstance(node.value, ast.Name) and node.value.id in groups:
                return ast.copy_location(ast.Name(f"{node.value.id}_{node.attr}", node.ctx), node)
            return node

    tree = ast.parse(inspect.getsource(integrate.run_block.py_func))
    fn = Flatten().visit(tree).body[0]
    fn.decorator_list = []
    fn.args.args = [b for a in fn.args.args
                    for b in ([ast.arg(f"{a.arg}_{f}") for f in groups[a.arg]._fields] if a.arg in groups else [a])]
    namespace = dict(vars(integrate))
    exec(compile(ast.fix_missing_locations(tree), "<run_block, positional>", "exec"), namespace)
    options = {k: v for k, v in integrate.run_block.targetoptions.items() if k != "nopython"}
    flat = numba.njit(**options)(namespace[fn.name])

    def kernel(md, fm, inp, st, *rest):
        return flat(*md, *fm, *inp, *st, *rest)
    return kernel


def named_inputs(duration: float, rounds: int, cases=CASES[:2] + RIG[:1]) -> None:
    """The loop with named inputs against its positional twin (:func:`positional_kernel`) on the same
    recordings, taking turns, the best of ``rounds`` each. The two recordings must agree to 1e-9 of
    their rms: under ``fastmath`` LLVM may order sums differently in the two builds (identical today)."""
    positional = positional_kernel()
    for label, name, overrides, fault in cases:
        m = load_machine(name, overrides)
        sc = default_scenario(m, fault)
        best = {}
        for kernel in (integrate.run_block, positional):
            timed_simulate(m, sc, 0.02, kernel=kernel)  # compile / load the cache
        for _ in range(rounds):
            for key, kernel in (("named", integrate.run_block), ("positional", positional)):
                rec, loop, steps, _, _ = timed_simulate(m, sc, duration, kernel=kernel)
                best[key] = min(best.get(key, (np.inf,)), (loop, steps, rec), key=lambda b: b[0])
        (named, steps, a), (flat, _, b) = best["named"], best["positional"]
        gap = max(np.max(np.abs(a.accel[k] - b.accel[k])) / np.std(a.accel[k]) for k in a.accel)
        if not gap < 1e-9:
            raise AssertionError(f"{label} {fault}: the positional loop's recording is {gap:.2g} rms off the named one's")
        print(f"named inputs, {label} {fault}: {named / steps * 1e6:.3f} us/step against {flat / steps * 1e6:.3f} "
              f"with every array an argument of its own ({flat / named:.3f}x; best of {rounds}; recordings "
              f"{gap:.1g} rms apart)")


def compare(baseline: str, duration: float, rounds: int) -> None:
    """The baseline revision against this tree: us/step and real-time factors of the loop and end to
    end, each tree in a fresh process per round, the best round of each (the machine may be shared)."""
    best = {}
    with tempfile.TemporaryDirectory() as tmp:
        if os.path.isdir(baseline):  # a checkout
            tmp = baseline
        else:
            subprocess.run(f"git -C {os.path.dirname(HERE)} archive {baseline} | tar -x -C {tmp}", shell=True, check=True)
        for _ in range(rounds):
            for tree in ("baseline", "candidate"):
                env = {**os.environ, "BENCH_TREE": tmp if tree == "baseline" else os.path.dirname(HERE)}
                out = subprocess.run([sys.executable, os.path.abspath(__file__), "--worker", str(duration)], env=env,
                                     check=True, capture_output=True, text=True).stdout
                for f in map(json.loads, out.splitlines()):
                    key = (tree, f["label"], f["fault"])
                    old = best.get(key, f)
                    best[key] = {**f, "loop": min(f["loop"], old["loop"]), "cpu": min(f["cpu"], old["cpu"])}
    print(f"baseline {baseline} vs this tree, {duration:g} s recordings, best of {rounds} rounds:")
    for (tree, label, fault), b in best.items():
        if tree != "baseline":
            continue
        c = best[("candidate", label, fault)]
        us_b, us_c = (f["loop"] / f["steps"] * 1e6 for f in (b, c))
        print(f"  {label:10s} {fault:20s} loop {us_b:.3f} -> {us_c:.3f} us/step ({duration / b['loop']:.1f}x -> "
              f"{duration / c['loop']:.1f}x real time, {us_b / us_c:.2f}x faster); end to end {duration / b['cpu']:.1f}x "
              f"-> {duration / c['cpu']:.1f}x real time on one core ({b['cpu'] / c['cpu']:.2f}x faster)")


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
    ap.add_argument("--baseline", help="git revision or checkout to compare this tree with (only that is run)")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--worker", type=float, help=argparse.SUPPRESS)  # one tree's figures for --baseline, as JSON
    a = ap.parse_args()
    if a.worker is not None:
        for f in kernel_figures(a.worker, CASES + RIG):
            print(json.dumps(f))
        return
    if a.baseline:
        compare(a.baseline, a.duration, a.rounds)
        return
    print(f"python {sys.version.split()[0]}, numpy {np.__version__}, {os.cpu_count()} cores; "
          f"max RSS so far {resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024:.0f} MB")
    if a.smoke:
        kernel_speed(0.02)
        compare(os.path.dirname(HERE), 0.02, 1)
        reference_ratio(0.002, (1e-5,))
        named_inputs(0.02, 1, CASES[:1])
        return
    jit_warmup()
    kernel_speed(a.duration)
    named_inputs(a.duration, a.rounds)
    if not a.skip_reference:
        reference_ratio()
    if not a.skip_memory:
        memory()


if __name__ == "__main__":
    main()
