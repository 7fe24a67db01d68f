"""``calibrate(measured, machine, overrides)``: a machine fitted to healthy recordings of it.

Steps: read the recordings (by default those labelled ``healthy``) of a dataset in the shard schema;
the shaft speed of each (given, from a measured tacho, or from the spectrum around the nominal
speed); the machine simulated healthy at each speed with no path or housing modes and no sensor
noise (its structure); the transfer path and each recording's background fitted to the measured PSDs
(:mod:`datagen.calibrate.path`); the line frequency and shaft-order lines measured
(:mod:`datagen.calibrate.background`). The equations live in those modules; this one only reads,
simulates and collects.
"""
from __future__ import annotations

import dataclasses
import json
import os
from typing import NamedTuple

import numpy as np

from ..dataset.storage import open_dataset
from ..diagnostics.realism import class_keys
from ..machines.load import MachineError, load_machine
from ..machines.rules import SPEC
from ..machines.schema import Background
from ..progress import progress as bar_of
from ..sim.scenario import LoadProfile, Scenario, SpeedProfile
from ..sim.simulate import Settings, simulate
from .background import line_amplitudes
from .path import MAX_MODES, PathFit, Spectra, fit_path, path_gain
from .spectrum import psd, segment_length
from .speed import speed_from_spectrum, speed_from_tacho

FIT_LOW_HZ = 20.0  # lowest frequency fitted
MAX_SIMULATED_S = 5.0  # the structure is simulated this long at most per recording (twice: with and without
# its periodic forces); 23 Welch segments at 2.4 Hz
LINE_FREQUENCIES = (50.0, 60.0)
MAX_HARMONICS = 10
SHAFT_ORDERS = (1, 2, 3, 4, 5)
LINE_PROMINENCE = 5.0  # a line stands this far (amplitude ratio) above its neighbourhood's median


class Measured(NamedTuple):
    """One measured recording and its shaft speed."""

    sample_id: str
    x: np.ndarray
    fs: float
    speed_hz: float
    """The shaft speed used (Hz)."""
    speed_from: str
    """``--set``, ``tacho`` or ``spectrum``."""
    nominal_hz: float
    load_nm: float


class Tones(NamedTuple):
    """The lines of one recording: peak amplitudes (m/s^2) and prominences."""

    line: np.ndarray
    """Line frequency harmonics 1..MAX_HARMONICS (rows amplitude, prominence)."""
    orders: np.ndarray
    """Shaft orders SHAFT_ORDERS of the measurement (rows amplitude, prominence)."""
    simulated_orders: np.ndarray
    """The same of the simulated structure."""


class Calibration(NamedTuple):
    """Result of :func:`calibrate`."""

    machine: object
    """The machine calibration started from (overrides applied, ``fs_out`` the recordings')."""
    sensor: str
    recordings: list
    """:class:`Measured` per recording."""
    spectra: list
    """:class:`~datagen.calibrate.path.Spectra` per recording."""
    joint: PathFit
    """Shared modes, scale and background per recording."""
    each: list
    """One :class:`PathFit` per recording (modes refitted to it alone), for the spread."""
    tones: list
    """:class:`Tones` per recording."""
    line_frequency: float | None
    band: tuple
    overrides: dict


def machine_error_line(e: MachineError) -> str:
    """A machine problem report on one line."""
    return " ".join(line.strip() for line in str(e).splitlines())


def read_measured(path, unlabelled: bool = False, speed_hz: float | None = None) -> list[Measured]:
    """The recordings to calibrate from (``healthy`` ones, or all with ``unlabelled``) and their speeds."""
    ds = open_dataset(path)
    columns = ["sample_id", "label_name", "fault_type", "fs_hz", "speed_hz", "load_nm", "accel", "tacho", "params"]
    table = ds.to_table(columns=columns)
    labels, types = table["label_name"].to_pylist(), table["fault_type"].to_pylist()
    keep = [i for i, (name, kind) in enumerate(zip(labels, types)) if unlabelled or "healthy" in class_keys(name, kind)]
    if not keep:
        raise ValueError(f"{path}: no recording labelled healthy (labels: {', '.join(sorted(set(labels)))}); "
                         "calibrate from all of them with --unlabelled")
    rates = sorted({table["fs_hz"][i].as_py() for i in keep})
    if len(rates) > 1:
        raise ValueError(f"{path}: recordings at {len(rates)} sample rates ({', '.join(f'{r:g}' for r in rates)} Hz); "
                         "calibrate from the recordings of one rate")
    out = []
    for i in keep:
        row = {c: table[c][i].as_py() for c in ("sample_id", "fs_hz", "speed_hz", "load_nm")}
        x = np.asarray(table["accel"][i].values, dtype=float)
        fs, nominal = float(row["fs_hz"]), float(row["speed_hz"])
        tacho_note = json.loads(table["params"][i].as_py() or "{}").get("tacho", "")
        if speed_hz is not None:
            speed, source = speed_hz, "--set"
        elif not str(tacho_note).startswith("synthesised"):
            speed, source = speed_from_tacho(np.asarray(table["tacho"][i].values, dtype=float), fs), "tacho"
        else:
            speed, source = speed_from_spectrum(x, fs, nominal), "spectrum"
        out.append(Measured(row["sample_id"], x, fs, speed, source, nominal, float(row["load_nm"])))
    return out


