"""Dataset manifests: the YAML that says what a dataset contains, loaded safely and validated at once.

``load_manifest(path) -> Manifest`` raises :class:`ManifestError` listing every problem as
``<field path>: <reason>`` (``classes[2].faults[0].size_mm: 40 mm is longer than ...``). The YAML is
read by PyYAML's safe loader (no tags that build Python objects: a manifest can never execute code),
subclassed only to refuse duplicate keys.

Schema (``schema_version: 1``); numbers are in the unit their field name ends with (``_hz``, ``_nm``,
``_mm``, ``_um``, ``_deg``, ``_db``, ``_n``, ``_s``) or dimensionless; a string with a unit is also
accepted (``speed_hz: "1800 rpm"``, ``size_mm: "0.007 in"``)::

    schema_version: 1
    name: quickstart                 # [A-Za-z0-9_.-]+; sample ids are "<name>-<index:07d>"
    description: ...                 # optional
    version: "1.0"                   # optional, the dataset's own version
    seed: 0                          # 0 <= seed < 2**32
    output: datasets/quickstart      # optional path or URL (default datasets/<name>)
    machine:
      preset: unsw_spur_gearbox      # preset name, or a .yaml path (relative to the manifest)
      overrides: {bearings.output_de.radial_clearance: "4 um"}   # dotted paths, '*' matches one level
    fidelity: lpm                    # lpm: lumped-parameter model; cms: finite-element casing and shafts
    # virtual_sensor: recovery       # cms only: recovery (Craig-Bampton rows) or impulse_response
    signal:
      duration_s: 1.0
      fs_out: 48000                  # optional, default the machine's operating.fs_out
      sensors: [casing_above_output_de, casing_x]   # optional subset, primary first (default all)
      tacho: true                    # optional: true/false, or the name of the shaft to put it on
    samples_per_class: 12            # balanced counts; a class `count` overrides it
    # total: 1000                    # or a total shared in proportion to the class `weight`s
    classes:
      - {name: healthy, type: healthy}
      - name: outer_race             # single-fault shorthand: fault fields on the class
        type: bearing_outer_race
        size_mm: {uniform: [0.5, 2.0]}
      - name: outer_race_and_crack   # combined faults
        faults:
          - {type: bearing_outer_race, bearing: output_de}
          - {type: gear_crack, severity: 0.3}
    operating_conditions:
      speed_hz: {uniform: [8, 12]}   # input shaft; default the machine's
      load_nm: {choice: [25, 50, 75]}
      radial_load_n: 1000            # optional, sets operating.radial_load_n per sample
      speed_profile: {kind: ramp, end_speed_hz: {uniform: [12, 15]}}   # or constant, or
                                     # {kind: fluctuating, amplitude: 0.02, frequency_hz: 1}
      load_fluctuation: {amplitude: 0.1, frequency_hz: 2}
    noise:                           # absolute background, the same for every class (see below)
      gain: {truncated_normal: {mean: 1, std: 0.05, low: 0.85, high: 1.15}}
      coloured: {level: {log_uniform: [0.005, 0.05]}, exponent: {uniform: [0.0, 1.5]}}   # m/s^2 rms
      interference: {count: {choice: [0, 1, 2]}, frequency_hz: {uniform: [40, 2000]}, amplitude: 0.01}
      line: {frequency_hz: {choice: [50, 60]}, harmonics: 3, amplitude: {log_uniform: [0.0005, 0.005]}}
      shaft_orders: {orders: [1, 2, 3], amplitude: {log_uniform: [0.001, 0.01]}}   # m/s^2 peak
    min_fault_visibility: 0.01       # optional: fault recordings below it go to errors.jsonl
    randomize:                       # domain randomization, drawn per sample
      bearings.*.pedestal.resonator_frequency: {relative: 0.1}
      bearings.*.radial_clearance: {uniform: ["2 um", "10 um"]}
    splits:
      fractions: {train: 0.7, validation: 0.15, test: 0.15}   # val: the same as validation
      held_out: {field: load_nm, values: [75], split: test}   # or range: [lo, hi]
    indicators: true                 # optional: condition indicator columns (FM4, NA4, SES at BPFO...)
    progression: {runs: 8}           # optional: degradation runs stepping through the classes in order

Distributions: a plain number (fixed), ``{fixed: v}``, ``{uniform: [lo, hi]}``, ``{log_uniform: [lo,
hi]}``, ``{truncated_normal: {mean, std, low, high}}`` (low/high optional), ``{choice: [...], weights:
[...]}`` and ``{grid: [...]}`` (cycled over the samples of each class so each value appears equally
often; several grids in a class form a Cartesian product, the first listed varying fastest; choose
counts that are multiples of the product). Integer and name fields (``row``, ``tooth``, ``bearing``)
take fixed, choice or grid. Every value a distribution can produce is range-checked; fault fields by
the simulator's own rules (``fault_problems`` of :mod:`datagen.sim.bearing` and
:mod:`datagen.sim.gear_mesh`) on the fault at the low and at the high end of every distribution.

Fault fields. Bearing faults (``bearing_outer_race``, ``bearing_inner_race``, ``bearing_ball``):
``bearing``, ``row``, ``ball`` (ball faults), ``extent`` (``localized`` | ``extended``, race faults),
``size_mm`` (localized: spall length along the surface), ``width_mm`` (localized: across it; the
share of the contact it covers loses support; default: a race defect spans the contact, a ball
defect is as wide as long), ``axis_wander_deg``, ``latitude_deg`` and ``spin_slip`` (ball faults: the spin
axis's wander, std of the defect's latitude, default 17 deg; its mean latitude off the rolling track,
default 0; the cumulative jitter of its strikes, default 0.1), ``depth_mm``, ``angle_deg`` (race faults:
centre from the centre of the load zone), ``entry``/``exit`` (ramp fractions), ``arc_deg`` and
``roughness_um`` (extended), ``race_damage_um`` (every bearing fault: rms roughness its debris adds to
both races of its bearing, default 0). Gear faults (``gear_crack``, ``gear_spall``, ``gear_chipped_tooth``,
``gear_missing_tooth``): ``gear``, ``tooth``, ``n_teeth`` (adjacent faulty teeth, at most all but one),
``severity`` (not for a missing tooth), ``crack_depth_mm`` and ``crack_angle_deg`` (crack by the
potential-energy method instead of ``severity``), ``spall_length_mm``, ``spall_position``,
``spall_depth_um``. Defaults are those of :func:`datagen.sim.simulate.default_scenario`: a bearing
fault on the bearing under the primary sensor, a gear fault on tooth 0 of the first mesh's driven gear;
an extended race fault is a rough eighth of the race, 5 um deep.

``randomize`` maps a dotted machine path (``*`` matches one level, each match drawn independently) to
``{relative: r}`` (uniform within +-r of the nominal value), ``{scale: <distribution>}`` (nominal
times a drawn factor) or any distribution of absolute SI values (strings with units allowed). The
most useful parameters for domain randomization, so that a classifier learns the fault and not one
exact machine: the transfer path to the sensor (``bearings.*.pedestal.resonator_frequency``,
``resonator_damping_ratio``, ``pedestal.stiffness``, ``casing.modes.*.frequency``), contact
stiffness and damping (``bearings.*.damping``, ``meshes.*.damping_ratio``), clearance
(``bearings.*.radial_clearance``, ``meshes.*.backlash``), slip (``bearings.*.slip``,
``bearings.*.cage_slip``), gear profile errors (``meshes.*.profile_error_rms``) and torsional
stiffnesses (``torsion.links.*.stiffness``). Speed, load and output rate are not machine parameters
here: use ``operating_conditions`` and ``signal.fs_out``.

``noise`` is added to the simulated acceleration in absolute units, independent of the recording, so
that the background is no class cue (noise relative to each recording's power grew with the fault;
``noise.snr_db`` is refused): ``gain`` multiplies the signal; ``coloured`` is Gaussian noise of rms
``level`` (m/s^2) with PSD ~ 1/f^``exponent``; ``interference`` adds ``count`` tones (m/s^2 peak);
``line`` the electrical line frequency and its ``harmonics`` (default 1), the fundamental of peak
``amplitude`` and harmonic ``k`` of ``amplitude / k``; ``shaft_orders`` tones at ``order x`` the input
shaft speed (following the speed profile), each order its own drawn ``amplitude``. The machine's
sensors ``noise_floor`` adds the sensor's own white floor in the simulator. Each row stores the
resulting ``snr_db`` of the primary sensor and the simulator's ``fault_visibility`` (the rms of the
faulty element's force change caused by the defect over the rms of its dynamic force, 0 when healthy);
``min_fault_visibility`` sends the recordings of fault classes below it to ``errors.jsonl``.

``indicators: true`` adds float64 columns of gear and bearing condition indicators of the primary
sensor to every row (:mod:`datagen.diagnostics.indicators`; it needs the tacho).

``progression: {runs: R}`` makes degradation runs: each of the ``R`` runs holds one recording per
class, the classes in the order listed being its time steps (``healthy``, then a crack or stiffness
loss or spall growing class by class). Rows carry ``run_id`` (``run-0000``...) and ``step`` (the class
position), sample ``i`` is step ``i % S`` of run ``i // S`` (``S`` classes), so a run is in
chronological order in the plan. The runs set the counts (no ``samples_per_class``, ``total`` or
``count``); whole runs are assigned to the splits by ``fractions`` (no ``held_out``); the randomized
machine parameters are drawn once per run (the same gearbox degrades), from
``default_rng([seed, run, 4])`` (a ``grid`` gives run ``k`` its ``k``-th value), the rest per
recording. A fault field's ``grid`` also takes its values from the run index, so ``tooth: {grid: [0,
8, 16]}`` varies the cracked tooth between runs, not within one.

Splits are assigned per recording, never per window: ``fractions`` (stratified per class, exact up to
rounding) and optionally ``held_out``: recordings whose ``field`` (``speed_hz``, ``load_nm``,
``radial_load_n``, or a numeric fault field such as ``size_mm`` or ``severity``) takes one
of ``values`` or lies in ``range`` go to ``split`` (default ``test``), so that the test set holds
conditions never seen in training; the others are split by ``fractions`` (default 0.8/0.2 train/validation
with held-out, else 0.7/0.15/0.15). ``val`` is accepted for ``validation``.
"""
from __future__ import annotations

