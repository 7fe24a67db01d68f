"""The internal step against what it buys, per preset machine (figures printed, nothing asserted).

    python benchmarks/bench_step.py [--duration 1] [--smoke]

The simulator chooses its internal step from the model: ``Settings.steps_per_period`` (default 10)
steps per period of the linearised model's highest mode, rounded up to an integer number of steps per
output sample (``datagen.sim.simulate.oversampling``), with steps through a spall's steep parts refined.
For each preset with a localized outer-race spall on its first bearing, at its own output rate, the
same recording (seed, draws and kinematics do not depend on the step) is simulated with 5, 8, 10, 20
and 40 steps per period. Printed per step: the internal rate, the CPU time of ``simulate()``, and against
the finest step the relative rms difference of the output signal and the change of the
squared-envelope line at BPFO and at 2 BPFO (demodulated around the bearing's pedestal resonance, as
``tests/test_integrator.py``'s step-halving test does, whose bound on the default step is 1 %). The
default is worth its cost when the next coarser step misses that bound and the finer ones change the
signal by little more than they cost.
"""
from __future__ import annotations

import argparse
import os
import sys
import time

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)

from datagen.diagnostics import band_amplitude, bearing_frequencies, envelope_spectrum  # noqa: E402
from datagen.machines.load import load_machine  # noqa: E402
from datagen.sim.simulate import Settings, default_scenario, simulate  # noqa: E402

PRESETS = ("bearing_rig", "mfpt_rig", "uestc_rig", "unsw_spur_gearbox")
STEPS_PER_PERIOD = (5.0, 8.0, 10.0, 20.0, 40.0)


def bpfo_lines(rec, machine, scenario) -> np.ndarray:
    """Squared-envelope amplitudes at BPFO and 2 BPFO of the output signal, demodulated over the
    faulty bearing's pedestal resonance (within the output band)."""
    b = machine.bearings[scenario.faults[0].bearing]
    shaft_hz = machine.operating.speed_hz * rec.diagnostics["operating_point"].model.line_ratio[b.shaft]
    bpfo = bearing_frequencies(b.n_balls, b.ball_diameter, b.pitch_diameter, np.degrees(b.contact_angle), shaft_hz).bpfo
    f_res = min(b.pedestal.resonator_frequency, 0.35 * rec.fs)
    freqs, ses = envelope_spectrum(rec.primary, rec.fs, band=(0.7 * f_res, 1.3 * f_res))
    return np.array([band_amplitude(freqs, ses, k * bpfo) for k in (1, 2)])


def study(name: str, duration: float, steps=STEPS_PER_PERIOD) -> list[dict]:
    machine = load_machine(name)
    scenario = default_scenario(machine, "bearing_outer_race")
    simulate(machine, scenario, 0.02, 0)  # compile / load the JIT cache
    rows = []
    for spp in steps:
        t = time.process_time()
        rec = simulate(machine, scenario, duration, 5, Settings(steps_per_period=spp))
        rows.append({"steps_per_period": spp, "cpu": time.process_time() - t, "rec": rec,
                     "rate": rec.fs * rec.params["settings"]["oversampling"], "lines": bpfo_lines(rec, machine, scenario)})
    finest = rows[-1]
    for r in rows:
        r["rms"] = float(np.sqrt(np.mean((r["rec"].primary - finest["rec"].primary) ** 2) / np.mean(finest["rec"].primary ** 2)))
        r["line_change"] = r["lines"] / finest["lines"] - 1
    return rows


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--duration", type=float, default=1.0, help="seconds per recording (default 1)")
    ap.add_argument("--smoke", action="store_true", help="bearing_rig only, 0.05 s, two steps: a quick run of every "
                    "measurement, figures meaningless")
    a = ap.parse_args()
    presets, steps = (PRESETS, STEPS_PER_PERIOD) if not a.smoke else (("bearing_rig",), (10.0, 20.0))
    duration = 0.05 if a.smoke else a.duration
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    print(f"{duration:g} s recordings, outer-race spall, one core; load average {load:.1f}. Against the finest step: "
          "output rms difference, BPFO and 2 BPFO envelope lines")
    for name in presets:
        rows = study(name, duration, steps)
        base = next((r for r in rows if r["steps_per_period"] == Settings().steps_per_period), rows[0])
        for r in rows:
            default = " (default)" if r["steps_per_period"] == Settings().steps_per_period else ""
            print(f"  {name:18s} {r['steps_per_period']:4g} steps/period{default:10s} {r['rate'] / 1e3:6.0f} kHz "
                  f"{r['cpu']:6.2f} s CPU ({r['cpu'] / base['cpu']:4.2f}x); rms {r['rms']:.1e}, lines "
                  + " / ".join(f"{c:+.2%}" for c in r["line_change"]))


if __name__ == "__main__":
    main()
