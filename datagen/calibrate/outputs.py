"""What a :class:`~datagen.calibrate.pipeline.Calibration` is written as: the calibrated machine (every
fitted value with a ``source:`` naming the fit), and a manifest of fault data for that machine whose
randomization ranges cover the spread of the recordings with a margin."""
from __future__ import annotations

import dataclasses
import os
from pathlib import Path

import numpy as np
import yaml

from ..machines.load import describe_machine, machine_from_dict
from ..machines.schema import machine_to_dict
from ..machines.write import machine_yaml
from .pipeline import (LINE_PROMINENCE, SHAFT_ORDERS, Calibration, broadband_excitations, commanded_speed, fixed_path,
                       order_gain)
from .ranges import MARGIN, cover

ORDER_PARAMETERS = {1: "unbalance", 2: "misalignment_force"}  # the machine's source of each shaft order
NYQUIST_MARGIN = 0.98  # randomized mode frequencies stay below this fraction of fs_out / 2


def _sig(v: float, digits: int = 4) -> float:
    return float(f"{v:.{digits}g}")


def fitted_values(c: Calibration) -> tuple[dict, dict]:
    r"""Per fitted machine path, ``(calibrated value, per-recording values)``; and the shaft-order lines
    most recordings show beyond what the machine makes, ``{order: their amplitudes}``.

    A 1X (2X) line weaker than the simulated one lowers the shafts' unbalance (misalignment force)
    by their amplitude ratio, the path's gain at the order included. A stronger one is not made up
    by raising them (hundreds of newtons at 1X would change the bearings' operating point, and with
    it the structure the path was fitted on): the machine keeps them and the manifest adds the rest,
    :math:`\sqrt{A_{meas}^2 - A_{sim}^2}`, as a shaft-order tone."""
    s, base = c.sensor, c.machine
    n = len(c.recordings)
    out = {}
    for k, mode in enumerate(c.joint.modes):
        for field in ("frequency", "damping_ratio", "participation"):
            out[f"sensors.{s}.path.modes.{k}.{field}"] = (getattr(mode, field),
                                                          [getattr(e.modes[k], field) for e in c.each])
    out[f"sensors.{s}.noise_floor"] = (float(np.median([b.floor for b in c.joint.backgrounds])),
                                       [b.floor for b in c.joint.backgrounds])
    for path, nominal in broadband_excitations(base).items():
        level = nominal * np.sqrt(c.joint.scales)
        out[path] = (float(np.median(level)), list(level))
    speeds = [commanded_speed(base, r.speed_hz, r.load_nm) for r in c.recordings]
    out["operating.speed_hz"] = (float(np.median(speeds)), speeds)
    orders = {}
    for j, order in enumerate(SHAFT_ORDERS):
        measured = np.array([t.orders[0, j] for t in c.tones])
        simulated = np.array([t.simulated_orders for t in c.tones])[:, :, j]
        name = ORDER_PARAMETERS.get(order)
        seen = np.array([t.orders[1, j] >= LINE_PROMINENCE for t in c.tones])
        modelled = name is not None and np.all(simulated[:, 1] >= LINE_PROMINENCE)
        excess = measured
        if modelled and seen.any():  # a line lost in the floor only bounds the parameter: left as it is
            made = simulated[:, 0] * order_gain(c, order)
            factor = np.minimum(measured / made, 1.0)[seen]
            for shaft, spec in base.shafts.items():
                nominal = getattr(spec, name)
                if nominal > 0 and factor.min() < 1.0:
                    out[f"shafts.{shaft}.{name}"] = (nominal * float(np.median(factor)), list(nominal * factor))
            excess = np.sqrt(np.maximum(measured**2 - made**2, 0.0))
        present = seen & (excess > 0.5 * measured)  # what the machine leaves out, an additive tone
        if present.sum() * 2 > n:
            orders[order] = list(excess[present])
    return out, orders


def calibrated_machine(c: Calibration, values: dict):
    """The machine with the fitted values (rounded to 4 digits, frequencies and speed to 6): the sensor's
    drawn path and housing modes replaced by the fitted ones (:func:`~datagen.calibrate.pipeline.fixed_path`)."""
    s = c.machine.sensors[c.sensor]
    sensor = dataclasses.replace(s, path=fixed_path(s.path, c.joint.modes))
    tree = machine_to_dict(dataclasses.replace(c.machine, sensors={**c.machine.sensors, c.sensor: sensor}))
    for key, (value, _) in values.items():
        *parents, leaf = key.split(".")
        node = tree
        for part in parents:
            node = node[int(part)] if isinstance(node, list) else node[part]
        node[leaf] = _sig(value, 6 if leaf in ("frequency", "speed_hz") else 4)
    return machine_from_dict(tree)