import copy
import dataclasses
import difflib
import fnmatch
import hashlib
import json
import math
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..inputs import Problems, YAMLProblem, did_you_mean, read_yaml as _read_yaml, report, unknown_key
from ..machines.load import MachineError, describe_machine, load_machine
from ..machines.schema import machine_to_dict
from ..sim import bearing as brg
from ..sim.gear_mesh import fault_problems as gear_fault_problems
from ..sim.scenario import BEARING_FAULTS, EXTENTS, FAULT_TYPES, FIDELITIES, VIRTUAL_SENSORS, BearingFault, GearFault
from ..units import dimension_of, parse_quantity
from .spec import SPLIT_ALIASES, SPLITS, split_name
from .sampling import Choice, Distribution, Fixed, Grid, LogUniform, Scaled, TruncatedNormal, Uniform

SCHEMA_VERSION = 1
DISTRIBUTIONS = ("fixed", "uniform", "log_uniform", "truncated_normal", "choice", "grid")
DEG = math.pi / 180.0

_LPM_ONLY = re.compile(r"casing\.|bearings\.[^.]+\.pedestal\.|sensors\.[^.]+\.(node|direction)$")
TOP_KEYS = ("schema_version", "name", "description", "version", "seed", "output", "machine", "fidelity",
            "virtual_sensor", "signal",
            "samples_per_class", "total", "classes", "operating_conditions", "noise", "randomize", "splits",
            "indicators", "progression", "min_fault_visibility")
CLASS_KEYS = ("name", "type", "faults", "count", "weight", "description")
NOISE_KEYS = ("gain", "coloured", "interference", "line", "shaft_orders")
RELATIVE_NOISE = ("noise relative to each recording's power grows with the fault and is a class cue; give an "
                  "absolute background (noise.coloured.level in m/s^2, and the machine's sensors noise_floor) "
                  "— SNR is now a derived column")


class ManifestError(ValueError):
    """An invalid manifest; ``problems`` lists every problem as ``"<field path>: <reason>"``."""

    def __init__(self, problems, source: str = "manifest"):
        self.problems = list(problems)
        self.source = source
        super().__init__(report(source, self.problems))


# --------------------------------------------------------------------------------- field tables


@dataclass(frozen=True)
class FieldType:
    """How a manifest value is read: ``kind`` float | int | name; ``dimension`` of unit strings
    (a key of datagen.units.UNITS_BY_DIMENSION); ``factor`` from the manifest unit to SI."""

    kind: str = "float"
    dimension: str | None = "dimensionless"
    factor: float = 1.0
    unit: str = ""  # as printed in messages


FLOAT = FieldType()
INT = FieldType("int")
NAME = FieldType("name", None)
HZ = FieldType("float", "frequency", 1.0, "Hz")
NM = FieldType("float", "torque", 1.0, "N*m")
NEWTON = FieldType("float", "force", 1.0, "N")
SECONDS = FieldType("float", "time", 1.0, "s")
MM = FieldType("float", "length", 1e-3, "mm")
UM = FieldType("float", "length", 1e-6, "um")
DEGREES = FieldType("float", "angle", DEG, "deg")
DB = FieldType("float", "dimensionless", 1.0, "dB")
ACCEL = FieldType("float", "acceleration", 1.0, "m/s^2")