def broadband_excitations(machine) -> dict[str, float]:
    r"""The machine's random excitations, by path, that are not zero: every background amplitude
    (:class:`~datagen.machines.schema.Background`: force densities on pedestals and frame, the impacts'
    impulse; not a rate, a field of dimension frequency in the rules) and each bearing's race waviness,
    roughness and ball size spread. The structure's broadband response grows with their squares
    together, so the fitted scale :math:`s` of its PSD multiplies each by :math:`\sqrt{s}` (as long as
    the contacts respond about linearly to them)."""
    out = {f"background.{f.name}": getattr(machine.background, f.name)
           for f in dataclasses.fields(machine.background) if SPEC[Background][f.name][0] != "frequency"}
    for name, b in machine.bearings.items():
        for field in ("waviness", "roughness", "ball_size_spread"):
            out[f"bearings.{name}.surface.{field}"] = getattr(b.surface, field)
    return {path: value for path, value in out.items() if value > 0}


def fixed_path(path, modes=()):
    """``path`` without drawn modes (neither its own nor its housing's), with the fixed ``modes`` only. A
    measured machine has its own resonances, not a new random draw of them in every recording: the
    fitted modes stand for all of them (path and housing alike; a PSD cannot tell which of the two
    parallel paths a resonance lies on)."""
    housing = dataclasses.replace(path.housing, n_modes=0, force_density=0.0)  # no modes to carry it
    return dataclasses.replace(path, n_modes=0, modes=tuple(modes), housing=housing)


def structure_machine(machine, sensor: str, periodic: bool = True):
    """``machine`` with only ``sensor``, without its path and housing modes, noise floor and
    quantisation: what the fitted path and background act on; without ``periodic``, also without its
    periodic forces (unbalance, misalignment, the motor's pull and torque ripple): the random
    excitations alone."""
    s = machine.sensors[sensor]
    quiet = dataclasses.replace(s, noise_floor=0.0, adc_bits=0, path=fixed_path(s.path))
    machine = dataclasses.replace(machine, sensors={sensor: quiet})
    if periodic:
        return machine
    shafts = {k: dataclasses.replace(v, unbalance=0.0, misalignment_force=0.0) for k, v in machine.shafts.items()}
    motor = machine.motor and dataclasses.replace(machine.motor, magnetic_pull=0.0, bar_pass_force=0.0, torque_ripple=0.0)
    return dataclasses.replace(machine, shafts=shafts, motor=motor)


def commanded_speed(machine, speed_hz: float, load_nm: float) -> float:
    """The no-load speed a scenario is given for the shaft to turn at ``speed_hz`` under ``load_nm``
    (the inverse of :func:`datagen.sim.excitation.loaded_speed`)."""
    motor = machine.motor
    if motor is None or motor.rated_speed_drop == 0.0:
        return speed_hz
    return speed_hz / (1.0 - motor.rated_speed_drop * load_nm / motor.rated_torque)


def simulate_healthy(machine, rec: Measured, duration_s: float, seed) -> np.ndarray:
    """The first sensor's signal of ``machine`` healthy at the recording's shaft speed and load."""
    speed = SpeedProfile(commanded_speed(machine, rec.speed_hz, rec.load_nm))
    out = simulate(machine, Scenario(speed, LoadProfile(rec.load_nm), ()), duration_s, seed, Settings())
    return next(iter(out.accel.values()))


def simulate_recordings(machine, recordings, seed: int, jobs: int, bar=None) -> list[np.ndarray]:
    """:func:`simulate_healthy` for each recording (at most MAX_SIMULATED_S long), on ``jobs`` processes;
    ``bar`` (a progress bar) advances by one per recording."""
    tasks = [(machine, r, min(len(r.x) / r.fs, MAX_SIMULATED_S), np.random.SeedSequence([seed, i]))
             for i, r in enumerate(recordings)]
    if jobs == 1 or len(tasks) == 1:
        results = (simulate_healthy(*t) for t in tasks)
    else:
        from joblib import Parallel, delayed

        parallel = Parallel(n_jobs=jobs, backend="loky", return_as="generator")
        results = parallel(delayed(simulate_healthy)(*t) for t in tasks)
    out = []
    for y in results:
        out.append(y)
        if bar is not None:
            bar.update()
    return out


