"""The parser: manifest data (parsed YAML) to the frozen :class:`~.model.Manifest`, section by section
(top level, machine and its overrides, signal and sensors, operating conditions, noise, classes and
their faults, randomized machine parameters, splits, progression). It reads each value with
:class:`~.values.Reader`, resolves every fault field the manifest leaves out to the simulator's
default, runs the checks of :mod:`.checks` where their inputs are known, and raises one
:class:`~.errors.ManifestError` listing every ``"<field path>: <reason>"`` problem found."""
from __future__ import annotations

import copy
import difflib
import fnmatch
import math
from pathlib import Path

from ...inputs import did_you_mean, unknown_key
from ...machines.load import MachineError, describe_machine, load_machine
from ...sim.scenario import BEARING_FAULTS, EXTENTS, FAULT_TYPES, FIDELITIES, VIRTUAL_SENSORS
from ...units import dimension_of
from ..sampling import Distribution, Fixed, Scaled, Uniform, apportion
from ..spec import SPLIT_ALIASES, SPLITS, split_name
from .checks import class_fault_problems, frequency_problems, nyquist_problems, plan_problems, randomized_problems
from .errors import ManifestError, machine_lines
from .fields import (ACCEL, DEG, FAULT_KEYS, FLOAT, HELD_OUT_FIELDS, HZ, INT, NEWTON, NM, SECONDS, FieldType,
                     applicable_fields)
from .model import (ClassSpec, Conditions, FaultSpec, HeldOut, Manifest, NoiseConfig, Progression, Randomized,
                    Splits)
from .values import INVALID, Reader, num, type_name

SCHEMA_VERSION = 1
TOP_KEYS = ("schema_version", "name", "description", "version", "seed", "output", "machine", "fidelity",
            "virtual_sensor", "signal",
            "samples_per_class", "total", "classes", "operating_conditions", "noise", "randomize", "splits",
            "indicators", "progression", "min_fault_visibility")
CLASS_KEYS = ("name", "type", "faults", "count", "weight", "description")
NOISE_KEYS = ("gain", "coloured", "interference", "line", "shaft_orders")
RELATIVE_NOISE = ("noise relative to each recording's power grows with the fault and is a class cue; give an "
                  "absolute background (noise.coloured.level in m/s^2, and the machine's sensors noise_floor) "
                  "— SNR is now a derived column")