# manifest field -> (dataclass attribute, type)
BEARING_FIELDS = {
    "bearing": ("bearing", NAME), "row": ("row", INT), "ball": ("ball", INT), "size_mm": ("size", MM),
    "depth_mm": ("depth", MM), "angle_deg": ("angle", DEGREES), "entry": ("entry", FLOAT), "exit": ("exit", FLOAT),
    "arc_deg": ("arc", DEGREES), "roughness_um": ("roughness", UM), "width_mm": ("width", MM),
    "axis_wander_deg": ("axis_wander", DEGREES), "spin_slip": ("spin_slip", FLOAT),
    "race_damage_um": ("race_damage", UM), "latitude_deg": ("latitude", DEGREES),
}
GEAR_FIELDS = {
    "gear": ("gear", NAME), "tooth": ("tooth", INT), "n_teeth": ("n_teeth", INT), "severity": ("severity", FLOAT),
    "crack_depth_mm": ("crack_depth", MM), "crack_angle_deg": ("crack_angle", DEGREES),
    "spall_length_mm": ("spall_length", MM), "spall_position": ("spall_position", FLOAT),
    "spall_depth_um": ("spall_depth", UM),
}
FAULT_KEYS = ("type", "extent", *BEARING_FIELDS, *GEAR_FIELDS)
_FIELD_OF = {attr: name for name, (attr, _) in {**BEARING_FIELDS, **GEAR_FIELDS}.items()}  # attribute -> field


def applicable_fields(fault_type: str, extent: str) -> tuple[str, ...]:
    """The manifest fields a fault of this type and extent takes."""
    if fault_type in ("bearing_outer_race", "bearing_inner_race"):
        shape = ("size_mm", "width_mm") if extent == "localized" else ("arc_deg", "roughness_um")
        return ("bearing", "row", *shape, "depth_mm", "angle_deg", "entry", "exit", "race_damage_um")
    if fault_type == "bearing_ball":
        return ("bearing", "row", "ball", "size_mm", "width_mm", "depth_mm", "entry", "exit", "axis_wander_deg",
                "latitude_deg", "spin_slip", "race_damage_um")
    common = ("gear", "tooth", "n_teeth")
    return common + {"gear_crack": ("severity", "crack_depth_mm", "crack_angle_deg"),
                     "gear_spall": ("severity", "spall_length_mm", "spall_position", "spall_depth_um"),
                     "gear_chipped_tooth": ("severity",), "gear_missing_tooth": ()}[fault_type]


HELD_OUT_FIELDS = ("speed_hz", "load_nm", "radial_load_n", "size_mm", "depth_mm", "angle_deg", "arc_deg",
                   "roughness_um", "severity", "crack_depth_mm", "spall_length_mm", "spall_depth_um")

# ----------------------------------------------------------------------------------- data model


@dataclass(frozen=True)
class FaultSpec:
    """One fault of a class: every applicable field as a distribution in manifest units, and the
    default fault (SI) those values replace."""

    type: str
    extent: str
    fields: dict  # manifest field name -> Distribution
    base: BearingFault | GearFault

    @property
    def component(self) -> str:
        return "bearing" if self.type in BEARING_FAULTS else "gear"

    @staticmethod
    def attribute(name: str) -> tuple[str, FieldType]:
        return BEARING_FIELDS.get(name) or GEAR_FIELDS[name]

    def build(self, values: dict) -> BearingFault | GearFault:
        """The fault (SI) of manifest field values (field name -> value in manifest units) over the base."""
        changes = {}
        for name, v in values.items():
            attr, ftype = self.attribute(name)
            changes[attr] = (float(f"{v * ftype.factor:.15g}") if ftype.kind == "float"
                             else int(v) if ftype.kind == "int" else v)
        return dataclasses.replace(self.base, **changes)

    def to_dict(self) -> dict:
        out = {"type": self.type, "component": self.component}
        if self.component == "bearing":
            out["extent"] = self.extent
        for f in dataclasses.fields(self.base):
            if f.name != "type":
                out[f.name] = getattr(self.base, f.name)
        for name, dist in self.fields.items():
            attr, ftype = self.attribute(name)
            out[attr] = dist.scaled(ftype.factor).to_dict()
        return out


@dataclass(frozen=True)
class ClassSpec:
    name: str
    label: int
    count: int
    faults: tuple[FaultSpec, ...]
    weight: float | None = None
    description: str = ""

    @property
    def fault_type(self) -> str:
        return self.faults[0].type if self.faults else "healthy"


@dataclass(frozen=True)
class Conditions:
    speed_hz: Distribution
    load_nm: Distribution
    radial_load_n: Distribution | None = None
    speed_kind: str = "constant"
    end_speed_hz: Distribution | None = None
    speed_amplitude: Distribution | None = None
    speed_frequency_hz: Distribution | None = None
    load_kind: str = "constant"
    load_amplitude: Distribution | None = None
    load_frequency_hz: Distribution | None = None

    @property
    def top_speed_hz(self) -> float:
        """The highest input shaft speed any sample can reach (Hz)."""
        top = self.speed_hz.support()[1]
        if self.end_speed_hz is not None:
            top = max(top, self.end_speed_hz.support()[1])
        if self.speed_amplitude is not None:
            top *= 1 + self.speed_amplitude.support()[1]
        return top

    def to_dict(self) -> dict:
        out = {"speed_hz": self.speed_hz.to_dict(), "load_nm": self.load_nm.to_dict()}
        if self.radial_load_n is not None:
            out["radial_load_n"] = self.radial_load_n.to_dict()
        sp = {"kind": self.speed_kind}
        for key, d in (("end_speed_hz", self.end_speed_hz), ("amplitude", self.speed_amplitude),
                       ("frequency_hz", self.speed_frequency_hz)):
            if d is not None:
                sp[key] = d.to_dict()
        out["speed_profile"] = sp
        ld = {"kind": self.load_kind}
        if self.load_amplitude is not None:
            ld.update(amplitude=self.load_amplitude.to_dict(), frequency_hz=self.load_frequency_hz.to_dict())
        out["load_profile"] = ld
        return out


@dataclass(frozen=True)
class NoiseConfig:
    gain: Distribution | None = None
    coloured_level: Distribution | None = None
    coloured_exponent: Distribution | None = None
    interference_count: Distribution | None = None
    interference_frequency_hz: Distribution | None = None
    interference_amplitude: Distribution | None = None
    line_frequency_hz: Distribution | None = None
    line_harmonics: int | None = None  # the fundamental and its harmonics up to this one
    line_amplitude: Distribution | None = None  # m/s^2 peak of the fundamental
    shaft_orders: tuple[float, ...] | None = None  # of the input shaft speed
    shaft_order_amplitude: Distribution | None = None  # m/s^2 peak, drawn per order

    def to_dict(self) -> dict:
        out = {f.name: getattr(self, f.name) for f in dataclasses.fields(self) if getattr(self, f.name) is not None}
        return {k: v.to_dict() if isinstance(v, Distribution) else v if isinstance(v, int) else list(v)
                for k, v in out.items()}


@dataclass(frozen=True)
class Randomized:
    pattern: str  # as written in the manifest
    path: str  # one matched machine path
    dist: Distribution  # SI values