def machine_sources(c: Calibration, machine_name: str, values: dict, date: str) -> dict:
    """The source of every value: the preset's, ``--set`` for the known facts, the fit for the fitted ones."""
    n, r = len(c.recordings), c.joint.residual_db
    rows = describe_machine(machine_name, {**c.overrides, "operating.fs_out": c.machine.operating.fs_out})
    out = {path: source for path, _, _, source in rows}
    for key, value in c.overrides.items():
        out[key] = f"given: --set {key}={value} (datagen calibrate, {date})"
    out["operating.fs_out"] = f"the recordings' sample rate (datagen calibrate, {date})"
    fit = f"fitted to {n} recording{'s' * (n != 1)}, {date}, residual {r:.2f} dB"
    broadband = "broadband level of the PSD fit: the structure's random excitations scaled together"
    how = {"path": "transfer-path modes fitted to the PSD", "noise_floor": "white floor of the PSD fit",
           "unbalance": "1X line over the simulated 1X", "misalignment_force": "2X line over the simulated 2X"}
    random = broadband_excitations(c.machine)
    for path in values:
        if path.startswith("operating."):
            continue
        kind = "path" if ".path.modes." in path else path.rsplit(".", 1)[-1]
        out[path] = f"{fit} ({broadband if path in random else how[kind]})"
    froms = sorted({rec.speed_from for rec in c.recordings})
    out["operating.speed_hz"] = (f"fitted to {n} recording{'s' * (n != 1)}, {date}: median shaft speed from the "
                                 f"{' and '.join(froms)} (nominal {np.median([r.nominal_hz for r in c.recordings]):g} Hz)")
    for key, drawn in (("path.n_modes", "path"), ("path.housing.n_modes", "housing")):
        out[f"sensors.{c.sensor}.{key}"] = f"{fit} (no drawn {drawn} modes: the fitted modes replace them)"
    out[f"sensors.{c.sensor}.path.housing.force_density"] = f"{fit} (no housing modes to carry it: the fitted floor and modes stand for it)"
    return out


def manifest(c: Calibration, values: dict, orders: dict, machine_path: Path, manifest_path: Path,
             margin: float = MARGIN, samples_per_class: int = 20) -> dict:
    """A manifest of healthy and fault recordings of the calibrated machine, its randomization covering
    the recordings' spread (:func:`~datagen.calibrate.ranges.cover`)."""
    fs = c.machine.operating.fs_out
    s = c.sensor
    randomize = {}
    for path, (_, per) in values.items():
        if path.startswith("operating."):
            continue
        field = path.rsplit(".", 1)[-1]
        lo, hi = cover(per, margin)
        if field == "frequency":
            hi = min(hi, NYQUIST_MARGIN * fs / 2)
        if field == "damping_ratio":
            hi = min(hi, 0.5)
        randomize[path] = {"uniform" if field == "frequency" else "log_uniform": [lo, hi]}
    speeds = cover(values["operating.speed_hz"][1], margin)
    lo_load, hi_load = cover([r.load_nm for r in c.recordings], margin, positive=False)
    noise = {"coloured": {"level": {"log_uniform": list(cover([b.level for b in c.joint.backgrounds], margin))},
                          "exponent": {"uniform": _clipped(cover([b.exponent for b in c.joint.backgrounds], margin,
                                                                 positive=False), 0.0, 4.0)}}}
    line = line_noise(c, margin)
    if line:
        noise["line"] = line
    if orders:
        amplitudes = [a for per in orders.values() for a in per]
        noise["shaft_orders"] = {"orders": sorted(orders),
                                 "amplitude": {"log_uniform": list(cover(amplitudes, margin))}}
    shortest = min(len(r.x) / r.fs for r in c.recordings)
    return {
        "schema_version": 1,
        "name": manifest_path.stem,
        "description": f"{c.machine.name} calibrated to {len(c.recordings)} measured recording(s): healthy and "
                       "fault classes, every fitted value randomized over the recordings' spread",
        "seed": 0,
        "output": f"datasets/{manifest_path.stem}",
        "machine": {"preset": os.path.relpath(machine_path.resolve(), manifest_path.resolve().parent)},
        "fidelity": "lpm",
        "signal": {"duration_s": _sig(min(1.0, shortest), 3), "fs_out": fs, "sensors": [s]},
        "samples_per_class": samples_per_class,
        "classes": fault_classes(c.machine, s),
        "operating_conditions": {"speed_hz": {"uniform": list(speeds)},
                                 "load_nm": {"uniform": _clipped((lo_load, hi_load), 0.0, None)}},
        "noise": noise,
        "randomize": randomize,
        "min_fault_visibility": 0.01,
        "splits": {"fractions": {"train": 0.8, "validation": 0.2}},
    }


