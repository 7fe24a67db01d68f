"""The simulator's output against recordings stored from an earlier version (``tests/data/stored_output.npz``):
a change meant only to make the simulator faster (loop order, fused products, cached set-up) keeps every
sensor signal within ``RTOL`` relative rms of them. The compiled loop is built with reassociating
fast-math, so any change to its code may move the last bits; 1e-9 is far below every physical
tolerance of the other tests and far above those rounding differences (~1e-13 measured).

Stored by ``python tests/test_stored_output.py`` (sensor noise and quantisation off, so the signals
are the model's alone) at the commit that last changed the results on purpose; regenerate only then.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from datagen.machines.load import load_machine
from datagen.sim.simulate import default_scenario, simulate

STORED = Path(__file__).parent / "data" / "stored_output.npz"
RTOL = 1e-9
CASES = {  # name: (machine, overrides, fault)
    "unsw_healthy": ("unsw_spur_gearbox", {}, "healthy"),
    "unsw_inner_race": ("unsw_spur_gearbox", {}, "bearing_inner_race"),
    "unsw_gear_crack": ("unsw_spur_gearbox", {}, "gear_crack"),
    "rig_12khz_outer_race": ("bearing_rig", {"operating.fs_out": "12 kHz"}, "bearing_outer_race"),
    "rig_ball": ("bearing_rig", {}, "bearing_ball"),
}


def recordings(case: str) -> dict[str, np.ndarray]:
    name, overrides, fault = CASES[case]
    quiet = {f"sensors.{s}.{k}": 0 for s in load_machine(name).sensors for k in ("noise_floor", "adc_bits")}
    machine = load_machine(name, {**overrides, **quiet})
    rec = simulate(machine, default_scenario(machine, fault), 0.05, 3)
    return {f"{case}/{s}": y for s, y in rec.accel.items()}


@pytest.mark.parametrize("case", CASES)
def test_output_matches_stored(case):
    stored = np.load(STORED)
    for key, y in recordings(case).items():
        ref = stored[key]
        assert np.sqrt(np.mean((y - ref) ** 2) / np.mean(ref**2)) < RTOL, key


if __name__ == "__main__":
    np.savez_compressed(STORED, **{k: v for case in CASES for k, v in recordings(case).items()})