@dataclass(frozen=True)
class HeldOut:
    field: str
    values: tuple | None = None
    range: tuple | None = None
    split: str = "test"

    def matches(self, v) -> bool:
        if v is None or isinstance(v, str):
            return False
        if self.values is not None:
            return any(math.isclose(v, x, rel_tol=1e-9, abs_tol=1e-12) for x in self.values)
        return self.range[0] <= v <= self.range[1]

    def field_values(self, values: dict) -> list:
        """The values of the held-out field in a sample's drawn values (one per fault having it)."""
        if self.field in values:
            return [values[self.field]]
        suffix = f".{self.field}"
        return [v for k, v in values.items() if k.startswith("faults[") and k.endswith(suffix)]

    def selects(self, values: dict) -> bool:
        return any(self.matches(v) for v in self.field_values(values))

    def to_dict(self) -> dict:
        out = {"field": self.field, "split": self.split}
        if self.values is not None:
            out["values"] = list(self.values)
        else:
            out["range"] = list(self.range)
        return out


@dataclass(frozen=True)
class Splits:
    fractions: dict
    held_out: HeldOut | None = None

    def to_dict(self) -> dict:
        out = {"fractions": dict(self.fractions)}
        if self.held_out is not None:
            out["held_out"] = self.held_out.to_dict()
        return out


@dataclass(frozen=True)
class Progression:
    """Degradation runs: ``runs`` runs, each stepping once through the classes in order."""

    runs: int

    def to_dict(self) -> dict:
        return {"runs": self.runs}


@dataclass(frozen=True)
class Signal:
    duration_s: float
    fs_out: float  # Hz
    sensors: tuple[str, ...]  # primary first
    tacho: bool | str


@dataclass(frozen=True, eq=False)
class Manifest:
    """A validated manifest. Values of classes, conditions and noise are in manifest units (see the
    field names); :meth:`to_dict` gives the resolved manifest in SI."""

    schema_version: int
    name: str
    description: str
    version: str
    seed: int
    output: str
    machine_preset: str  # as written
    machine: str  # preset name or absolute path, for load_machine
    machine_overrides: dict  # fixed overrides, SI, wildcards expanded
    fidelity: str
    virtual_sensor: str  # cms: "recovery" (Craig-Bampton rows) or "impulse_response" (full-casing IRFs)
    duration_s: float
    fs_out: float
    sensors: tuple[str, ...]
    tacho: bool | str
    classes: tuple[ClassSpec, ...]
    conditions: Conditions
    noise: NoiseConfig
    randomize: tuple[Randomized, ...]
    splits: Splits
    source: str = "manifest"
    nominal_machine: object = None  # the Machine with the fixed overrides
    raw: dict = field(default_factory=dict, repr=False)  # the validated input data, as written
    _cache: dict = field(default_factory=dict, repr=False)
    indicators: bool = False  # condition indicator columns in the rows
    progression: Progression | None = None  # degradation runs through the classes
    min_fault_visibility: float | None = None  # fault recordings below it are refused (errors.jsonl)

    @property
    def signal(self) -> Signal:
        return Signal(self.duration_s, self.fs_out, self.sensors, self.tacho)

    @property
    def signal_fs(self) -> float:
        """The output sample rate (Hz); the same as ``fs_out``."""
        return self.fs_out

    @property
    def n_samples(self) -> int:
        return sum(c.count for c in self.classes)

    @property
    def label_map(self) -> dict[str, int]:
        return {c.name: c.label for c in self.classes}

    @property
    def label_names(self) -> tuple[str, ...]:
        return tuple(c.name for c in self.classes)

    @property
    def split_names(self) -> tuple[str, ...]:
        names = [s for s in SPLITS if self.splits.fractions.get(s, 0) > 0]
        if self.splits.held_out is not None and self.splits.held_out.split not in names:
            names.append(self.splits.held_out.split)
        return tuple(s for s in SPLITS if s in names)

    @property
    def sample_overrides(self) -> dict:
        """Machine overrides every sample gets before randomization: the fixed overrides, the output
        rate and the tacho shaft."""
        out = dict(self.machine_overrides)
        out["operating.fs_out"] = self.fs_out
        if isinstance(self.tacho, str):
            out["tacho_shaft"] = self.tacho
        return out

    def to_dict(self) -> dict:
        """The resolved manifest as JSON-able data in SI units (for dataset.json). ``source_manifest``
        holds the manifest as written, so that ``manifest_from_dict(m.to_dict())`` gives the same plan."""
        return {
            "schema_version": self.schema_version, "name": self.name, "description": self.description,
            "version": self.version, "seed": self.seed, "output": self.output,
            "machine": {"preset": self.machine_preset, "overrides": dict(self.machine_overrides),
                        "resolved": machine_to_dict(self.nominal_machine)},
            "fidelity": self.fidelity,
            "signal": {"duration_s": self.duration_s, "fs_out": self.fs_out, "sensors": list(self.sensors),
                       "tacho": self.tacho},
            "classes": [{"name": c.name, "label": c.label, "count": c.count, "fault_type": c.fault_type,
                         "faults": [f.to_dict() for f in c.faults]} for c in self.classes],
            "label_map": self.label_map,
            "n_samples": self.n_samples,
            "operating_conditions": self.conditions.to_dict(),
            "noise": self.noise.to_dict(),
            "randomize": {r.path: r.dist.to_dict() for r in self.randomize},
            "splits": self.splits.to_dict(),
            "source_manifest": copy.deepcopy(self.raw),
        } | ({"virtual_sensor": self.virtual_sensor} if self.fidelity == "cms" else {}) | (
            {"indicators": True} if self.indicators else {}) | (
            {"progression": self.progression.to_dict()} if self.progression else {}) | (
            {"min_fault_visibility": self.min_fault_visibility} if self.min_fault_visibility is not None else {})

    @property
    def hash(self) -> str:
        return manifest_hash(self)

    def summary(self) -> str:
        """A few lines for ``datagen validate``: what the manifest would build."""
        from .sampling import split_counts

        counts = split_counts(self)
        splits = self.split_names
        width = max(len(c.name) for c in self.classes)
        lines = [f"{self.source}: valid manifest {self.name!r} (schema {self.schema_version}, version {self.version})",
                 f"  machine {self.machine_preset}, fidelity {self.fidelity}"
                 f"{f' ({self.virtual_sensor})' if self.fidelity == 'cms' else ''}, {self.duration_s:g} s at "
                 f"{self.fs_out:g} Hz, sensors {', '.join(self.sensors)}",
                 f"  {self.n_samples} recordings in {len(self.classes)} classes"
                 + (f" ({self.progression.runs} degradation runs)" if self.progression else "") + ", "
                 f"{len(self.randomize)} randomized machine parameters; output {self.output}",
                 f"  {'class':<{width}}  label  " + "  ".join(f"{s:>{max(6, len(s))}}" for s in splits)]
        for c in self.classes:
            lines.append(f"  {c.name:<{width}}  {c.label:>5}  "
                         + "  ".join(f"{counts[c.name][s]:>{max(6, len(s))}}" for s in splits))
        totals = {s: sum(counts[c.name][s] for c in self.classes) for s in splits}
        lines.append(f"  {'total':<{width}}         " + "  ".join(f"{totals[s]:>{max(6, len(s))}}" for s in splits))
        lines.append(f"  manifest hash {self.hash}")
        return "\n".join(lines)


