"""The data model of a validated manifest: frozen dataclasses, from one fault of a class
(:class:`FaultSpec`, its fields as distributions in manifest units) up to the :class:`Manifest`,
with :meth:`Manifest.to_dict`, the resolved manifest in SI as ``dataset.json`` stores it, and
:func:`manifest_hash`, the identity of what a manifest builds. Only the parser makes these objects;
the sampler (:mod:`datagen.dataset.sampling`) draws the samples from them."""
from __future__ import annotations

import copy
import dataclasses
import hashlib
import json
import math
from dataclasses import dataclass, field

from ...machines.schema import machine_to_dict
from ...sim.scenario import BEARING_FAULTS, BearingFault, GearFault
from ..sampling import Distribution, split_counts
from ..spec import SPLITS
from .fields import BEARING_FIELDS, GEAR_FIELDS, FieldType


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

