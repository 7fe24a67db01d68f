"""Speed of fidelity cms against lpm on the default gearbox, in the same run (figures printed).

    python benchmarks/bench_cms.py [--duration 5] [--skip-impulse-response] [--smoke]

The reduced casing must be in the cache (the first call reduces it: see bench_reduction.py). Prints,
for the lumped model (baseline) and the cms model (candidate): coordinates and modes, the set-up
(cms: reading the cached superelement and assembling), microseconds per step of the compiled loop at
the 192 kHz internal rate, its real-time factor on one core (simulated seconds per CPU second) and
end to end, and the ratios; then the cost of the impulse-response virtual sensor (Approach B: the
full casing's modal model, cached, and an FFT convolution) over the recovered one (Approach A).
"""
from __future__ import annotations

import argparse
import os
import sys
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.dirname(HERE))
sys.path.insert(0, HERE)

from bench_simulator import step_flops, timed_simulate

from datagen.machines.load import load_machine
from datagen.sim.cms import casing_superelement, cms_model
from datagen.sim.simulate import Settings, default_scenario, simulate

SMOKE_CASING = {"cms.casing.element_size": 0.03, "cms.casing.element_order": 1, "cms.casing.n_modes": 60,
                "cms.casing.impulse_response_f_max": 5e3}


def speed(machine, settings: Settings, duration: float) -> dict:
    sc = default_scenario(machine, "bearing_outer_race")
    simulate(machine, sc, 0.05, 0, settings)  # compile, fill the in-memory caches
    rec, loop, steps, wall, cpu = timed_simulate(machine, sc, duration, 0, settings)
    system = rec.diagnostics["modal"]
    return {"dofs": len(rec.diagnostics["operating_point"].model.dofs), "modes": len(system.lam),
            "us": loop / steps * 1e6, "loop_rt": duration / loop, "rt": duration / cpu, "cpu": cpu, "wall": wall,
            "flop": step_flops(system, machine)}


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--duration", type=float, default=5.0)
    ap.add_argument("--skip-impulse-response", action="store_true")
    ap.add_argument("--smoke", action="store_true", help="a coarse casing (30 mm trilinear elements, 60 modes; "
                    "reduced, not read from the cache, on first use), the impulse responses' modes below 5 kHz and "
                    "0.02 s: a quick run of every measurement, figures meaningless")
    args = ap.parse_args()
    if args.smoke:
        args.duration = 0.02
    m = load_machine("unsw_spur_gearbox", SMOKE_CASING if args.smoke else {})
    lpm = speed(m, Settings(), args.duration)  # first, in a process that holds nothing else yet

    t = time.perf_counter()
    se = casing_superelement(m)
    t_read = time.perf_counter() - t
    t = time.perf_counter()
    cms_model(m, np.random.default_rng(0))
    t_assemble = time.perf_counter() - t
    print(f"cms set-up: cached casing superelement ({se.n_boundary} boundary + {len(se.frequencies)} modal, "
          f"fixed-interface modes {se.frequencies[0]:.0f}-{se.frequencies[-1]:.0f} Hz) read in {t_read:.2f} s, "
          f"model assembled in {t_assemble:.2f} s (then kept in memory by each worker)")

    rows = {"lpm": lpm, "cms": speed(m, Settings(fidelity="cms"), args.duration)}
    for name, r in rows.items():
        print(f"{name}: {r['dofs']} coordinates, {r['modes']} modes; {r['us']:.3f} us/step, {r['flop']} flop/step; "
              f"loop {r['loop_rt']:.1f}x real time, end to end {r['rt']:.1f}x real time on one core "
              f"({r['cpu']:.2f} s CPU, {r['wall']:.2f} s wall for {args.duration:g} s)")
    lpm, cms = rows["lpm"], rows["cms"]
    print(f"cms / lpm: {cms['us'] / lpm['us']:.1f}x the time per step for {cms['dofs'] / lpm['dofs']:.1f}x the "
          f"coordinates; cms at {cms['rt']:.1f}x real time end to end (goal >= 1x)")

    if not args.skip_impulse_response:
        settings = Settings(fidelity="cms", virtual_sensor="impulse_response")
        t = time.perf_counter()
        simulate(m, default_scenario(m), 0.01, 0, settings)
        print(f"impulse response: full casing modal model ready in {time.perf_counter() - t:.1f} s "
              f"(computed and cached on first use)")
        b = speed(m, settings, args.duration)
        print(f"cms with impulse_response: end to end {b['rt']:.1f}x real time ({b['cpu']:.2f} s CPU), "
              f"{b['cpu'] / cms['cpu']:.2f}x the CPU time of recovery")


if __name__ == "__main__":
    main()