def manifest_hash(manifest: Manifest) -> str:
    """sha256 of the canonical JSON of the resolved ``manifest.to_dict()``, without ``output`` (where a
    dataset is written does not change what it contains) and ``source_manifest`` (two spellings of the
    same manifest build the same dataset). The resolved machine is included: a changed preset changes
    the hash."""
    data = manifest.to_dict()
    data.pop("output", None)
    data.pop("source_manifest", None)
    text = json.dumps(data, sort_keys=True, separators=(",", ":"), allow_nan=False, ensure_ascii=True)
    return hashlib.sha256(text.encode()).hexdigest()


# ----------------------------------------------------------------------------------------- YAML


def read_yaml(text: str, source: str = "manifest"):
    """Parse YAML text safely; ManifestError on invalid YAML, unsafe tags or duplicate keys."""
    try:
        return _read_yaml(text)
    except YAMLProblem as e:
        raise ManifestError([f"(yaml): {e}"], source) from None


# ----------------------------------------------------------------------------------------- public


def load_manifest(path) -> Manifest:
    """Read and validate the manifest at ``path``; :class:`ManifestError` lists every problem."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as e:
        raise ManifestError([f"(file): cannot read {path}: {getattr(e, 'strerror', None) or e}"], str(path)) from None
    return manifest_from_dict(read_yaml(text, str(path)), source=str(path), base_dir=path.parent)


def manifest_from_dict(data, source: str = "manifest", base_dir=None) -> Manifest:
    """Validate a manifest given as parsed YAML data (relative machine paths resolve from ``base_dir``),
    or as the output of :meth:`Manifest.to_dict` (as stored in a dataset's ``dataset.json``)."""
    if isinstance(data, dict) and isinstance(data.get("source_manifest"), dict) and "label_map" in data:
        data = data["source_manifest"]
    if data is None:
        raise ManifestError(["(top level): the manifest is empty"], source)
    if not isinstance(data, dict):
        raise ManifestError([f"(top level): expected a mapping of manifest keys, got {_type(data)}"], source)
    return _Parser(data, source, Path(base_dir) if base_dir is not None else Path.cwd()).parse()


# ---------------------------------------------------------------------------------------- parsing


def _type(v) -> str:
    if v is None:
        return "null"
    return {bool: "a boolean", int: "an integer", float: "a number", str: "a string", list: "a list",
            dict: "a mapping"}.get(type(v), type(v).__name__)


def _num(v, unit: str = "") -> str:
    text = format(v, "g") if isinstance(v, float) else str(v)
    return f"{text} {unit}" if unit else text


class _Invalid:
    """Marks a value that failed; its problem is already recorded."""


INVALID = _Invalid()


class _Parser:
    def __init__(self, data: dict, source: str, base_dir: Path):
        self.data, self.source, self.base_dir = data, source, base_dir
        self.problems = Problems()
        self.machine = None
        self.leaves: dict[str, tuple] = {}  # machine path -> (SI value, SI unit)
        self.machine_path, self.extra = None, {}
        self.fidelity, self.virtual_sensor = "lpm", "recovery"

    # ---------------------------------------------------------------- helpers

    def problem(self, path: str, reason: str) -> None:
        self.problems.add(path, reason)

    def mapping(self, node, path: str, keys, required=()) -> dict | None:
        """``node`` as a dict with only ``keys`` (unknown ones reported with a suggestion)."""
        if not isinstance(node, dict):
            self.problem(path, f"expected a mapping with keys {', '.join(keys)}, got {_type(node)}")
            return None
        for k in node:
            if not isinstance(k, str):
                self.problem(f"{path}.{k}" if path else str(k), f"keys must be strings, got {_type(k)} {k!r}")
            elif k not in keys:
                self.problem(f"{path}.{k}" if path else k, unknown_key(k, keys))
        for k in required:
            if k not in node:
                self.problem(f"{path}.{k}" if path else k, "missing (required)")
        return node

    def integer(self, node, path, low=None, high=None):
        if isinstance(node, bool) or not isinstance(node, int):
            if isinstance(node, float) and node.is_integer():
                node = int(node)
            else:
                self.problem(path, f"expected an integer, got {_type(node)} {node!r}")
                return INVALID
        if low is not None and node < low or high is not None and node > high:
            rng = f">= {low}" if high is None else f"in {low}..{high}"
            self.problem(path, f"must be {rng}, got {node}")
            return INVALID
        return node

    def string(self, node, path, pattern=None, what="a string"):
        if not isinstance(node, str) or not node.strip():
            self.problem(path, f"expected {what}, got {_type(node)} {node!r}")
            return INVALID
        if pattern is not None and not re.fullmatch(pattern, node):
            self.problem(path, f"{node!r} must match {pattern}")
            return INVALID
        return node

    def value(self, node, path: str, ftype: FieldType):
        """One scalar of a distribution, in the manifest unit of ``ftype``."""
        if ftype.kind == "name":
            if not isinstance(node, str) or not node:
                self.problem(path, f"expected a name, got {_type(node)} {node!r}")
                return INVALID
            return node
        if isinstance(node, str):
            try:
                si = parse_quantity(node, ftype.dimension)
            except ValueError as e:
                self.problem(path, str(e))
                return INVALID
            node = si if ftype.factor == 1 else float(f"{si / ftype.factor:.15g}")
        if isinstance(node, bool) or not isinstance(node, (int, float)):
            self.problem(path, f"expected a number, got {_type(node)} {node!r}")
            return INVALID
        if not math.isfinite(node):
            self.problem(path, f"must be finite, got {node}")
            return INVALID
        if ftype.kind == "int":
            if float(node).is_integer():
                return int(node)
            self.problem(path, f"expected an integer, got {node!r}")
            return INVALID
        return float(node)

    def distribution(self, node, path: str, ftype: FieldType, allow_grid=True, nullable=False,
                     extra_kinds=()) -> Distribution | None | _Invalid:
        if node is None:
            if nullable:
                return None
            self.problem(path, "missing value (null)")
            return INVALID
        if isinstance(node, list):
            self.problem(path, "a list is not a distribution; write {choice: [...]} or {grid: [...]}")
            return INVALID
        if not isinstance(node, dict):
            v = self.value(node, path, ftype)
            return INVALID if v is INVALID else Fixed(v)
        kinds = [k for k in node if k in DISTRIBUTIONS or k in extra_kinds]
        valid = DISTRIBUTIONS + tuple(extra_kinds)
        others = [k for k in node if k not in kinds and not (k == "weights" and "choice" in kinds)]
        if not kinds:
            key = next(iter(node), "")
            self.problem(path, f"unknown distribution {key!r}; {did_you_mean(key, valid)}(valid: {', '.join(valid)})")
            return INVALID
        if len(kinds) > 1:
            self.problem(path, f"give one distribution, got {', '.join(kinds)}")
            return INVALID
        for k in others:
            self.problem(f"{path}.{k}", unknown_key(k, ("weights",) if kinds[0] == "choice" else (kinds[0],)))
        if others:
            return INVALID
        kind = kinds[0]
        here = f"{path}.{kind}"
        arg = node[kind]
        if ftype.kind in ("int", "name") and kind not in ("fixed", "choice", "grid"):
            self.problem(path, f"{kind} gives real numbers; an {'integer' if ftype.kind == 'int' else 'name'} "
                               f"field takes fixed, choice or grid")
            return INVALID
        if kind == "fixed":
            v = self.value(arg, here, ftype)
            return INVALID if v is INVALID else Fixed(v)
        if kind in ("uniform", "log_uniform"):
            if not isinstance(arg, list) or len(arg) != 2:
                self.problem(here, f"expected [low, high], got {arg!r}")
                return INVALID
            lo, hi = self.value(arg[0], f"{here}[0]", ftype), self.value(arg[1], f"{here}[1]", ftype)
            if INVALID in (lo, hi):
                return INVALID
            if lo > hi:
                self.problem(here, f"bounds reversed: low {_num(lo)} > high {_num(hi)}")
                return INVALID
            if kind == "log_uniform" and not lo > 0:
                self.problem(here, f"log_uniform needs low > 0, got {_num(lo)}")
                return INVALID
            return Uniform(lo, hi) if kind == "uniform" else LogUniform(lo, hi)
        if kind == "truncated_normal":
            if not isinstance(arg, dict):
                self.problem(here, "expected {mean, std, low, high}")
                return INVALID
            self.mapping(arg, here, ("mean", "std", "low", "high"), required=("mean", "std"))
            if any(k not in ("mean", "std", "low", "high") for k in arg) or "mean" not in arg or "std" not in arg:
                return INVALID
            vals = {k: self.value(arg[k], f"{here}.{k}", ftype) for k in arg}
            if INVALID in vals.values():
                return INVALID
            lo, hi = vals.get("low", -math.inf), vals.get("high", math.inf)
            if not vals["std"] > 0:
                self.problem(f"{here}.std", f"must be > 0, got {_num(vals['std'])}")
                return INVALID
            if not lo < hi:
                self.problem(here, f"bounds reversed: low {_num(lo)} >= high {_num(hi)}")
                return INVALID
            return TruncatedNormal(vals["mean"], vals["std"], lo, hi)
        # choice, grid
        values = self.values(arg, here, ftype, "values")
        if values is INVALID:
            return INVALID
        if kind == "grid":
            if not allow_grid:
                self.problem(path, "grid is not available here (the value is drawn several times per sample); "
                                   "use choice")
                return INVALID
            return Grid(tuple(values))
        weights = node.get("weights")
        if weights is None:
            return Choice(tuple(values))
        if not isinstance(weights, list) or len(weights) != len(values):
            self.problem(f"{path}.weights", f"expected a list of {len(values)} weights, one per value")
            return INVALID
        w = [self.value(x, f"{path}.weights[{j}]", FLOAT) for j, x in enumerate(weights)]
        if INVALID in w:
            return INVALID
        if any(x < 0 for x in w) or not sum(w) > 0:
            self.problem(f"{path}.weights", "weights must be >= 0 with a positive sum")
            return INVALID
        total = sum(w)
        return Choice(tuple(values), tuple(x / total for x in w))

    def check_range(self, path: str, dist, unit: str = "", gt=None, ge=None, lt=None, le=None, what=""):
        """Report when any value ``dist`` can produce violates the bounds."""
        if dist is None or dist is INVALID:
            return True
        lo, hi = dist.support()
        if isinstance(lo, str):
            return True
        text = f" ({what})" if what else ""
        shown = "" if isinstance(dist, Fixed) else f"; {dist} reaches "
        fails = []
        if gt is not None and not lo > gt:
            fails.append((f"must be > {_num(gt, unit)}{text}", lo))
        if ge is not None and not lo >= ge:
            fails.append((f"must be >= {_num(ge, unit)}{text}", lo))
        if lt is not None and not hi < lt:
            fails.append((f"must be < {_num(lt, unit)}{text}", hi))
        if le is not None and not hi <= le:
            fails.append((f"must be <= {_num(le, unit)}{text}", hi))
        for reason, v in fails:
            self.problem(path, f"{reason}{shown}{_num(v, unit)}" if shown else f"{reason}, got {_num(v, unit)}")
        return not fails

    # ---------------------------------------------------------------- sections

    def parse(self) -> Manifest:
        d = self.data
        self.mapping(d, "", TOP_KEYS, required=("schema_version", "name", "seed", "machine", "signal", "classes"))
        version = d.get("schema_version")
        if "schema_version" in d:
            if isinstance(version, bool) or not isinstance(version, int):
                self.problem("schema_version",
                             f"expected the integer {SCHEMA_VERSION}, got {_type(version)} {version!r}")
            elif version > SCHEMA_VERSION:
                self.problem("schema_version", f"{version} is newer than this datagen reads ({SCHEMA_VERSION}); "
                                               "upgrade datagen")
            elif version != SCHEMA_VERSION:
                self.problem("schema_version", f"must be {SCHEMA_VERSION}, got {version}")
        name = self.string(d.get("name"), "name", r"[A-Za-z0-9_.\-]+", "a name") if "name" in d else INVALID
        description = d.get("description", "")
        if not isinstance(description, str):
            self.problem("description", f"expected a string, got {_type(description)}")
        version_text = d.get("version", "1")
        if isinstance(version_text, bool) or not isinstance(version_text, (str, int, float)):
            self.problem("version", f"expected a version string, got {_type(version_text)}")
        seed = self.integer(d.get("seed"), "seed", 0, 2**32 - 1) if "seed" in d else INVALID
        output = d.get("output", f"datasets/{name if isinstance(name, str) else 'dataset'}")
        if not isinstance(output, str) or not output.strip():
            self.problem("output", f"expected a path or URL, got {_type(output)} {output!r}")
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
                    self.problem("signal.duration_s", f"must be > 0 s, got {_num(duration)}")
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
            self.problem("indicators", f"expected true or false, got {_type(indicators)} {indicators!r}")
        elif indicators and tacho is False:
            self.problem("indicators", "the indicators need the tacho (signal.tacho is false)")
        progression = self.parse_progression(d)
        classes = self.parse_classes(d.get("classes"), d if progression is None else
                                     {"samples_per_class": progression.runs}, sensors)
        randomize = self.parse_randomize(d.get("randomize", {}), overrides)
        splits = self.parse_splits(d.get("splits", {}), classes)
        if conditions is not None and fs_out is not INVALID and self.machine is not None:
            self.check_frequencies(conditions, fs_out)

        if self.problems:
            raise ManifestError(self.problems, self.source)
        manifest = Manifest(
            schema_version=version, name=name, description=description.strip(), version=str(version_text),
            seed=seed, output=output, machine_preset=preset, machine=machine_path, machine_overrides=overrides,
            fidelity=fidelity, virtual_sensor=virtual_sensor, duration_s=duration, fs_out=float(fs_out), sensors=sensors, tacho=tacho,
            classes=tuple(classes), conditions=conditions, noise=noise, randomize=tuple(randomize), splits=splits,
            source=self.source, nominal_machine=self.machine, raw=copy.deepcopy(self.data),
            indicators=indicators is True, progression=progression, min_fault_visibility=min_visibility)
        self.check_plan(manifest)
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
                for line in _machine_lines(e):
                    self.problem("machine.preset", line)
                return None, None, {}
        overrides = {}
        if not isinstance(raw, dict):
            self.problem("machine.overrides", f"expected a mapping of dotted paths to values, got {_type(raw)}")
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
                self.problem("signal.fs_out", f"must be > 0 Hz, got {_num(fs)}")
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
            for line in _machine_lines(e):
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
            self.problem("signal.tacho", f"expected true, false or a shaft name, got {_type(tacho)}")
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

    def check_frequencies(self, oc: Conditions, fs_out: float) -> None:
        """Requested frequencies against the output rate: gear mesh frequencies at the highest speed
        must lie in the anti-alias passband."""
        from ..sim.lpm import line_ratios
        from ..sim.simulate import Settings

        top = oc.top_speed_hz
        try:
            ratios = line_ratios(self.machine)
        except ValueError:
            return
        limit = Settings().passband * fs_out
        for m in self.machine.meshes:
            g = self.machine.gears[m.driver]
            f_mesh = g.n_teeth * ratios[g.shaft] * top
            if f_mesh >= limit:
                self.problem("signal.fs_out", f"{fs_out:g} Hz is too low for the {m.driver}/{m.driven} mesh frequency "
                                              f"{f_mesh:g} Hz at speed up to {top:g} Hz (it must lie below "
                                              f"{Settings().passband:g} fs_out = {limit:g} Hz, the anti-alias "
                                              f"passband); note that operating_conditions.speed_hz is in Hz, not rpm")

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
                if freq is not INVALID:
                    self.check_nyquist(f"{here}.frequency_hz", freq.support()[1], fs_out)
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
                if freq is not INVALID and harmonics is not INVALID:
                    self.check_nyquist(f"{here}.harmonics", harmonics * freq.support()[1], fs_out,
                                       f"(harmonic {harmonics} of frequency_hz) ")
                out.update(line_frequency_hz=freq, line_harmonics=harmonics, line_amplitude=amp)
        if "shaft_orders" in n:
            here = f"{path}.shaft_orders"
            so = self.mapping(n["shaft_orders"], here, ("orders", "amplitude"), required=("orders", "amplitude"))
            if so is not None and "orders" in so and "amplitude" in so:
                orders = self.orders(so["orders"], f"{here}.orders")
                amp = self.distribution(so["amplitude"], f"{here}.amplitude", ACCEL, allow_grid=False)
                self.check_range(f"{here}.amplitude", amp, "m/s^2", ge=0)
                if orders is not INVALID and top_speed is not INVALID:
                    self.check_nyquist(f"{here}.orders", max(orders) * top_speed, fs_out,
                                       f"(order {max(orders):g} at speed up to {top_speed:g} Hz) ")
                out.update(shaft_orders=orders, shaft_order_amplitude=amp)
        if any(v is INVALID for v in out.values()):
            return None
        return NoiseConfig(**out)

    def values(self, node, path: str, ftype, what: str):
        """The values of a non-empty list (each checked as ``ftype``), or INVALID with the problems recorded."""
        if not isinstance(node, list) or not node:
            self.problem(path, f"expected a non-empty list of {what}, got {_type(node)} {node!r}")
            return INVALID
        values = [self.value(v, f"{path}[{j}]", ftype) for j, v in enumerate(node)]
        return INVALID if INVALID in values else values

    def orders(self, node, path: str):
        """A non-empty list of distinct positive shaft orders, as a tuple of floats."""
        values = self.values(node, path, FLOAT, "orders")
        if values is INVALID:
            return INVALID
        bad = [j for j, v in enumerate(values) if not v > 0]
        for j in bad:
            self.problem(f"{path}[{j}]", f"must be > 0, got {_num(values[j])}")
        if len(set(values)) != len(values):
            self.problem(path, f"orders repeat: {', '.join(f'{v:g}' for v in values)}")
            return INVALID
        return INVALID if bad else tuple(values)

    def check_nyquist(self, path: str, top: float, fs_out, what: str = "") -> None:
        """``top`` (Hz), the highest frequency ``path`` can add, against the output rate."""
        if fs_out is not INVALID and top >= 0.5 * fs_out:
            self.problem("signal.fs_out", f"{fs_out:g} Hz is too low for {path} {what}up to {top:g} Hz (it must "
                                          f"lie below 0.5 fs_out = {0.5 * fs_out:g} Hz)")

    def parse_min_visibility(self, d: dict) -> float | None:
        if d.get("min_fault_visibility") is None:
            return None
        v = self.value(d["min_fault_visibility"], "min_fault_visibility", FLOAT)
        if v is not INVALID and not v >= 0:
            self.problem("min_fault_visibility", f"must be >= 0, got {_num(v)}")
            return None
        return None if v is INVALID else v

    # classes ----------------------------------------------------------------------------------

    def parse_classes(self, node, top: dict, sensors) -> list[ClassSpec]:
        if node is None:
            return []
        if not isinstance(node, list) or not node:
            self.problem("classes", f"expected a non-empty list of classes, got {_type(node)}")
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
                self.problem(path, f"expected a mapping with a name and a type, got {_type(raw)}")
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
                    self.problem(f"{path}.faults", f"expected a list of faults, got {_type(fl)}")
                else:
                    for i, f in enumerate(fl):
                        if not isinstance(f, dict):
                            self.problem(f"{path}.faults[{i}]", f"expected a mapping with a fault type, got {_type(f)}")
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
                    self.problem(f"{path}.weight", f"must be > 0, got {_num(weight)}")
            description = raw.get("description", "")
            out.append((name, count, weight, faults, description, path))
        if isinstance(total, int) and total is not INVALID and out:
            from .sampling import apportion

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
        return spec if self.check_fault(spec, path) and ok else None

    def default_fault(self, ftype, extent, path, sensors, fields):
        from ..sim.simulate import default_scenario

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

    def check_fault(self, spec: FaultSpec, path: str) -> bool:
        """The physics' rules of a fault (:func:`datagen.sim.bearing.fault_problems`,
        :func:`datagen.sim.gear_mesh.fault_problems`) on the class's fault with every field at the
        low, then at the high end of its distribution, on each bearing or gear it may be on (each
        rule bounds a field from one side, so the ends are the extremes)."""
        n0 = len(self.problems)
        part = spec.component
        names = spec.fields[part].outcomes()
        rule, parts = ((brg.fault_problems, self.machine.bearings) if part == "bearing" else
                       (gear_fault_problems, self.machine.gears))
        reported = set()
        for name in names:
            on = f" on {part} {name}" if len(names) > 1 else ""
            for end, pick in (("low", 0), ("high", 1)):
                values = {k: name if k == part else d.support()[pick] for k, d in spec.fields.items()}
                for line in rule(spec.build(values), parts[name]):
                    attr, _, reason = line.partition(": ")
                    field = _FIELD_OF.get(attr, attr)
                    dist = spec.fields.get(field)
                    ranged = dist is not None and dist.outcomes() != (dist.support()[0],)
                    problem = (f"{path}.{field}", reason + (f" (at the {end} end of {dist}{on})" if ranged else on))
                    if problem not in reported:
                        reported.add(problem)
                        self.problem(*problem)
        return len(self.problems) == n0

    # randomize --------------------------------------------------------------------------------

    def parse_randomize(self, node, overrides) -> list[Randomized]:
        if node is None:
            return []
        if not isinstance(node, dict):
            self.problem("randomize", f"expected a mapping of machine paths to distributions, got {_type(node)}")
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
            self.check_randomized(out, overrides)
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
                    self.problem(f"{here}.relative", f"must be in [0, 1), got {_num(r)}")
                    return None
                return Scaled(value, Uniform(1 - r, 1 + r))
            f = self.distribution(spec["scale"], f"{here}.scale", FLOAT)
            if f is INVALID or not self.check_range(f"{here}.scale", f, gt=0, what="a factor on the nominal value"):
                return None
            return Scaled(value, f)
        d = self.distribution(spec, here, ftype, extra_kinds=("relative", "scale"))
        return None if d is INVALID else d

    def check_randomized(self, items: list[Randomized], overrides) -> None:
        """Load the machine with every randomized parameter at the low, then at the high end of its
        support (the machine's rules are ranges, so the ends are the extremes). With fidelity cms, a
        parameter may not change the finite-element casing or its reduction, computed once."""
        by_path = {r.path: r for r in items}
        base = {**overrides, **self.extra}
        reported = set()
        if self.fidelity == "cms":
            self.check_cms_randomized(items, base)
        for end, pick in (("low", 0), ("high", 1)):
            values = {r.path: r.dist.support()[pick] for r in items}
            try:
                load_machine(self.machine_path, {**base, **values})
            except MachineError as e:
                for line in _machine_lines(e):
                    path = line.partition(": ")[0]
                    owner = by_path.get(path) or next((r for p, r in by_path.items() if p in line), None)
                    if owner is None:
                        where, why = "randomize", f"with every randomized parameter at its {end} end: {line}"
                    else:
                        where = f"randomize.{owner.pattern}"
                        why = f"at the {end} end of {owner.dist} ({owner.path} = {_num(values[owner.path])}): {line}"
                    if (where, line) not in reported:
                        reported.add((where, line))
                        self.problem(where, why)

    def check_cms_randomized(self, items: list[Randomized], base: dict) -> None:
        """No randomized parameter may be one the cms model does not use, or one its cached
        reduction depends on."""
        from ..sim.cms import reduction_key

        for r in items:
            if _LPM_ONLY.match(r.path):
                self.problem(f"randomize.{r.pattern}", f"{r.path} belongs to the lumped model's casing, pedestals "
                             "or sensor nodes, which fidelity cms replaces; it would not vary anything")
                continue
            try:
                low, high = (load_machine(self.machine_path, {**base, r.path: r.dist.support()[k]}) for k in (0, 1))
            except MachineError:
                continue  # reported by check_randomized
            if low.cms is not None and reduction_key(low, self.virtual_sensor) != reduction_key(high, self.virtual_sensor):
                self.problem(f"randomize.{r.pattern}", f"{r.path} changes the finite-element casing or its reduction, "
                             "computed once and cached (minutes each): randomize the reduced model instead "
                             "(cms.casing.frequency_scale, frequency_spread, boundary_stiffness_scale, damping_ratio)")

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

    # whole plan -------------------------------------------------------------------------------

    def check_plan(self, manifest: Manifest) -> None:
        """Checks that need the drawn samples: held-out conditions, and the first sample of each class
        against the simulator's own scenario check."""
        from ..sim.simulate import check_scenario
        from .sampling import _layout, plan

        lay = _layout(manifest)
        first = {}
        for i, c in enumerate(lay.cls):
            first.setdefault(int(c), i)
        for c, i in sorted(first.items()):
            from .sampling import sample

            spec = sample(manifest, i)
            try:  # the randomized machine parameters were checked at their extremes already
                check_scenario(self.machine, spec.scenario)
            except ValueError as e:
                self.problem(f"classes[{c}]", f"its first sample ({spec.sample_id}) does not simulate: {e}")
        held = manifest.splits.held_out
        if held is None:
            return
        specs = plan(manifest)
        from .sampling import draw_values

        have = {c.name: 0 for c in manifest.classes}
        chosen = {c.name: 0 for c in manifest.classes}
        seen = []
        for s in specs:
            vals = draw_values(manifest, s.label, int(lay.k[s.index]),
                               np.random.default_rng([manifest.seed, s.index, 1]))
            fv = [v for v in held.field_values(vals) if isinstance(v, (int, float)) and not isinstance(v, bool)]
            if fv:
                have[s.label_name] += 1
                seen.extend(fv)
            chosen[s.label_name] += held.selects(vals)
        here = "splits.held_out"
        if not seen:
            self.problem(f"{here}.field", f"no recording has a {held.field} (classes: "
                                          f"{', '.join(c.name for c in manifest.classes)})")
            return
        if sum(chosen.values()) == 0:
            key = "values" if held.values is not None else "range"
            from .sampling import slots

            dists = [d for c in range(len(manifest.classes)) for name, d in slots(manifest, c)
                     if name == held.field or name.startswith("faults[") and name.endswith(f".{held.field}")]
            discrete = all(d.outcomes() is not None for d in dists)
            if discrete:
                drawn = ", ".join(f"{v:g}" for v in sorted({v for d in dists for v in d.outcomes()}))
                cont = ""
            else:
                drawn = f"values in [{min(seen):g}, {max(seen):g}]"
                cont = " (a continuous distribution: given values are almost never drawn; use range)" if (
                    held.values is not None) else ""
            self.problem(f"{here}.{key}", f"selects no recording: {held.field} takes {drawn}{cont}")
            return
        everything = [n for n in have if have[n] and chosen[n] == have[n]]
        if everything:
            self.problem(here, f"selects every recording of class{'es' * (len(everything) > 1)} "
                               f"{', '.join(everything)}: {'they' if len(everything) > 1 else 'it'} would never be "
                               f"seen in training")


def _match(pattern: str, path: str) -> bool:
    """Dotted-path match, ``*`` (or any fnmatch pattern) within one level."""
    a, b = pattern.split("."), path.split(".")
    return len(a) == len(b) and all(fnmatch.fnmatchcase(y, x) for x, y in zip(a, b))


def _close_paths(pattern: str, paths) -> str:
    close = difflib.get_close_matches(pattern, paths, n=3, cutoff=0.6)
    return f"; closest: {', '.join(close)}" if close else " (datagen machines show NAME lists every path)"


def _machine_lines(e: MachineError) -> list[str]:
    text = str(e)
    if "\n  " in text:
        return text.split("\n  ")[1:]
    return [text]


__all__ = ["Manifest", "ManifestError", "Signal", "Progression", "ClassSpec", "FaultSpec", "Conditions", "NoiseConfig",
           "Randomized", "HeldOut", "Splits", "load_manifest", "manifest_from_dict", "manifest_hash", "read_yaml",
           "applicable_fields", "SCHEMA_VERSION"]