class Parser(Reader):
    """One parse of manifest ``data``; relative machine paths resolve from ``base_dir``."""

    def __init__(self, data: dict, source: str, base_dir: Path):
        super().__init__()
        self.data, self.source, self.base_dir = data, source, base_dir
        self.machine = None
        self.leaves: dict[str, tuple] = {}  # machine path -> (SI value, SI unit)
        self.machine_path, self.extra = None, {}
        self.fidelity, self.virtual_sensor = "lpm", "recovery"

    def parse(self) -> Manifest:
        d = self.data
        self.mapping(d, "", TOP_KEYS, required=("schema_version", "name", "seed", "machine", "signal", "classes"))
        version = d.get("schema_version")
        if "schema_version" in d:
            if isinstance(version, bool) or not isinstance(version, int):
                self.problem("schema_version",
                             f"expected the integer {SCHEMA_VERSION}, got {type_name(version)} {version!r}")
            elif version > SCHEMA_VERSION:
                self.problem("schema_version", f"{version} is newer than this datagen reads ({SCHEMA_VERSION}); "
                                               "upgrade datagen")
            elif version != SCHEMA_VERSION:
                self.problem("schema_version", f"must be {SCHEMA_VERSION}, got {version}")
        name = self.string(d.get("name"), "name", r"[A-Za-z0-9_.\-]+", "a name") if "name" in d else INVALID
        description = d.get("description", "")
        if not isinstance(description, str):
            self.problem("description", f"expected a string, got {type_name(description)}")
        version_text = d.get("version", "1")
        if isinstance(version_text, bool) or not isinstance(version_text, (str, int, float)):
            self.problem("version", f"expected a version string, got {type_name(version_text)}")
        seed = self.integer(d.get("seed"), "seed", 0, 2**32 - 1) if "seed" in d else INVALID
        output = d.get("output", f"datasets/{name if isinstance(name, str) else 'dataset'}")
        if not isinstance(output, str) or not output.strip():
            self.problem("output", f"expected a path or URL, got {type_name(output)} {output!r}")
        fidelity = d.get("fidelity", "lpm")
        if fidelity not in FIDELITIES:
            self.problem("fidelity", f"unknown fidelity {fidelity!r}; available: {', '.join(FIDELITIES)}")
        virtual_sensor = d.get("virtual_sensor", "recovery")
        self.fidelity, self.virtual_sensor = fidelity, virtual_sensor
        if virtual_sensor not in VIRTUAL_SENSORS:
            self.problem("virtual_sensor", f"unknown virtual sensor {virtual_sensor!r}; available: "
                                           f"{', '.join(VIRTUAL_SENSORS)}")
        elif "virtual_sensor" in d and fidelity != "cms":
            self.problem("virtual_sensor", "applies to fidelity cms only")

        signal = self.mapping(d.get("signal"), "signal", ("duration_s", "fs_out", "sensors", "tacho"),
                              required=("duration_s",)) if "signal" in d else None
        preset, machine_path, overrides = self.parse_machine(d.get("machine"), signal) if "machine" in d else (
            None, None, {})
        if fidelity == "cms" and self.machine is not None and self.machine.cms is None:
            self.problem("fidelity", f"machine {preset} has no cms section (finite-element casing and shafts); "
                                     "use lpm or a preset with one (unsw_spur_gearbox)")
        duration = fs_out = INVALID
        sensors, tacho = (), True
        if signal is not None:
            if "duration_s" in signal:
                duration = self.value(signal["duration_s"], "signal.duration_s", SECONDS)
                if duration is not INVALID and not duration > 0:
                    self.problem("signal.duration_s", f"must be > 0 s, got {num(duration)}")
                    duration = INVALID
            if self.machine is not None:
                fs_out = self.machine.operating.fs_out
                sensors, tacho = self.parse_sensors(signal)
                if duration is not INVALID and fs_out * duration < 1:
                    self.problem("signal.duration_s", f"{duration:g} s is shorter than one sample at {fs_out:g} Hz")

        conditions = self.parse_conditions(d.get("operating_conditions", {}))
        noise = self.parse_noise(d.get("noise", {}), fs_out,
                                 conditions.top_speed_hz if conditions is not None else INVALID)
        min_visibility = self.parse_min_visibility(d)
        indicators = d.get("indicators", False)
        if not isinstance(indicators, bool):
            self.problem("indicators", f"expected true or false, got {type_name(indicators)} {indicators!r}")
        elif indicators and tacho is False:
            self.problem("indicators", "the indicators need the tacho (signal.tacho is false)")
        progression = self.parse_progression(d)
        classes = self.parse_classes(d.get("classes"), d if progression is None else
                                     {"samples_per_class": progression.runs}, sensors)
        randomize = self.parse_randomize(d.get("randomize", {}), overrides)
        splits = self.parse_splits(d.get("splits", {}), classes)
        if conditions is not None and fs_out is not INVALID and self.machine is not None:
            self.record(frequency_problems(self.machine, conditions, fs_out))

        if self.problems:
            raise ManifestError(self.problems, self.source)
        manifest = Manifest(
            schema_version=version, name=name, description=description.strip(), version=str(version_text),
            seed=seed, output=output, machine_preset=preset, machine=machine_path, machine_overrides=overrides,
            fidelity=fidelity, virtual_sensor=virtual_sensor, duration_s=duration, fs_out=float(fs_out), sensors=sensors, tacho=tacho,
            classes=tuple(classes), conditions=conditions, noise=noise, randomize=tuple(randomize), splits=splits,
            source=self.source, nominal_machine=self.machine, raw=copy.deepcopy(self.data),
            indicators=indicators is True, progression=progression, min_fault_visibility=min_visibility)
        self.record(plan_problems(manifest))
        if self.problems:
            raise ManifestError(self.problems, self.source)
        return manifest

    def parse_progression(self, d: dict) -> Progression | None:
        if d.get("progression") is None:
            return None
        here = "progression"
        node = self.mapping(d["progression"], here, ("runs",), required=("runs",))
        if node is None or "runs" not in node:
            return None
        runs = self.integer(node["runs"], f"{here}.runs", 1)
        for key in ("samples_per_class", "total"):
            if key in d:
                self.problem(key, "with progression, every class has one recording per run; give progression.runs")
        for j, c in enumerate(d.get("classes") or []):
            if isinstance(c, dict) and ("count" in c or "weight" in c):
                self.problem(f"classes[{j}].{'count' if 'count' in c else 'weight'}",
                             "with progression, every class has one recording per run")
        if isinstance(d.get("splits"), dict) and "held_out" in d["splits"]:
            self.problem("splits.held_out", "a progression assigns whole runs to the splits; held_out would "
                                            "cut runs apart")
        return None if runs is INVALID else Progression(runs)

    # machine ------------------------------------------------------------------------------

    def parse_machine(self, node, signal):
        m = self.mapping(node, "machine", ("preset", "overrides"), required=("preset",))
        if m is None or "preset" not in m:
            return None, None, {}
        preset = self.string(m["preset"], "machine.preset", what="a preset name or a .yaml path")
        if preset is INVALID:
            return None, None, {}
        machine_path = preset
        if preset.endswith((".yaml", ".yml")) or "/" in preset or "\\" in preset:
            p = Path(preset).expanduser()
            machine_path = str((p if p.is_absolute() else self.base_dir / p).resolve())
        raw = m.get("overrides", {}) or {}
        base_paths = []
        if isinstance(raw, dict) and any(isinstance(k, str) and "*" in k for k in raw):
            try:
                base_paths = [row[0] for row in describe_machine(machine_path)]
            except MachineError as e:
                for line in machine_lines(e):
                    self.problem("machine.preset", line)
                return None, None, {}
        overrides = {}
        if not isinstance(raw, dict):
            self.problem("machine.overrides", f"expected a mapping of dotted paths to values, got {type_name(raw)}")
            raw = {}
        where = {}
        for key, v in raw.items():
            here = f"machine.overrides.{key}"
            if not isinstance(key, str):
                self.problem(here, "a path must be a string")
                continue
            if key == "operating.fs_out":
                self.problem(here, "set the output rate with signal.fs_out")
                continue
            paths = [p for p in base_paths if _match(key, p)] if "*" in key else [key]
            if not paths:
                self.problem(here, f"matches no parameter of {preset}" + _close_paths(key, base_paths))
            for p in paths:
                overrides[p] = v
                where[p] = here
        signal = signal or {}
        fs_given = "fs_out" in signal
        extra = {}
        if fs_given:
            fs = self.value(signal["fs_out"], "signal.fs_out", HZ)
            if fs is not INVALID and not fs > 0:
                self.problem("signal.fs_out", f"must be > 0 Hz, got {num(fs)}")
                fs = INVALID
            if fs is INVALID:
                return preset, machine_path, {}
            extra["operating.fs_out"] = fs
        tacho = signal.get("tacho", True)
        if isinstance(tacho, str):
            extra["tacho_shaft"] = tacho
        self.machine_path, self.extra = machine_path, extra
        try:
            self.machine = load_machine(machine_path, {**overrides, **extra})
            rows = describe_machine(machine_path, {**overrides, **extra})
        except MachineError as e:
            for line in machine_lines(e):
                self.problem(*self.locate(line, where, fs_given))
            try:  # go on with the bare preset, so that the other sections are still checked
                self.machine = load_machine(machine_path)
                rows = describe_machine(machine_path)
            except MachineError:
                return preset, machine_path, {}
            self.leaves = {p: (v, unit) for p, v, unit, _ in rows}
            return preset, machine_path, {}
        self.leaves = {p: (v, unit) for p, v, unit, _ in rows}
        resolved = {p: self.leaves[p][0] if p in self.leaves else v for p, v in overrides.items()}
        return preset, machine_path, resolved

    def locate(self, line: str, where: dict, fs_given: bool) -> tuple[str, str]:
        """The manifest field a machine problem belongs to."""
        path, _, reason = line.partition(": ")
        if line.startswith(("unknown machine preset", "cannot read machine file")) or ": invalid YAML" in line:
            return "machine.preset", line
        if path == "operating.fs_out":
            return "signal.fs_out", reason
        if path == "tacho_shaft":
            return "signal.tacho", reason
        for p, here in where.items():
            if path == p or path.startswith(p + ".") or p.startswith(path + ".") and f"'{p}'" in line:
                return here, reason
        for p, here in where.items():
            if p in line:
                return here, line
        return "machine", line

    def parse_sensors(self, signal: dict):
        names = list(self.machine.sensors)
        sensors = tuple(names)
        if "sensors" in signal:
            raw = signal["sensors"]
            if isinstance(raw, str):
                raw = [raw]
            if not isinstance(raw, list) or not raw:
                self.problem("signal.sensors", f"expected a non-empty list of sensor names ({', '.join(names)})")
            else:
                good = []
                for j, s in enumerate(raw):
                    if s not in names:
                        self.problem(f"signal.sensors[{j}]", f"{s!r} is not a sensor of {self.machine.name}; "
                                                             f"{did_you_mean(s, names)}(sensors: {', '.join(names)})")
                    elif s in good:
                        self.problem(f"signal.sensors[{j}]", f"{s!r} is listed twice")
                    else:
                        good.append(s)
                sensors = tuple(good)
        tacho = signal.get("tacho", True)
        if not isinstance(tacho, (bool, str)):
            self.problem("signal.tacho", f"expected true, false or a shaft name, got {type_name(tacho)}")
        return sensors, tacho

    # operating conditions ---------------------------------------------------------------------

    def parse_conditions(self, node):
        path = "operating_conditions"
        keys = ("speed_hz", "load_nm", "radial_load_n", "speed_profile", "load_fluctuation")
        oc = self.mapping(node if node is not None else {}, path, keys)
        if oc is None:
            return None
        op = self.machine.operating if self.machine is not None else None
        speed = self.distribution(oc["speed_hz"], f"{path}.speed_hz", HZ) if "speed_hz" in oc else (
            Fixed(op.speed_hz) if op else INVALID)
        load = self.distribution(oc["load_nm"], f"{path}.load_nm", NM) if "load_nm" in oc else (
            Fixed(op.load_nm) if op else INVALID)
        radial = (self.distribution(oc["radial_load_n"], f"{path}.radial_load_n", NEWTON)
                  if "radial_load_n" in oc else None)
        self.check_range(f"{path}.speed_hz", speed, "Hz", gt=0)
        self.check_range(f"{path}.load_nm", load, "N*m", ge=0, what="a negative load would drive the machine")
        self.check_range(f"{path}.radial_load_n", radial, "N", ge=0)
        out = dict(speed_hz=speed, load_nm=load, radial_load_n=radial)
        sp = oc.get("speed_profile")
        if sp is not None:
            here = f"{path}.speed_profile"
            sp = self.mapping(sp, here, ("kind", "end_speed_hz", "amplitude", "frequency_hz"), required=("kind",))
            if sp is not None and "kind" in sp:
                kind = sp["kind"]
                need = {"constant": (), "ramp": ("end_speed_hz",), "fluctuating": ("amplitude", "frequency_hz")}
                if kind not in need:
                    self.problem(f"{here}.kind", f"unknown profile {kind!r}; valid: constant, ramp, fluctuating")
                else:
                    out["speed_kind"] = kind
                    for k in ("end_speed_hz", "amplitude", "frequency_hz"):
                        if k in sp and k not in need[kind]:
                            self.problem(f"{here}.{k}", f"does not apply to a {kind} profile")
                        elif k not in sp and k in need[kind]:
                            self.problem(f"{here}.{k}", f"missing: a {kind} profile needs {', '.join(need[kind])}")
                    if "end_speed_hz" in sp and kind == "ramp":
                        d = self.distribution(sp["end_speed_hz"], f"{here}.end_speed_hz", HZ)
                        self.check_range(f"{here}.end_speed_hz", d, "Hz", gt=0)
                        out["end_speed_hz"] = d
                    if kind == "fluctuating":
                        if "amplitude" in sp:
                            d = self.distribution(sp["amplitude"], f"{here}.amplitude", FLOAT)
                            self.check_range(f"{here}.amplitude", d, ge=0, lt=1, what="a fraction of the speed")
                            out["speed_amplitude"] = d
                        if "frequency_hz" in sp:
                            d = self.distribution(sp["frequency_hz"], f"{here}.frequency_hz", HZ)
                            self.check_range(f"{here}.frequency_hz", d, "Hz", gt=0)
                            out["speed_frequency_hz"] = d
        lf = oc.get("load_fluctuation")
        if lf is not None:
            here = f"{path}.load_fluctuation"
            lf = self.mapping(lf, here, ("amplitude", "frequency_hz"), required=("amplitude", "frequency_hz"))
            if lf is not None and "amplitude" in lf and "frequency_hz" in lf:
                a = self.distribution(lf["amplitude"], f"{here}.amplitude", FLOAT)
                f = self.distribution(lf["frequency_hz"], f"{here}.frequency_hz", HZ)
                self.check_range(f"{here}.amplitude", a, ge=0, le=1, what="a fraction of the load")
                self.check_range(f"{here}.frequency_hz", f, "Hz", gt=0)
                out.update(load_kind="fluctuating", load_amplitude=a, load_frequency_hz=f)
        if any(v is INVALID for v in out.values()):
            return None
        return Conditions(**out)

    # noise ------------------------------------------------------------------------------------

    def parse_noise(self, node, fs_out, top_speed):
        """``top_speed``: the highest input shaft speed (Hz), or INVALID."""
        path = "noise"
        node = node if node is not None else {}
        if isinstance(node, dict) and "snr_db" in node:
            self.problem(f"{path}.snr_db", RELATIVE_NOISE)
            node = {k: v for k, v in node.items() if k != "snr_db"}
        n = self.mapping(node, path, NOISE_KEYS)
        if n is None:
            return None
        out = {}
        if "gain" in n:
            out["gain"] = self.distribution(n["gain"], f"{path}.gain", FLOAT)
            self.check_range(f"{path}.gain", out["gain"], gt=0)
        if "coloured" in n:
            here = f"{path}.coloured"
            c = self.mapping(n["coloured"], here, ("level", "exponent"), required=("level",))
            if c is not None and "level" in c:
                out["coloured_level"] = self.distribution(c["level"], f"{here}.level", ACCEL)
                self.check_range(f"{here}.level", out["coloured_level"], "m/s^2", ge=0)
                out["coloured_exponent"] = self.distribution(c.get("exponent", 1.0), f"{here}.exponent", FLOAT)
                self.check_range(f"{here}.exponent", out["coloured_exponent"], ge=0, le=4,
                                 what="PSD ~ 1/f^exponent")
        if "interference" in n:
            here = f"{path}.interference"
            it = self.mapping(n["interference"], here, ("count", "frequency_hz", "amplitude"),
                              required=("frequency_hz", "amplitude"))
            if it is not None and "frequency_hz" in it and "amplitude" in it:
                count = self.distribution(it.get("count", 1), f"{here}.count", INT)
                self.check_range(f"{here}.count", count, ge=0, le=100)
                freq = self.distribution(it["frequency_hz"], f"{here}.frequency_hz", HZ, allow_grid=False)
                amp = self.distribution(it["amplitude"], f"{here}.amplitude", ACCEL, allow_grid=False)
                self.check_range(f"{here}.frequency_hz", freq, "Hz", gt=0)
                self.check_range(f"{here}.amplitude", amp, "m/s^2", ge=0)
                if freq is not INVALID and fs_out is not INVALID:
                    self.record(nyquist_problems(f"{here}.frequency_hz", freq.support()[1], fs_out))
                out.update(interference_count=count, interference_frequency_hz=freq, interference_amplitude=amp)
        if "line" in n:
            here = f"{path}.line"
            ln = self.mapping(n["line"], here, ("frequency_hz", "harmonics", "amplitude"),
                              required=("frequency_hz", "amplitude"))
            if ln is not None and "frequency_hz" in ln and "amplitude" in ln:
                freq = self.distribution(ln["frequency_hz"], f"{here}.frequency_hz", HZ)
                harmonics = self.integer(ln.get("harmonics", 1), f"{here}.harmonics", 1, 100)
                amp = self.distribution(ln["amplitude"], f"{here}.amplitude", ACCEL)
                self.check_range(f"{here}.frequency_hz", freq, "Hz", gt=0)
                self.check_range(f"{here}.amplitude", amp, "m/s^2", ge=0)
                if freq is not INVALID and harmonics is not INVALID and fs_out is not INVALID:
                    self.record(nyquist_problems(f"{here}.harmonics", harmonics * freq.support()[1], fs_out,
                                                 f"(harmonic {harmonics} of frequency_hz) "))
                out.update(line_frequency_hz=freq, line_harmonics=harmonics, line_amplitude=amp)
        if "shaft_orders" in n:
            here = f"{path}.shaft_orders"
            so = self.mapping(n["shaft_orders"], here, ("orders", "amplitude"), required=("orders", "amplitude"))
            if so is not None and "orders" in so and "amplitude" in so:
                orders = self.orders(so["orders"], f"{here}.orders")
                amp = self.distribution(so["amplitude"], f"{here}.amplitude", ACCEL, allow_grid=False)
                self.check_range(f"{here}.amplitude", amp, "m/s^2", ge=0)
                if orders is not INVALID and top_speed is not INVALID and fs_out is not INVALID:
                    self.record(nyquist_problems(f"{here}.orders", max(orders) * top_speed, fs_out,
                                                 f"(order {max(orders):g} at speed up to {top_speed:g} Hz) "))
                out.update(shaft_orders=orders, shaft_order_amplitude=amp)
        if any(v is INVALID for v in out.values()):
            return None
        return NoiseConfig(**out)


    def orders(self, node, path: str):
        """A non-empty list of distinct positive shaft orders, as a tuple of floats."""
        values = self.values(node, path, FLOAT, "orders")
        if values is INVALID:
            return INVALID
        bad = [j for j, v in enumerate(values) if not v > 0]
        for j in bad:
            self.problem(f"{path}[{j}]", f"must be > 0, got {num(values[j])}")
        if len(set(values)) != len(values):
            self.problem(path, f"orders repeat: {', '.join(f'{v:g}' for v in values)}")
            return INVALID
        return INVALID if bad else tuple(values)

    def parse_min_visibility(self, d: dict) -> float | None:
        if d.get("min_fault_visibility") is None:
            return None
        v = self.value(d["min_fault_visibility"], "min_fault_visibility", FLOAT)
        if v is not INVALID and not v >= 0:
            self.problem("min_fault_visibility", f"must be >= 0, got {num(v)}")
            return None
        return None if v is INVALID else v

    # classes ----------------------------------------------------------------------------------

    def parse_classes(self, node, top: dict, sensors) -> list[ClassSpec]:
        if node is None:
            return []
        if not isinstance(node, list) or not node:
            self.problem("classes", f"expected a non-empty list of classes, got {type_name(node)}")
            return []
        per_class = top.get("samples_per_class")
        total = top.get("total")
        if per_class is not None:
            per_class = self.integer(per_class, "samples_per_class", 1)
        if total is not None:
            total = self.integer(total, "total", 1)
        if top.get("samples_per_class") is not None and top.get("total") is not None:
            self.problem("total", "give samples_per_class or total, not both")
        out, names = [], {}
        for j, raw in enumerate(node):
            path = f"classes[{j}]"
            if not isinstance(raw, dict):
                self.problem(path, f"expected a mapping with a name and a type, got {type_name(raw)}")
                continue
            has_list = "faults" in raw
            keys = CLASS_KEYS if has_list else CLASS_KEYS + FAULT_KEYS[1:]
            for k in raw:
                if not isinstance(k, str) or k not in keys:
                    if has_list and k in FAULT_KEYS:
                        self.problem(f"{path}.{k}", "with a faults list, give the fault fields in each fault")
                    else:
                        self.problem(f"{path}.{k}", unknown_key(k, keys))
            name = self.string(raw.get("name"), f"{path}.name", r"[A-Za-z0-9_.\-]+", "a class name") if (
                "name" in raw) else INVALID
            if "name" not in raw:
                self.problem(f"{path}.name", "missing (required)")
            elif name is not INVALID:
                if name in names:
                    self.problem(f"{path}.name", f"{name!r} is already the name of classes[{names[name]}]")
                names.setdefault(name, j)
            faults = []
            if has_list:
                if "type" in raw:
                    self.problem(f"{path}.type", "give the type in each fault of the faults list")
                fl = raw["faults"]
                if not isinstance(fl, list):
                    self.problem(f"{path}.faults", f"expected a list of faults, got {type_name(fl)}")
                else:
                    for i, f in enumerate(fl):
                        if not isinstance(f, dict):
                            self.problem(f"{path}.faults[{i}]", f"expected a mapping with a fault type, got {type_name(f)}")
                            continue
                        for k in f:
                            if k not in FAULT_KEYS:
                                self.problem(f"{path}.faults[{i}].{k}", unknown_key(k, FAULT_KEYS))
                        if f.get("type") == "healthy":
                            self.problem(f"{path}.faults[{i}].type", "healthy is not a fault; give an empty "
                                                                      "faults list or type: healthy on the class")
                            continue
                        faults.append(self.parse_fault({k: v for k, v in f.items() if k in FAULT_KEYS},
                                                       f"{path}.faults[{i}]", sensors))
            elif "type" not in raw:
                self.problem(f"{path}.type", f"missing: give a fault type ({', '.join(FAULT_TYPES)}) or a faults list")
            elif raw["type"] != "healthy":
                faults.append(self.parse_fault({k: v for k, v in raw.items() if k in FAULT_KEYS}, path, sensors))
            else:
                for k in raw:
                    if k in FAULT_KEYS[1:]:
                        self.problem(f"{path}.{k}", "a healthy class has no fault fields")
            count = raw.get("count")
            weight = raw.get("weight")
            if count is not None:
                count = self.integer(count, f"{path}.count", 1)
                if total is not None:
                    self.problem(f"{path}.count", "with total, give class weights, not counts")
            elif total is None:
                if per_class is None:
                    self.problem(f"{path}.count", "missing: give a count per class, samples_per_class, or total")
                count = per_class
            if weight is not None:
                weight = self.value(weight, f"{path}.weight", FLOAT)
                if total is None:
                    self.problem(f"{path}.weight", "a weight shares out total; give total (or use count)")
                elif weight is not INVALID and not weight > 0:
                    self.problem(f"{path}.weight", f"must be > 0, got {num(weight)}")
            description = raw.get("description", "")
            out.append((name, count, weight, faults, description, path))
        if isinstance(total, int) and total is not INVALID and out:
            weights = [w if isinstance(w, float) and w > 0 else 1.0 for _, _, w, *_ in out]
            counts = apportion(total, weights)
            for (name, _, w, *rest), n in zip(out, counts):
                if n < 1:
                    self.problem(f"{rest[-1]}.weight", f"class {name!r} gets no recording out of total {total}; "
                                                      "raise total or its weight")
            out = [(name, n, w, *rest) for (name, _, w, *rest), n in zip(out, counts)]
        classes = []
        for label, (name, count, weight, faults, description, _) in enumerate(out):
            if INVALID in (name, count, weight) or any(f is None for f in faults) or count is None:
                continue
            classes.append(ClassSpec(name, label, count, tuple(faults), weight, str(description)))
        return classes

    def parse_fault(self, raw: dict, path: str, sensors) -> FaultSpec | None:
        ftype = raw.get("type")
        if ftype is None:
            self.problem(f"{path}.type", f"missing: one of {', '.join(FAULT_TYPES[1:])}")
            return None
        if ftype not in FAULT_TYPES:
            self.problem(f"{path}.type", f"unknown fault type {ftype!r}; {did_you_mean(ftype, FAULT_TYPES)}"
                                         f"(valid: {', '.join(FAULT_TYPES)})")
            return None
        extent = raw.get("extent", "localized")
        if extent not in EXTENTS:
            self.problem(f"{path}.extent", f"must be localized or extended, got {extent!r}")
            return None
        if extent == "extended" and ftype not in ("bearing_outer_race", "bearing_inner_race"):
            self.problem(f"{path}.extent", f"an extended fault must be on the outer or inner race, not {ftype}")
            return None
        allowed = applicable_fields(ftype, extent)
        ok = True
        for k in raw:
            if k in ("type", "extent"):
                continue
            if k not in allowed:
                ok = False
                if k == "severity" and ftype == "gear_missing_tooth":
                    why = "a missing tooth has severity 1"
                elif k in ("size_mm",) and extent == "extended":
                    why = "an extended fault's length is arc_deg"
                elif k in ("arc_deg", "roughness_um") and ftype != "bearing_ball":
                    why = "it applies to extended faults (extent: extended)"
                elif k == "angle_deg" and ftype == "bearing_ball":
                    why = "a ball defect's position is random"
                else:
                    why = f"fields of a {ftype} fault: {', '.join(allowed)}"
                kind = f"{extent} {ftype}" if ftype in ("bearing_outer_race", "bearing_inner_race") else ftype
                self.problem(f"{path}.{k}", f"does not apply to a{'n' * (kind[0] == 'e')} {kind} fault ({why})")
        if ftype == "gear_crack" and "crack_depth_mm" in raw and "severity" in raw:
            self.problem(f"{path}.severity", "give severity (stiffness loss) or crack_depth_mm (potential-energy "
                                             "crack), not both")
            ok = False
        if "crack_angle_deg" in raw and "crack_depth_mm" not in raw:
            self.problem(f"{path}.crack_angle_deg", "applies only with crack_depth_mm")
            ok = False
        fields = {}
        for k in allowed:
            if k in raw:
                attr, ft = FaultSpec.attribute(k)
                d = self.distribution(raw[k], f"{path}.{k}", ft)
                if d is INVALID:
                    ok = False
                else:
                    fields[k] = d
        if self.machine is None:
            return None
        base = self.default_fault(ftype, extent, path, sensors, fields)
        if base is None:
            return None
        for k in allowed:  # defaults for the fields not given, so that every value is resolved
            if k not in fields and k not in ("crack_depth_mm", "crack_angle_deg"):
                attr, ft = FaultSpec.attribute(k)
                v = getattr(base, attr)
                if v is not None:  # optional fields (width, a ball defect's latitude) stay None: the physics decides
                    fields[k] = Fixed(v if ft.kind != "float" else float(f"{v / ft.factor:.12g}"))
        if "crack_depth_mm" in fields and "crack_angle_deg" not in fields:
            fields["crack_angle_deg"] = Fixed(float(f"{base.crack_angle / DEG:.12g}"))
        spec = FaultSpec(ftype, extent, {k: fields[k] for k in allowed if k in fields}, base)
        problems = class_fault_problems(spec, path, self.machine)
        self.record(problems)
        return spec if not problems and ok else None

    def default_fault(self, ftype, extent, path, sensors, fields):
        from ...sim.simulate import default_scenario

        overrides = {}
        if ftype in BEARING_FAULTS:
            overrides["extent"] = extent
            primary = self.machine.sensors[sensors[0]].node.split(".")[0] if sensors else ""
            if primary in self.machine.bearings:
                overrides["bearing"] = primary
            names = fields["bearing"].outcomes() if "bearing" in fields else ()
            bad = [n for n in names if n not in self.machine.bearings]
            if bad:
                self.problem(f"{path}.bearing", f"{bad[0]!r} is not a bearing of {self.machine.name} "
                                                f"(bearings: {', '.join(self.machine.bearings)})")
                return None
        else:
            names = fields["gear"].outcomes() if "gear" in fields else ()
            bad = [n for n in names if n not in self.machine.gears]
            if bad or (not self.machine.gears):
                self.problem(f"{path}.gear" if bad else f"{path}.type",
                             f"{bad[0]!r} is not a gear of {self.machine.name} "
                             f"(gears: {', '.join(self.machine.gears) or 'none'})" if bad else
                             f"{self.machine.name} has no gears for a {ftype} fault")
                return None
        try:
            return default_scenario(self.machine, ftype, overrides).faults[0]
        except ValueError as e:
            self.problem(f"{path}.type", str(e))
            return None

    # randomize --------------------------------------------------------------------------------

    def parse_randomize(self, node, overrides) -> list[Randomized]:
        if node is None:
            return []
        if not isinstance(node, dict):
            self.problem("randomize", f"expected a mapping of machine paths to distributions, got {type_name(node)}")
            return []
        if self.machine is None:
            return []
        numeric = [p for p, (v, unit) in self.leaves.items() if unit and not isinstance(v, (bool, str))]
        out, owner = [], {}
        for pattern, spec in node.items():
            here = f"randomize.{pattern}"
            if not isinstance(pattern, str):
                self.problem(here, "a path must be a string")
                continue
            head, tail = pattern.split(".")[0], pattern.split(".")[-1]
            if head == "operating" and tail in ("speed_hz", "load_nm", "radial_load_n"):
                self.problem(here, f"speed and load are operating conditions: use operating_conditions.{tail}")
                continue
            if head == "operating" and tail == "fs_out":
                self.problem(here, "the output rate is fixed per dataset: set signal.fs_out")
                continue
            paths = [p for p in numeric if _match(pattern, p)]
            if not paths:
                if any(_match(pattern, p) for p in self.leaves):
                    self.problem(here, "matches no numeric parameter (names and flags cannot be randomized)")
                else:
                    self.problem(here, f"matches no parameter of {self.machine.name}" +
                                 _close_paths(pattern, list(self.leaves)))
                continue
            for p in paths:
                if p in owner:
                    self.problem(here, f"{p} is already randomized by randomize.{owner[p]}")
            paths = [p for p in paths if p not in owner]
            for p in paths:
                owner[p] = pattern
            for p in paths:
                d = self.random_parameter(spec, here, p)
                if d is None:
                    break
                out.append(Randomized(pattern, p, d))
        if out:
            self.record(randomized_problems(out, self.machine_path, {**overrides, **self.extra}, self.fidelity,
                                            self.virtual_sensor))
        return out

    def random_parameter(self, spec, here: str, path: str) -> Distribution | None:
        value, unit = self.leaves[path]
        dim = dimension_of(unit)
        is_int = isinstance(value, int) and not isinstance(value, bool)
        ftype = FieldType("int" if is_int else "float", dim, 1.0, unit if unit != "-" else "")
        if isinstance(spec, dict) and ("relative" in spec or "scale" in spec):
            kind = "relative" if "relative" in spec else "scale"
            if len(spec) != 1:
                self.problem(here, f"give one distribution, got {', '.join(map(str, spec))}")
                return None
            if is_int:
                self.problem(here, f"{path} is an integer: use fixed, choice or grid of integers")
                return None
            if value is None:
                self.problem(here, f"{path} is derived from other values (null in the preset): {kind} needs a "
                                   "nominal value; give absolute values")
                return None
            if kind == "relative":
                r = self.value(spec["relative"], f"{here}.relative", FLOAT)
                if r is INVALID:
                    return None
                if not 0 <= r < 1:
                    self.problem(f"{here}.relative", f"must be in [0, 1), got {num(r)}")
                    return None
                return Scaled(value, Uniform(1 - r, 1 + r))
            f = self.distribution(spec["scale"], f"{here}.scale", FLOAT)
            if f is INVALID or not self.check_range(f"{here}.scale", f, gt=0, what="a factor on the nominal value"):
                return None
            return Scaled(value, f)
        d = self.distribution(spec, here, ftype, extra_kinds=("relative", "scale"))
        return None if d is INVALID else d


    # splits -----------------------------------------------------------------------------------

    def parse_splits(self, node, classes) -> Splits | None:
        path = "splits"
        s = self.mapping(node if node is not None else {}, path, ("fractions", "held_out"))
        if s is None:
            return None
        held = None
        if s.get("held_out") is not None:
            here = f"{path}.held_out"
            h = self.mapping(s["held_out"], here, ("field", "values", "range", "split"), required=("field",))
            if h is not None and "field" in h:
                fld = h["field"]
                ok = True
                if fld not in HELD_OUT_FIELDS:
                    self.problem(f"{here}.field", f"cannot hold out {fld!r}; {did_you_mean(fld, HELD_OUT_FIELDS)}"
                                                  f"(fields: {', '.join(HELD_OUT_FIELDS)})")
                    ok = False
                split = split_name(h.get("split", "test"))
                if split not in SPLITS[1:]:
                    self.problem(f"{here}.split", f"held-out recordings go to validation or test, got {split!r}")
                    ok = False
                values = rng = None
                if ("values" in h) == ("range" in h):
                    self.problem(here, "give values or range (one of them)")
                    ok = False
                elif "values" in h:
                    raw = h["values"] if isinstance(h["values"], list) else [h["values"]]
                    values = tuple(self.value(v, f"{here}.values[{j}]", FLOAT) for j, v in enumerate(raw))
                    if not values:
                        self.problem(f"{here}.values", "expected a non-empty list")
                        ok = False
                    ok = ok and INVALID not in values
                else:
                    raw = h["range"]
                    if not isinstance(raw, list) or len(raw) != 2:
                        self.problem(f"{here}.range", f"expected [low, high], got {raw!r}")
                        ok = False
                    else:
                        rng = tuple(self.value(v, f"{here}.range[{j}]", FLOAT) for j, v in enumerate(raw))
                        if INVALID in rng:
                            ok = False
                        elif rng[0] > rng[1]:
                            self.problem(f"{here}.range", f"bounds reversed: {rng[0]:g} > {rng[1]:g}")
                            ok = False
                if ok:
                    held = HeldOut(fld, values, rng, split)
        default = {"train": 0.8, "validation": 0.2} if held is not None else {"train": 0.7, "validation": 0.15, "test": 0.15}
        fr = s.get("fractions", default)
        fractions = {}
        if self.mapping(fr, f"{path}.fractions", SPLITS + tuple(SPLIT_ALIASES)) is None:
            return None
        for k, v in fr.items():
            if k in SPLITS or k in SPLIT_ALIASES:
                x = self.value(v, f"{path}.fractions.{k}", FLOAT)
                if x is INVALID:
                    return None
                if not 0 <= x <= 1:
                    self.problem(f"{path}.fractions.{k}", f"must be in [0, 1], got {x:g}")
                    return None
                if split_name(k) in fractions:
                    self.problem(f"{path}.fractions.{k}", f"the same split as {split_name(k)}; give one of them")
                    return None
                fractions[split_name(k)] = x
        total = sum(fractions.values())
        if not math.isclose(total, 1.0, abs_tol=1e-9):
            self.problem(f"{path}.fractions", f"must sum to 1, they sum to {total:g}")
            return None
        if not fractions.get("train", 0) > 0:
            self.problem(f"{path}.fractions.train", "must be > 0: a dataset needs training recordings")
            return None
        fractions = {k: fractions[k] for k in SPLITS if fractions.get(k, 0) > 0}
        return Splits(fractions, held)


def _match(pattern: str, path: str) -> bool:
    """Dotted-path match, ``*`` (or any fnmatch pattern) within one level."""
    a, b = pattern.split("."), path.split(".")
    return len(a) == len(b) and all(fnmatch.fnmatchcase(y, x) for x, y in zip(a, b))


def _close_paths(pattern: str, paths) -> str:
    close = difflib.get_close_matches(pattern, paths, n=3, cutoff=0.6)
    return f"; closest: {', '.join(close)}" if close else " (datagen machines show NAME lists every path)"