def _amplitudes(x, fs, targets) -> np.ndarray:
    """Rows amplitude and prominence of the lines at ``targets``."""
    lines = line_amplitudes(x, fs, targets)
    return np.array([lines.amplitude, lines.prominence])


def line_frequency_of(recordings) -> float | None:
    """The mains frequency whose line stands out in most recordings (None if in none)."""
    votes = {}
    for r in recordings:
        lines = line_amplitudes(r.x, r.fs, LINE_FREQUENCIES)
        best = int(np.argmax(lines.prominence))
        if lines.prominence[best] >= LINE_PROMINENCE:
            votes[LINE_FREQUENCIES[best]] = votes.get(LINE_FREQUENCIES[best], 0) + 1
    return max(votes, key=votes.get) if votes else None


def calibrate(measured, machine: str, overrides: dict | None = None, unlabelled: bool = False, seed: int = 0,
              jobs: int | None = None, max_modes: int = MAX_MODES, progress: bool = False) -> Calibration:
    """Calibrate ``machine`` (preset name or YAML file, with dotted ``overrides``: the known facts) to
    the recordings of the dataset ``measured``, with a progress bar over its simulations and fits when
    ``progress``. Raises ValueError naming the problem (no dataset, no healthy recording, a bad
    override, a sample rate that contradicts the recordings')."""
    overrides = dict(overrides or {})
    try:
        base = load_machine(machine, overrides)
    except MachineError as e:
        raise ValueError(machine_error_line(e)) from None
    if not broadband_excitations(base):
        raise ValueError(f"background.force_density: 0 in {machine}, and no race waviness, roughness or ball size "
                         "spread either; the fit scales the structure's random excitations, so give one a nominal "
                         "value (e.g. --set background.force_density=0.001)")
    given_speed = base.operating.speed_hz if "operating.speed_hz" in overrides else None
    recordings = read_measured(measured, unlabelled, given_speed)
    fs = recordings[0].fs
    if "operating.fs_out" in overrides and base.operating.fs_out != fs:
        raise ValueError(f"--set operating.fs_out={overrides['operating.fs_out']}: the recordings of {measured} are "
                         f"at {fs:g} Hz")
    base = load_machine(machine, {**overrides, "operating.fs_out": fs})
    sensor = next(iter(base.sensors))
    jobs = jobs or os.cpu_count() or 1
    n_fits = 1 if len(recordings) == 1 else 1 + len(recordings)  # the joint fit, then each recording's
    with bar_of(total=2 * len(recordings) + n_fits, desc="calibrate", unit="step", enabled=progress) as bar:
        simulated = simulate_recordings(structure_machine(base, sensor), recordings, seed, jobs, bar)
        random_only = simulate_recordings(structure_machine(base, sensor, periodic=False), recordings, seed, jobs, bar)
        spectra = []
        for r, y, z in zip(recordings, simulated, random_only):
            n = segment_length(fs, min(len(r.x), len(y)))
            f, measured_psd = psd(r.x, fs, n)
            full, random = psd(y, fs, n)[1], psd(z, fs, n)[1]
            spectra.append(Spectra(f, measured_psd, random, fs, np.maximum(full - random, 0.0)))
        band = (FIT_LOW_HZ, Settings().passband * fs)
        joint = fit_path(spectra, band, max_modes)
        bar.update()
        each = [joint]
        if len(spectra) > 1:
            each = []
            for i, s in enumerate(spectra):
                each.append(fit_path([s], band, start=PathFit(joint.modes, joint.scales[i:i + 1],
                                                              joint.backgrounds[i:i + 1], 0.0)))
                bar.update()
    line = line_frequency_of(recordings)
    harmonics = [k * line for k in range(1, MAX_HARMONICS + 1) if k * line < 0.45 * fs] if line else []
    tones = [Tones(_amplitudes(r.x, fs, harmonics) if line else np.zeros((2, 0)),
                   *(_amplitudes(v, fs, [k * r.speed_hz for k in SHAFT_ORDERS]) for v in (r.x, y)))
             for r, y in zip(recordings, simulated)]
    return Calibration(base, sensor, recordings, spectra, joint, each, tones, line, band, overrides)


def order_gain(calibration: Calibration, order: int) -> np.ndarray:
    """The fitted path's amplitude gain at a shaft order, per recording."""
    return np.array([np.sqrt(path_gain([order * r.speed_hz], calibration.joint.modes)[0])
                     for r in calibration.recordings])
