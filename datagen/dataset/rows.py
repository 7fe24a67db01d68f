"""One sample of a plan to one row of a shard: machine, simulation, measurement chain, labels."""
from __future__ import annotations

import dataclasses
import json
import math
from functools import lru_cache

import numpy as np
import pyarrow as pa

from ..diagnostics.indicators import MachineInfo, indicator_names, recording_indicators
from ..machines.load import load_machine
from ..sim.sensors import coloured_noise, tones
from ..sim.simulate import Settings, simulate
from ..sim.timing import SpeedProfiles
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
    """Simulate ``spec`` and return its row: labels, signals (float32), resolved parameters, the
    primary sensor's ``snr_db`` and the simulator's ``fault_visibility``.

    The simulation draws from ``SeedSequence([seed, index])``; the phases of the shaft orders and the
    coloured background noise from ``SeedSequence([seed, index, 2])`` (gain, interference and line
    tones are drawn with the sample); ``sensors`` selects and orders the accelerometers (the first
    becomes ``accel``, the others ``accel_<name>``). With ``indicators``, the row also holds the
    condition indicators of the primary sensor (float64 columns, see :func:`indicator_columns`),
    computed on the float32 signals as stored."""
    machine = machine_for(spec)
    rec = simulate(machine, spec.scenario, spec.duration_s, np.random.SeedSequence([spec.seed, spec.index]),
                   Settings(fidelity=spec.fidelity, virtual_sensor=spec.virtual_sensor))
    rng = np.random.default_rng([spec.seed, spec.index, 2])
    names = list(sensors) if sensors else list(rec.accel)
    t = np.arange(len(rec.tacho)) / rec.fs
    noise = spec.noise
    hum = background_tones(spec, t, rng)
    accel = {name: noise.gain * rec.accel[name] + hum
             + coloured_noise(rng, len(t), rec.fs, noise.coloured_level, noise.coloured_exponent) for name in names}
    primary = names[0]
    # the simulator's signal_rms is that of its first sensor, before its own noise floor
    signal_rms = rec.checks.get("signal_rms") if primary == next(iter(rec.accel)) else None
    # from the float32 signals as stored and float32-rounded checks: the float64 simulation may differ
    # in its last bits between BLAS thread counts (--jobs), the stored figures must not
    single = lambda v: None if v is None else float(np.float32(v))  # noqa: E731
    checks = {"snr_db": single(snr_db(rec.accel[primary].astype(np.float32), accel[primary].astype(np.float32),
                                      noise.gain, machine.sensors[primary].noise_floor, single(signal_rms))),
              "fault_visibility": single(rec.checks.get("fault_visibility", math.nan))}
    params = dict(rec.params, noise=dataclasses.asdict(noise), machine_overrides=spec.machine_overrides,
                  sample={"index": spec.index, "seed": spec.seed, "machine": spec.machine})
    rec = dataclasses.replace(rec, accel=accel, params=json.dumps(params, sort_keys=True, default=_jsonable))
    if indicators:
        checks |= recording_indicators(accel[primary].astype(np.float32), rec.fs, rec.tacho.astype(np.float32),
                                       MachineInfo.from_machine(machine, primary))
    return storage.row_from_recording(spec, rec, checks)


def background_tones(spec: SampleSpec, t: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """The narrowband background of a sample at times ``t``: its interference and line tones, and its
    shaft orders following the input shaft's nominal angle (phases drawn from ``rng``)."""
    noise = spec.noise
    fixed = noise.interference + noise.line
    out = tones(t, [i.frequency_hz for i in fixed], [i.amplitude for i in fixed], [i.phase for i in fixed])
    if noise.shaft_orders:
        phases = rng.uniform(0.0, 2.0 * math.pi, len(noise.shaft_orders))
        angle = SpeedProfiles(spec.scenario.speed, spec.scenario.load, spec.duration_s).angle(t)
        for so, phase in zip(noise.shaft_orders, phases):
            out += so.amplitude * np.sin(so.order * angle + phase)
    return out


def snr_db(clean: np.ndarray, noisy: np.ndarray, gain: float, floor_rms: float,
           signal_rms: float | None = None) -> float:
    """``20 log10(signal rms / noise rms)`` (dB) of a sensor: ``clean`` the simulated acceleration (its
    white floor of rms ``floor_rms`` included), ``noisy`` it times ``gain`` plus the measurement chain's
    background. The signal is ``gain * signal_rms`` (the simulated rms before the floor), else
    ``gain * rms(clean)``; the noise power that of everything the chain added, ``noisy - gain * clean``,
    plus the floor's ``(gain * floor_rms)^2`` (independent noises: their powers add). +inf without noise."""
    signal_power = float(np.mean(clean**2)) if signal_rms is None else signal_rms**2
    noise_power = float(np.mean((noisy - gain * clean) ** 2)) + (gain * floor_rms) ** 2
    with np.errstate(divide="ignore", invalid="ignore"):
        return float(10.0 * np.log10(np.float64(gain**2 * signal_power) / noise_power))


def _jsonable(x):
    if isinstance(x, np.generic):
        return x.item()
    if isinstance(x, np.ndarray):
        return x.tolist()
    raise TypeError(f"not JSON serialisable: {type(x).__name__}")
