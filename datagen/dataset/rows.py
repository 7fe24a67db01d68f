"""One sample of a plan to one row of a shard: machine, simulation, measurement chain, labels."""
from __future__ import annotations

import dataclasses
import json
from functools import lru_cache

import numpy as np
import pyarrow as pa

from ..diagnostics.indicators import MachineInfo, indicator_names, recording_indicators
from ..machines.load import load_machine
from ..sim.sensors import coloured_noise, tones
from ..sim.simulate import Settings, simulate
from . import storage
from .spec import SampleSpec



@lru_cache(maxsize=64)
def _machine(name: str, overrides: tuple):
    return load_machine(name, dict(overrides))


def machine_for(spec: SampleSpec):
    return _machine(spec.machine, tuple(sorted(spec.machine_overrides.items())))


def indicator_columns(manifest) -> dict:
    """The indicator columns (name -> ``pa.float64()``) of a manifest's shards: none unless it says
    ``indicators: true``; else those of :func:`datagen.diagnostics.indicators.indicator_names` for
    its machine and primary sensor."""
    if not manifest.indicators:
        return {}
    info = MachineInfo.from_machine(manifest.nominal_machine, manifest.sensors[0])
    return {name: pa.float64() for name in indicator_names(info)}


def make_row(spec: SampleSpec, sensors: tuple[str, ...] | None = None, indicators: bool = False) -> dict:
    """Simulate ``spec`` and return its row: labels, signals (float32) and resolved parameters.

    The simulation draws from ``SeedSequence([seed, index])``; gain, coloured background noise and
    narrowband interference from ``SeedSequence([seed, index, 2])``; ``sensors`` selects and orders
    the accelerometers (the first becomes ``accel``, the others ``accel_<name>``). With
    ``indicators``, the row also holds the condition indicators of the primary sensor (float64
    columns, see :func:`indicator_columns`), computed on the float32 signals as stored."""
    machine = machine_for(spec)
    rec = simulate(machine, spec.scenario, spec.duration_s, np.random.SeedSequence([spec.seed, spec.index]),
                   Settings(fidelity=spec.fidelity, virtual_sensor=spec.virtual_sensor))
    rng = np.random.default_rng([spec.seed, spec.index, 2])
    names = list(sensors) if sensors else list(rec.accel)
    t = np.arange(len(rec.tacho)) / rec.fs
    noise = spec.noise
    hum = tones(t, [i.frequency_hz for i in noise.interference], [i.amplitude for i in noise.interference],
                [i.phase for i in noise.interference])
    accel = {name: noise.gain * rec.accel[name] + hum
             + coloured_noise(rng, len(t), rec.fs, noise.coloured_level, noise.coloured_exponent) for name in names}
    params = dict(rec.params, noise=dataclasses.asdict(noise), machine_overrides=spec.machine_overrides,
                  sample={"index": spec.index, "seed": spec.seed, "machine": spec.machine})
    rec = dataclasses.replace(rec, accel=accel, params=json.dumps(params, sort_keys=True, default=_jsonable))
    extra = None
    if indicators:
        extra = recording_indicators(accel[names[0]].astype(np.float32), rec.fs, rec.tacho.astype(np.float32),
                                     MachineInfo.from_machine(machine, names[0]))
    return storage.row_from_recording(spec, rec, extra)


def _jsonable(x):
    if isinstance(x, np.generic):
        return x.item()
    if isinstance(x, np.ndarray):
        return x.tolist()
    raise TypeError(f"not JSON serialisable: {type(x).__name__}")