def fault_classes(machine, sensor: str) -> list[dict]:
    """Healthy, and the faults the machine can show at the sensor: the three bearing faults of the
    bearing under it (spalls of 5-25 % of its ball diameter), a tooth crack if it has gears."""
    out = [{"name": "healthy", "type": "healthy"}]
    bearing = machine.sensors[sensor].node.split(".")[0]
    if bearing in machine.bearings:
        d = machine.bearings[bearing].ball_diameter * 1e3
        size = {"uniform": [_sig(0.05 * d, 3), _sig(0.25 * d, 3)]}
        out += [{"name": name, "type": f"bearing_{name}", "bearing": bearing, "size_mm": size}
                for name in ("inner_race", "outer_race", "ball")]
    if machine.meshes:
        out.append({"name": "tooth_crack", "type": "gear_crack", "severity": {"uniform": [0.2, 0.8]}})
    return out


def line_noise(c: Calibration, margin: float = MARGIN) -> dict | None:
    """``noise.line``: the harmonics present in any recording, and the fundamental's amplitude ``A`` of
    the builder's model (harmonic ``k`` of peak ``A / k``): the fundamental's line where it stands
    out, else the median of ``k A_k`` over the harmonics present (the motor's own pull at twice the
    line frequency, which the machine models, also shows there)."""
    if c.line_frequency is None:
        return None
    amplitudes, top = [], 1
    for t in c.tones:
        amp, prom = t.line
        present = np.flatnonzero(prom >= LINE_PROMINENCE)
        if present.size:
            top = max(top, int(present.max()) + 1)
            amplitudes.append(float(amp[0] if present[0] == 0 else np.median(amp[present] * (present + 1))))
    if not amplitudes:
        return None
    return {"frequency_hz": c.line_frequency, "harmonics": top, "amplitude": {"log_uniform": list(cover(amplitudes, margin))}}


def _clipped(bounds, lo, hi) -> list[float]:
    a, b = bounds
    a = max(a, lo)
    b = b if hi is None else min(b, hi)
    return [a, max(b, a + 1e-6)]


def header(c: Calibration, measured: str, date: str) -> str:
    n = len(c.recordings)
    return (f"{c.machine.name} calibrated by `datagen calibrate` ({date}) to {n} recording(s) of {measured}:\n"
            f"{len(c.joint.modes)} transfer-path mode(s) fitted to the PSDs in {c.band[0]:g}-{c.band[1]:g} Hz, "
            f"residual {c.joint.residual_db:.2f} dB rms;\n"
            "every fitted value says so in its source; the others are the starting machine's.")


def write_outputs(c: Calibration, machine_name: str, measured: str, out: Path, manifest_out: Path | None,
                  date: str, margin: float = MARGIN):
    """Write the calibrated machine to ``out`` and, if given, the manifest to ``manifest_out``; returns
    the calibrated machine."""
    values, orders = fitted_values(c)
    machine = calibrated_machine(c, values)
    text = machine_yaml(machine, machine_sources(c, machine_name, values, date), header(c, measured, date))
    out.write_text(text, encoding="utf-8")
    if manifest_out is not None:
        data = manifest(c, values, orders, out, manifest_out, margin)
        comment = "".join(f"# {line}\n" for line in header(c, measured, date).splitlines())
        manifest_out.write_text(comment + f"#   datagen build {manifest_out.name}\n"
                                + yaml.safe_dump(data, sort_keys=False, width=110), encoding="utf-8")
    return machine
