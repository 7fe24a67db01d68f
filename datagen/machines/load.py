"""Load a machine from YAML into the SI dataclasses of :mod:`datagen.machines.schema`.

A preset mirrors the dataclass tree. Every physical quantity is a leaf
``{value: 7.12, unit: mm, source: "Koyo 1205 datasheet"}`` (dimensionless ones have unit ``-``);
integers, booleans and names may be plain scalars. A top-level ``materials:`` section defines
materials that ``material: <name>`` refers to. Overrides address a value by its dotted path
(``bearings.de.n_balls``, ``torsion.links.0.stiffness``) and give an SI number or a string with a
unit (``"7.12 mm"``). Every problem is collected and reported at once, as ``path: reason``.
"""
from __future__ import annotations

import dataclasses
import functools
import math
import re
import types
import typing
from collections.abc import Callable, Iterable, Iterator
from pathlib import Path
from typing import NamedTuple

import yaml

from .schema import (
    Background,
    Bearing,
    CasingBore,
    CasingMode,
    CasingPads,
    CasingSensor,
    FECasing,
    FEShafts,
    Gear,
    GearMesh,
    Machine,
    Material,
    Motor,
    Operating,
    Pedestal,
    Rotor,
    Sensor,
    Shaft,
    Surface,
    Torsion,
    TorsionalLink,
    TransferPath,
)

PRESET_DIR = Path(__file__).parent
STANDARD_GRAVITY = 9.80665  # m/s^2, for mV/g

# Multiplicative factors to SI; the SI unit comes first in each dimension.
UNITS_BY_DIMENSION: dict[str, dict[str, float]] = {
    "length": {"m": 1.0, "mm": 1e-3, "um": 1e-6, "µm": 1e-6, "in": 0.0254},
    "mass": {"kg": 1.0, "g": 1e-3},
    "force": {"N": 1.0, "kN": 1e3},
    "force density": {"N/sqrt(Hz)": 1.0},
    "mass times length": {"kg*m": 1.0, "g*mm": 1e-6},
    "stiffness": {"N/m": 1.0, "N/mm": 1e3, "N/um": 1e6},
    "Hertz constant": {"N/m^1.5": 1.0},
    "pressure": {"Pa": 1.0, "MPa": 1e6, "GPa": 1e9},
    "density": {"kg/m^3": 1.0},
    "inertia": {"kg*m^2": 1.0},
    "torque": {"N*m": 1.0},
    "torsional stiffness": {"N*m/rad": 1.0},
    "torsional damping": {"N*m*s/rad": 1.0},
    "damping": {"N*s/m": 1.0},
    "frequency": {"Hz": 1.0, "kHz": 1e3, "rpm": 1.0 / 60.0},
    "angle": {"rad": 1.0, "deg": math.pi / 180.0},
    "time": {"s": 1.0, "ms": 1e-3},
    "acceleration": {"m/s^2": 1.0},
    "sensitivity": {"V/(m/s^2)": 1.0, "mV/g": 1e-3 / STANDARD_GRAVITY},
    "dimensionless": {"-": 1.0},
}
UNITS = {unit: (dim, f) for dim, table in UNITS_BY_DIMENSION.items() for unit, f in table.items()}
SI_UNITS = {dim: next(iter(table)) for dim, table in UNITS_BY_DIMENSION.items()}


class MachineError(ValueError):
    """An invalid machine file or override; the message lists every problem as ``path: reason``."""


class _Rule(NamedTuple):
    test: Callable[[object], bool]
    reason: str


def _between(lo: float, hi: float, text: str) -> _Rule:
    """Half-open range lo <= v < hi."""
    return _Rule(lambda v: lo <= v < hi, f"must be in {text}")


def _at_least(n: int) -> _Rule:
    return _Rule(lambda v: v >= n, f"must be >= {n}")


POSITIVE = _Rule(lambda v: v > 0, "must be > 0")
NON_NEGATIVE = _Rule(lambda v: v >= 0, "must be >= 0")
DAMPING_RATIO = _between(0.0, 1.0, "[0, 1)")
SLIP = _Rule(lambda v: 0 <= v <= 0.2, "must be in [0, 0.2]")
CONFORMITY = _Rule(lambda v: 0.5 < v < 1.0, "must be in (0.5, 1)")
DIRECTION = _Rule(lambda v: v in ("x", "y"), "must be 'x' or 'y'")
DIRECTION_3D = _Rule(lambda v: v in ("x", "y", "z"), "must be 'x', 'y' or 'z'")

# Per class, per field: (dimension, rule). Every float field has a dimension; names and flags may
# appear with dimension None for a rule only.
SPEC: dict[type, dict[str, tuple[str | None, _Rule | None]]] = {
    Material: {
        "young": ("pressure", POSITIVE),
        "poisson": ("dimensionless", _between(0.0, 0.5, "[0, 0.5)")),
        "density": ("density", POSITIVE),
    },
    Shaft: {"length": ("length", POSITIVE), "diameter": ("length", POSITIVE),
            "rotor_mass": ("mass", NON_NEGATIVE), "rotor_position": ("length", NON_NEGATIVE),
            "unbalance": ("mass times length", NON_NEGATIVE), "unbalance_position": ("length", NON_NEGATIVE),
            "misalignment_force": ("force", NON_NEGATIVE), "misalignment_position": ("length", NON_NEGATIVE)},
    Surface: {
        "waviness": ("length", NON_NEGATIVE),
        "waviness_orders": ("dimensionless", _at_least(2)),
        "roughness": ("length", NON_NEGATIVE),
        "correlation_length": ("length", POSITIVE),
        "ball_size_spread": ("length", NON_NEGATIVE),
    },
    TransferPath: {
        "n_modes": ("dimensionless", _at_least(0)),
        "f_min": ("frequency", POSITIVE),
        "f_max": ("frequency", POSITIVE),
        "damping_ratio": ("dimensionless", _Rule(lambda v: 0 < v < 1, "must be in (0, 1)")),
        "damping_spread": ("dimensionless", NON_NEGATIVE),
        "participation_spread": ("dimensionless", NON_NEGATIVE),
        "gain": ("dimensionless", NON_NEGATIVE),
        "cross_coupling": ("dimensionless", _Rule(lambda v: 0 <= v <= 1, "must be in [0, 1]")),
    },
    Motor: {
        "line_frequency": ("frequency", POSITIVE),
        "rotor_bars": ("dimensionless", _at_least(1)),
        "rated_torque": ("torque", POSITIVE),
        "rated_speed_drop": ("dimensionless", _between(0.0, 0.5, "[0, 0.5)")),
        "magnetic_pull": ("force", NON_NEGATIVE),
        "bar_pass_force": ("force", NON_NEGATIVE),
        "torque_ripple": ("dimensionless", _Rule(lambda v: 0 <= v <= 1, "must be in [0, 1]")),
        "position": ("length", NON_NEGATIVE),
    },
    Background: {"force_density": ("force density", NON_NEGATIVE)},
    Gear: {
        "n_teeth": ("dimensionless", _at_least(6)),
        "module": ("length", POSITIVE),
        "pressure_angle": ("angle", _Rule(lambda v: 0 < v < math.pi / 4, "must be in (0, 45) deg")),
        "face_width": ("length", POSITIVE),
        "position": ("length", NON_NEGATIVE),
        "addendum_coeff": ("dimensionless", POSITIVE),
        "dedendum_coeff": ("dimensionless", POSITIVE),
        "bore_diameter": ("length", NON_NEGATIVE),
        "mass": ("mass", POSITIVE),
        "inertia": ("inertia", POSITIVE),
        "eccentricity": ("length", NON_NEGATIVE),
    },
    GearMesh: {
        "backlash": ("length", NON_NEGATIVE),
        "damping_ratio": ("dimensionless", DAMPING_RATIO),
        "profile_error_rms": ("length", NON_NEGATIVE),
        "samples_per_mesh": ("dimensionless", _at_least(8)),
    },
    Pedestal: {
        "mass": ("mass", POSITIVE),
        "stiffness": ("stiffness", POSITIVE),
        "damping": ("damping", NON_NEGATIVE),
        "resonator_mass": ("mass", POSITIVE),
        "resonator_frequency": ("frequency", POSITIVE),
        "resonator_damping_ratio": ("dimensionless", DAMPING_RATIO),
    },
    Bearing: {
        "position": ("length", NON_NEGATIVE),
        "n_balls": ("dimensionless", _at_least(3)),
        "ball_diameter": ("length", POSITIVE),
        "pitch_diameter": ("length", POSITIVE),
        "contact_angle": ("angle", _between(0.0, math.pi / 2, "[0, 90) deg")),
        "n_rows": ("dimensionless", _at_least(1)),
        "radial_clearance": ("length", None),
        "hertz_constant": ("Hertz constant", POSITIVE),
        "inner_groove_conformity": ("dimensionless", CONFORMITY),
        "outer_groove_conformity": ("dimensionless", CONFORMITY),
        "damping": ("damping", NON_NEGATIVE),
        "row_stagger": ("dimensionless", _between(0.0, 1.0, "[0, 1)")),
        "slip": ("dimensionless", SLIP),
        "cage_slip": ("dimensionless", SLIP),
        "inner_ring_mass": ("mass", NON_NEGATIVE),
    },
    Rotor: {"inertia": ("inertia", POSITIVE)},
    TorsionalLink: {
        "stiffness": ("torsional stiffness", POSITIVE),
        "damping": ("torsional damping", NON_NEGATIVE),
    },
    Torsion: {
        "motor_stiffness": ("torsional stiffness", NON_NEGATIVE),
        "motor_damping": ("torsional damping", NON_NEGATIVE),
    },
    CasingMode: {
        "mass": ("mass", POSITIVE),
        "frequency": ("frequency", POSITIVE),
        "damping_ratio": ("dimensionless", DAMPING_RATIO),
        "direction": (None, DIRECTION),
    },
    Sensor: {
        "direction": (None, DIRECTION),
        "sensitivity": ("sensitivity", POSITIVE),
        "noise_floor": ("acceleration", NON_NEGATIVE),
        "mount_frequency": ("frequency", POSITIVE),
        "mount_damping_ratio": ("dimensionless", _Rule(lambda v: 0 < v < 1, "must be in (0, 1)")),
        "highpass": ("frequency", NON_NEGATIVE),
        "adc_bits": ("dimensionless", _Rule(lambda v: v == 0 or 8 <= v <= 32, "must be 0 (off) or in [8, 32]")),
        "adc_range": ("acceleration", POSITIVE),
    },
    CasingPads: {
        "vertical": ("stiffness", POSITIVE),
        "shear": ("stiffness", POSITIVE),
        "size": ("length", POSITIVE),
        "damping_ratio": ("dimensionless", DAMPING_RATIO),
    },
    CasingBore: {"x": ("length", POSITIVE), "y": ("length", POSITIVE), "radius": ("length", POSITIVE),
                 "boss_radius": ("length", POSITIVE)},
    CasingSensor: {"x": ("length", None), "y": ("length", None), "z": ("length", None),
                   "direction": (None, DIRECTION_3D)},
    FECasing: {
        "width": ("length", POSITIVE),
        "height": ("length", POSITIVE),
        "wall": ("length", POSITIVE),
        "base": ("length", POSITIVE),
        "flange": ("length", NON_NEGATIVE),
        "boss_length": ("length", NON_NEGATIVE),
        "rib_thickness": ("length", NON_NEGATIVE),
        "element_size": ("length", POSITIVE),
        "element_order": (None, _Rule(lambda v: v in (1, 2), "must be 1 or 2")),
        "n_modes": (None, _at_least(0)),
        "damping_ratio": ("dimensionless", DAMPING_RATIO),
        "frequency_scale": ("dimensionless", POSITIVE),
        "frequency_spread": ("dimensionless", _between(0.0, 0.5, "[0, 0.5)")),
        "boundary_stiffness_scale": ("dimensionless", POSITIVE),
        "impulse_response_f_max": ("frequency", POSITIVE),
    },
    FEShafts: {
        "element_length": ("length", POSITIVE),
        "n_modes": (None, _at_least(0)),
        "damping_ratio": ("dimensionless", DAMPING_RATIO),
    },
    Operating: {
        "speed_hz": ("frequency", POSITIVE),
        "load_nm": ("torque", NON_NEGATIVE),
        "radial_load_n": ("force", NON_NEGATIVE),
        "radial_load_position": ("length", NON_NEGATIVE),
        "fs_out": ("frequency", POSITIVE),
    },
}
LEAF_KEYS = ("value", "unit", "source")
_INVALID = object()  # a value that failed; its problem is already recorded
_QUANTITY = re.compile(r"(?P<number>[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)\s*(?P<unit>.*)")


# ---------------------------------------------------------------------------------------- public


def list_presets() -> list[str]:
    """Names of the machine presets shipped in this folder."""
    return sorted(p.stem for p in PRESET_DIR.glob("*.yaml"))


def load_machine(
    name_or_path: str = "unsw_spur_gearbox", overrides: dict[str, object] | Iterable[str] = ()
) -> Machine:
    """The validated machine of a preset name or YAML path, with dotted-path overrides applied.

    ``overrides`` is a dict ``{"bearings.de.n_balls": 9}`` or ``KEY=VALUE`` strings; values are SI
    numbers, strings with a unit (``"1800 rpm"``), integers, booleans, names, or ``none``.
    Raises :class:`MachineError` listing every problem.
    """
    return _load(name_or_path, overrides)[0]


def describe_machine(
    name_or_path: str = "unsw_spur_gearbox", overrides: dict[str, object] | Iterable[str] = ()
) -> list[tuple[str, object, str, str]]:
    """``(path, SI value, SI unit, source)`` of every parameter of the resolved machine."""
    machine, sources = _load(name_or_path, overrides)
    return [(path, value, unit, sources.get(path, "schema default")) for path, value, unit in _leaves(machine, "")]


def parse_quantity(text: str, dimension: str | None = None) -> float:
    """The SI value of ``"number [unit]"`` (``"7.12 mm"``, ``"1800 rpm"``, ``"0.5"`` is already SI).

    With ``dimension`` (a key of :data:`UNITS_BY_DIMENSION`) the unit must be of that dimension.
    Raises ``ValueError`` naming the problem.
    """
    match = _QUANTITY.fullmatch(text.strip())
    if match is None:
        raise _Bad(f"expected a number with an optional unit, got {text!r}")
    unit = match["unit"]
    return _to_si(_number(match["number"]), _factor(unit, dimension) if unit else 1.0)


def machine_to_dict(machine: Machine) -> dict:
    """The machine as JSON-able data in SI units (tuples become lists)."""
    return _plain_data(dataclasses.asdict(machine))


def machine_from_dict(data: dict) -> Machine:
    """The inverse of :func:`machine_to_dict`, validated like a preset (values are SI numbers)."""
    if not isinstance(data, dict):
        raise MachineError("machine: expected a mapping")
    return _build_and_check("machine dict", _as_overrides(data))[0]


# ------------------------------------------------------------------------------------ loading


class _Override(NamedTuple):
    """A value given in SI (or as ``"number unit"``) by an override rather than as a YAML leaf."""

    value: object


class _Bad(ValueError):
    """One problem with one value; the caller adds the path."""


@dataclasses.dataclass
class _Context:
    raw_materials: dict
    problems: list[str] = dataclasses.field(default_factory=list)
    sources: dict[str, str] = dataclasses.field(default_factory=dict)
    materials: dict[str, object] = dataclasses.field(default_factory=dict)

    def problem(self, path: str, reason: str) -> None:
        self.problems.append(f"{path or 'machine'}: {reason}")


class _Shape(NamedTuple):
    kind: str  # "scalar", "record" (dataclass), "named" (dict of dataclasses), "list" (tuple of them)
    type: type
    optional: bool = False


def _load(name_or_path: str, overrides) -> tuple[Machine, dict[str, str]]:
    raw = _read_yaml(name_or_path)
    casing = (raw.get("cms") or {}).get("casing") if isinstance(raw.get("cms"), dict) else None
    if isinstance(casing, dict) and isinstance(casing.get("matrices"), str):  # relative to the machine file
        casing["matrices"] = str(_yaml_file(name_or_path).parent / Path(casing["matrices"]).expanduser())
    return _build_and_check(f"machine {name_or_path!r}", raw, overrides)


def _build_and_check(label: str, raw: dict, overrides=()) -> tuple[Machine, dict[str, str]]:
    """The machine of a raw tree (and the source of each value by path), or MachineError with every problem."""
    raw_materials = raw.pop("materials", {})
    ctx = _Context(raw_materials if isinstance(raw_materials, dict) else {})
    if ctx.raw_materials is not raw_materials:
        ctx.problem("materials", "expected a mapping of material names to materials")
    for key, value in _override_items(overrides, ctx):
        _apply_override(raw, key, value, ctx)
    ctx.materials = {name: _record(Material, m, f"materials.{name}", ctx) for name, m in ctx.raw_materials.items()}
    machine = _record(Machine, raw, "", ctx)
    if not ctx.problems:
        ctx.problems = [p for check in _CHECKS for p in check(machine)]
    if ctx.problems:
        n = len(ctx.problems)
        raise MachineError(f"{label}: {n} problem{'s' * (n > 1)}:\n  " + "\n  ".join(ctx.problems))
    return machine, ctx.sources


def _yaml_file(name_or_path: str) -> Path:
    path = Path(name_or_path)
    if path.suffix not in (".yaml", ".yml") and path.parent == Path("."):
        if name_or_path not in list_presets():
            raise MachineError(
                f"unknown machine preset {name_or_path!r}; presets: {', '.join(list_presets())} "
                "(or give the path of a .yaml file)"
            )
        path = PRESET_DIR / f"{name_or_path}.yaml"
    return path.resolve()


def _read_yaml(name_or_path: str) -> dict:
    path = _yaml_file(name_or_path)
    try:
        raw = _parse_yaml(str(path), path.stat().st_mtime_ns)
    except OSError as e:
        raise MachineError(f"cannot read machine file {path}: {e.strerror}") from e
    except yaml.YAMLError as e:
        raise MachineError(f"{path}: invalid YAML: {e}") from e
    if not isinstance(raw, dict):
        raise MachineError(f"{path}: expected a mapping at the top level")
    return _unshare(raw)


@functools.lru_cache(maxsize=32)
def _parse_yaml(path: str, mtime_ns: int):
    """Parsed once per file version: a dataset build loads the same preset for every sample.
    Callers get a copy (:func:`_unshare`)."""
    return yaml.safe_load(Path(path).read_text(encoding="utf-8"))


def _unshare(node):
    """A copy without the shared sub-trees that YAML anchors create, so overrides stay local."""
    if isinstance(node, dict):
        return {k: _unshare(v) for k, v in node.items()}
    if isinstance(node, list):
        return [_unshare(v) for v in node]
    return node


def _as_overrides(node):
    """Plain SI data with every scalar marked as an override."""
    if isinstance(node, dict):
        return {k: _as_overrides(v) for k, v in node.items()}
    if isinstance(node, list):
        return [_as_overrides(v) for v in node]
    return _Override(node)


@functools.cache
def _hints(cls: type) -> dict[str, object]:
    return typing.get_type_hints(cls)


def _shape(hint) -> _Shape:
    origin, args = typing.get_origin(hint), typing.get_args(hint)
    if origin is dict:
        return _Shape("named", args[1])
    if origin is tuple:
        return _Shape("list", args[0])
    if dataclasses.is_dataclass(hint):
        return _Shape("record", hint)
    if origin in (types.UnionType, typing.Union):
        inner = next(a for a in args if a is not type(None))
        return _Shape("record" if dataclasses.is_dataclass(inner) else "scalar", inner, True)
    return _Shape("scalar", hint)


def _join(path: str, key: object) -> str:
    return f"{path}.{key}" if path else str(key)


def _record(cls: type, node, path: str, ctx: _Context):
    """Build dataclass ``cls`` from a raw mapping, recording every problem; _INVALID if any."""
    hints = _hints(cls)
    if not isinstance(node, dict):
        ctx.problem(path, f"expected a mapping with keys {', '.join(hints)}")
        return _INVALID
    for key in node:
        if key not in hints:
            ctx.problem(_join(path, key), f"unknown key; valid: {', '.join(hints)}")
    values, spec = {}, SPEC.get(cls, {})
    for f in dataclasses.fields(cls):
        if f.name in node:
            values[f.name] = _value(hints[f.name], node[f.name], _join(path, f.name), ctx, spec.get(f.name))
        elif f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING:
            ctx.problem(_join(path, f.name), "missing")
            values[f.name] = _INVALID
    if any(v is _INVALID for v in values.values()):
        return _INVALID
    return cls(**values)


def _value(hint, node, path: str, ctx: _Context, spec):
    shape = _shape(hint)
    if shape.kind == "scalar":
        return _scalar(node, shape, spec, path, ctx)
    if shape.kind == "record":
        name = node.value if isinstance(node, _Override) else node
        if shape.optional and name is None:
            return None
        if shape.type is Material and isinstance(name, str):
            return _material_reference(name, path, ctx)
        return _record(shape.type, node, path, ctx)
    if shape.kind == "named":
        if not isinstance(node, dict):
            ctx.problem(path, f"expected a mapping of names to {shape.type.__name__} entries")
            return _INVALID
        items = {str(k): _record(shape.type, v, _join(path, k), ctx) for k, v in node.items()}
        return _INVALID if _INVALID in items.values() else items
    if not isinstance(node, list):
        ctx.problem(path, f"expected a list of {shape.type.__name__} entries")
        return _INVALID
    items = tuple(_record(shape.type, v, _join(path, i), ctx) for i, v in enumerate(node))
    return _INVALID if _INVALID in items else items


def _material_reference(name: str, path: str, ctx: _Context):
    if name not in ctx.materials:
        ctx.problem(path, f"unknown material {name!r}; materials: {', '.join(ctx.materials) or 'none defined'}")
        return _INVALID
    for f in _hints(Material):
        ctx.sources[_join(path, f)] = ctx.sources.get(f"materials.{name}.{f}", "")
    return ctx.materials[name]


def _scalar(node, shape: _Shape, spec, path: str, ctx: _Context):
    dim, rule = spec or (None, None)
    try:
        if isinstance(node, _Override):
            value, source = _from_override(node.value, shape, dim), "override"
        elif isinstance(node, dict):
            value, source = _from_leaf(node, shape, dim)
        elif shape.type is float:
            raise _Bad(f"a physical quantity needs {{{', '.join(LEAF_KEYS)}}}")
        else:
            value, source = _typed(node, shape), ""
    except _Bad as e:
        ctx.problem(path, str(e))
        return _INVALID
    ctx.sources[path] = source
    if value is not None and rule is not None and not rule.test(value):
        ctx.problem(path, f"{rule.reason}, got {_format(value, dim)}")
        return _INVALID
    return value


def _from_leaf(node: dict, shape: _Shape, dim: str | None):
    unknown = [str(k) for k in node if k not in LEAF_KEYS]
    missing = [k for k in LEAF_KEYS if k not in node]
    if unknown or missing:
        detail = [f"unknown key {', '.join(unknown)}"] if unknown else []
        detail += [f"missing {', '.join(missing)}"] if missing else []
        raise _Bad(f"a value is {{{', '.join(LEAF_KEYS)}}}; {'; '.join(detail)}")
    source = node["source"]
    if not isinstance(source, str) or not source.strip():
        raise _Bad("source must be a non-empty string")
    factor = _factor(node["unit"], dim or "dimensionless")
    value = node["value"]
    if value is None:
        return _null(shape), source
    if shape.type is float:
        return _to_si(_number(value), factor), source
    return _typed(value, shape), source


def _from_override(value, shape: _Shape, dim: str | None):
    if value is None or (shape.type is not str and str(value).strip().lower() in ("none", "null")):
        return _null(shape)
    if shape.type is float and isinstance(value, str):
        return parse_quantity(value, dim)
    if shape.type is float:
        return _number(value)
    if isinstance(value, str) and shape.type is not str:
        return _parse_plain(value, shape.type)
    return _typed(value, shape)


def _null(shape: _Shape):
    if not shape.optional:
        raise _Bad("must not be null")
    return None


def _factor(unit, dim: str | None) -> float:
    """The factor to SI of ``unit``, which must be of dimension ``dim`` unless that is None."""
    if not isinstance(unit, str) or unit not in UNITS:
        raise _Bad(f"unknown unit {unit!r}; known: {', '.join(UNITS)}")
    unit_dim, factor = UNITS[unit]
    if dim is not None and unit_dim != dim:
        raise _Bad(f"unit {unit!r} is a {unit_dim}, expected a {dim} ({', '.join(UNITS_BY_DIMENSION[dim])})")
    return factor


def _to_si(number: float, factor: float) -> float:
    """``number * factor`` rounded to 15 digits, so that 7.12 mm reads 0.00712 and not 0.0071200000000000005."""
    return number if factor == 1.0 else float(f"{number * factor:.15g}")


def _number(value) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, str)):
        raise _Bad(f"expected a number, got {value!r}")
    try:
        number = float(value)  # strings too: YAML 1.1 reads 5e8 (no dot) as a string
    except ValueError:
        raise _Bad(f"expected a number, got {value!r}") from None
    if not math.isfinite(number):
        raise _Bad(f"must be finite, got {value!r}")
    return number


def _parse_plain(text: str, kind: type):
    if kind is bool:
        flags = {"true": True, "yes": True, "1": True, "false": False, "no": False, "0": False}
        if text.strip().lower() not in flags:
            raise _Bad(f"expected true or false, got {text!r}")
        return flags[text.strip().lower()]
    try:
        return int(text)
    except ValueError:
        raise _Bad(f"expected an integer, got {text!r}") from None


def _typed(value, shape: _Shape):
    kind = shape.type
    if kind is int and (isinstance(value, bool) or not isinstance(value, int)):
        raise _Bad(f"expected an integer, got {value!r}")
    if not isinstance(value, kind):
        raise _Bad(f"expected {'a string' if kind is str else 'true or false'}, got {value!r}")
    return value


def _format(value, dim: str | None) -> str:
    if not isinstance(value, float):
        return repr(value)
    return f"{value:g}" + (f" {SI_UNITS[dim]}" if dim not in (None, "dimensionless") else "")


# ----------------------------------------------------------------------------------- overrides


def _override_items(overrides, ctx: _Context) -> list[tuple[str, object]]:
    if isinstance(overrides, dict):
        return list(overrides.items())
    items = []
    overrides = [overrides] if isinstance(overrides, str) else overrides
    for item in overrides:
        if not isinstance(item, str) or "=" not in item:
            ctx.problem("overrides", f"expected KEY=VALUE, got {item!r}")
            continue
        key, _, value = item.partition("=")
        items.append((key.strip(), value.strip()))
    return items


def _apply_override(raw: dict, key: str, value, ctx: _Context) -> None:
    """Put ``_Override(value)`` at dotted path ``key`` of the raw tree, walking the dataclass types."""
    parts = key.split(".")
    node, hint, path = raw, Machine, ""
    if parts[0] == "materials" and len(parts) > 1:
        node, hint, path, parts = ctx.raw_materials, dict[str, Material], "materials", parts[1:]
    for i, part in enumerate(parts):
        shape = _shape(hint)
        if shape.kind == "scalar":
            ctx.problem(path, f"is a value; it has no key {part!r}")
            return
        if shape.kind == "record":
            valid = list(_hints(shape.type))
            child_hint = _hints(shape.type).get(part)
            slot = part
        else:
            valid = [str(k) for k in node] if shape.kind == "named" else [str(j) for j in range(len(node))]
            child_hint = shape.type
            slot = int(part) if shape.kind == "list" and part in valid else part
        if part not in valid or child_hint is None:
            ctx.problem(path, f"unknown key {part!r} in override {key!r}; valid: {', '.join(valid) or 'none'}")
            return
        path = _join(path, part)
        child_shape = _shape(child_hint)
        if i == len(parts) - 1:
            if child_shape.kind == "scalar" or (child_hint is Material and isinstance(value, str)):
                node[slot] = _Override(value)
            else:
                ctx.problem(path, f"is a group; override one of its keys, e.g. {key}.<key>")
            return
        child = _open(node, slot, child_shape, path, ctx)
        if child is None:
            return
        node, hint = child, child_hint


def _open(node, slot, shape: _Shape, path: str, ctx: _Context):
    """The raw child container at ``slot`` for descending into it; None (problem recorded) if impossible."""
    child = node[slot] if isinstance(node, list) else node.get(slot)
    if child is None and shape.kind == "record":
        child = node[slot] = {}
    if shape.type is Material and isinstance(child, str):
        if child not in ctx.raw_materials:
            ctx.problem(path, f"unknown material {child!r}")
            return None
        child = node[slot] = _unshare(ctx.raw_materials[child])
    if not isinstance(child, list if shape.kind == "list" else dict):
        ctx.problem(path, "cannot override inside it: it is not a mapping" + " or list" * (shape.kind == "list"))
        return None
    return child


# ------------------------------------------------------------------------------ cross-checks


def _check_shafts(m: Machine) -> list[str]:
    out = []
    for name in m.shafts:
        n = sum(b.shaft == name for b in m.bearings.values())
        if n not in (0, 2):
            out.append(f"shafts.{name}: has {n} bearing(s); a shaft with bearings needs exactly two")
    for group, parts in (("bearings", m.bearings), ("gears", m.gears)):
        for name, part in parts.items():
            shaft = m.shafts.get(part.shaft)
            if shaft is None:
                out.append(f"{group}.{name}.shaft: unknown shaft {part.shaft!r}; shafts: {', '.join(m.shafts)}")
            elif part.position > shaft.length:
                out.append(
                    f"{group}.{name}.position: {part.position:g} m lies beyond shaft "
                    f"{part.shaft!r} (length {shaft.length:g} m)"
                )
    return out


def _check_positions(m: Machine) -> list[str]:
    """Where forces and masses act along a shaft lies on the shaft."""
    out = []
    for name, s in m.shafts.items():
        for field in ("rotor_position", "unbalance_position", "misalignment_position"):
            pos = getattr(s, field)
            if pos is not None and pos > s.length:
                out.append(f"shafts.{name}.{field}: {pos:g} m lies beyond the shaft (length {s.length:g} m)")
    longest = max((s.length for s in m.shafts.values()), default=0.0)
    if m.motor is not None and m.motor.position is not None and m.motor.position > longest:
        out.append(f"motor.position: {m.motor.position:g} m lies beyond every shaft (longest {longest:g} m)")
    return out


def _check_bearings(m: Machine) -> list[str]:
    out = []
    for name, b in m.bearings.items():
        if b.ball_diameter >= b.pitch_diameter:
            out.append(f"bearings.{name}.ball_diameter: must be smaller than pitch_diameter ({b.pitch_diameter:g} m)")
        if b.radial_clearance >= b.ball_diameter:
            out.append(f"bearings.{name}.radial_clearance: must be smaller than ball_diameter ({b.ball_diameter:g} m)")
        if b.radial_clearance <= -1e-3 * b.ball_diameter:
            out.append(f"bearings.{name}.radial_clearance: a preload (negative clearance) must stay below "
                       f"0.1 % of the ball diameter ({1e-3 * b.ball_diameter:g} m)")
    return out


def _check_gears(m: Machine) -> list[str]:
    out = []
    for name, g in m.gears.items():
        root = g.module * (g.n_teeth - 2.0 * g.dedendum_coeff)
        if g.bore_diameter >= root:
            out.append(f"gears.{name}.bore_diameter: must be smaller than the root diameter ({root:g} m)")
        if name in m.torsion.rotors:
            out.append(f"torsion.rotors.{name}: a gear is already a rotor of that name; rename one")
    for i, mesh in enumerate(m.meshes):
        missing = [f"meshes.{i}.{end}: unknown gear {getattr(mesh, end)!r}; gears: {', '.join(m.gears) or 'none'}"
                   for end in ("driver", "driven") if getattr(mesh, end) not in m.gears]
        if missing:
            out += missing
            continue
        a, b = m.gears[mesh.driver], m.gears[mesh.driven]
        if a.shaft == b.shaft:
            out.append(f"meshes.{i}: driver and driven are both on shaft {a.shaft!r}")
        if not math.isclose(a.module, b.module) or not math.isclose(a.pressure_angle, b.pressure_angle):
            out.append(f"meshes.{i}: {mesh.driver} and {mesh.driven} need equal module and pressure angle")
    return out


def _check_torsion(m: Machine) -> list[str]:
    t = m.torsion
    names = set(t.rotors) | set(m.gears)
    out = [f"torsion.{end}: unknown rotor {getattr(t, end)!r}; rotors: {', '.join(t.rotors)}"
           for end in ("motor", "load") if getattr(t, end) not in t.rotors]
    edges = [(mesh.driver, mesh.driven) for mesh in m.meshes]
    for i, link in enumerate(t.links):
        bad = [end for end in ("a", "b") if getattr(link, end) not in names]
        out += [f"torsion.links.{i}.{end}: {getattr(link, end)!r} is neither a rotor nor a gear" for end in bad]
        if not bad:
            edges.append((link.a, link.b))
    if t.motor in t.rotors:
        reached, frontier = {t.motor}, [t.motor]
        while frontier:
            here = frontier.pop()
            for a, b in edges:
                for near, far in ((a, b), (b, a)):
                    if near == here and far not in reached:
                        reached.add(far)
                        frontier.append(far)
        if names - reached:
            out.append(f"torsion: {', '.join(sorted(names - reached))} not connected to the motor rotor {t.motor!r}")
    return out


def _check_sensors(m: Machine) -> list[str]:
    out = [] if m.sensors else ["sensors: at least one sensor is needed"]
    casing_dirs = [mode.direction for mode in m.casing.modes]
    for i, d in enumerate(casing_dirs):
        if d in casing_dirs[:i]:
            out.append(f"casing.modes.{i}.direction: a second mode in direction {d!r}; at most one per direction")
    for name, s in m.sensors.items():
        part, _, point = s.node.partition(".")
        if s.node == "casing":
            if s.direction not in casing_dirs:
                out.append(f"sensors.{name}.direction: no casing mode in direction {s.direction!r}")
        elif not ((part in m.bearings and point in ("resonator", "pedestal", "shaft"))
                  or (part in m.gears and point == "centre")):
            out.append(f"sensors.{name}.node: {s.node!r} is not <bearing>.resonator|pedestal|shaft, "
                       f"<gear>.centre or casing")
        elif point == "resonator" and s.direction != "y":
            out.append(f"sensors.{name}.direction: a resonator moves in y only")
        if s.path.n_modes and not s.path.f_min < s.path.f_max:
            out.append(f"sensors.{name}.path.f_min: {s.path.f_min:g} Hz must lie below f_max ({s.path.f_max:g} Hz)")
    return out


def _check_operating(m: Machine) -> list[str]:
    op = m.operating
    out = [] if m.tacho_shaft in m.shafts else [f"tacho_shaft: unknown shaft {m.tacho_shaft!r}"]
    first = next(iter(m.shafts.values()), None)
    if op.radial_load_position is not None and first is not None and op.radial_load_position > first.length:
        out.append(f"operating.radial_load_position: beyond the first shaft (length {first.length:g} m)")
    return out


def _check_cms(m: Machine) -> list[str]:
    """An imported casing needs its file and named sensor nodes; a built one its dimensions, a bore
    for every shaft with bearings at the gears' centre distance, the shafts' common bearing spacing
    and every sensor on it."""
    if m.cms is None:
        return []
    c = m.cms.casing
    out = [f"cms.casing.sensors: no position for sensor {s!r}" for s in m.sensors if s not in c.sensors]
    out += [f"cms.casing.sensors.{s}: {s!r} is not a sensor of the machine ({', '.join(m.sensors)})"
            for s in c.sensors if s not in m.sensors]
    if c.matrices is not None:
        if not Path(c.matrices).exists():
            out.append(f"cms.casing.matrices: no such file or directory {c.matrices!r}")
        out += [f"cms.casing.sensors.{s}.node: needed with imported matrices (a node name in them)"
                for s, p in c.sensors.items() if p.node is None]
        out += [f"cms.casing.sensors.{s}: a node of imported matrices has no x, y, z to give"
                for s, p in c.sensors.items() if p.node is not None and (p.x, p.y, p.z) != (None, None, None)]
        return out
    out += [f"cms.casing.{f}: needed to build the casing (or import it with cms.casing.matrices)"
            for f in ("width", "height", "wall", "base", "material") if getattr(c, f) is None]
    if any(getattr(c, f) is None for f in ("width", "height", "wall", "base")):
        return out
    lined = [s for s in m.shafts if any(b.shaft == s for b in m.bearings.values())]
    out += [f"cms.casing.bores.{s}: shaft {s!r} has no bearings" for s in c.bores if s not in lined]
    out += [f"cms.casing.bores: no bore for shaft {s!r}" for s in lined if s not in c.bores]
    spans = {s: sorted(b.position for b in m.bearings.values() if b.shaft == s) for s in lined}
    spacing = {s: p[-1] - p[0] for s, p in spans.items() if len(p) == 2}
    if spacing and max(spacing.values()) - min(spacing.values()) > 1e-6:
        out.append("cms.casing: the shafts' bearing spacings differ ("
                   + ", ".join(f"{s} {v:g} m" for s, v in spacing.items()) + "); the bearing walls are common")
    if spacing and min(spacing.values()) - c.boss_length + c.wall <= 2 * c.wall:
        out.append(f"cms.casing.wall: walls of {c.wall:g} m leave no room between bearing centres "
                   f"{min(spacing.values()):g} m apart")
    for s, bore in c.bores.items():
        if not bore.radius < bore.boss_radius:
            out.append(f"cms.casing.bores.{s}.boss_radius: must exceed the bore radius ({bore.radius:g} m)")
        if not (c.wall + bore.boss_radius < bore.x < c.width - c.wall - bore.boss_radius
                and c.base + bore.boss_radius < bore.y < c.height - c.wall - bore.boss_radius):
            out.append(f"cms.casing.bores.{s}: the boss at ({bore.x:g}, {bore.y:g}) m does not fit inside the walls")
    for i, mesh in enumerate(m.meshes):
        a, b = m.gears.get(mesh.driver), m.gears.get(mesh.driven)
        if a is None or b is None or a.shaft not in c.bores or b.shaft not in c.bores:
            continue
        ba, bb = c.bores[a.shaft], c.bores[b.shaft]
        centre = a.module * (a.n_teeth + b.n_teeth) / 2
        if abs(math.hypot(ba.x - bb.x, ba.y - bb.y) - centre) > 1e-4 or abs(ba.y - bb.y) > 1e-4:
            out.append(f"cms.casing.bores: shafts {a.shaft!r} and {b.shaft!r} must lie side by side (equal y) at the "
                       f"centre distance {centre:g} m of meshes.{i} (the line of action is along y)")
    depth = (min(spacing.values()) if spacing else 0.0) - c.boss_length + c.wall
    for s, p in c.sensors.items():
        if p.node is not None:
            out.append(f"cms.casing.sensors.{s}.node: only for imported matrices (cms.casing.matrices); "
                       "on the built casing give x, y and z")
            continue
        if None in (p.x, p.y, p.z):
            out.append(f"cms.casing.sensors.{s}: needs x, y and z on the built casing")
            continue
        inside = (-c.flange <= p.x <= c.width + c.flange and 0 <= p.y <= c.height
                  and -max(c.flange, c.boss_length) <= p.z <= depth + max(c.flange, c.boss_length))
        if not inside:
            out.append(f"cms.casing.sensors.{s}: ({p.x:g}, {p.y:g}, {p.z:g}) m lies outside the casing")
    return out


_CHECKS = (_check_shafts, _check_positions, _check_bearings, _check_gears, _check_torsion, _check_sensors, _check_operating, _check_cms)


# ------------------------------------------------------------------------------------ output


def _leaves(obj, path: str) -> Iterator[tuple[str, object, str]]:
    for f in dataclasses.fields(obj):
        value, here = getattr(obj, f.name), _join(path, f.name)
        if dataclasses.is_dataclass(value):
            yield from _leaves(value, here)
        elif isinstance(value, (dict, tuple)):
            for key, item in (value.items() if isinstance(value, dict) else enumerate(value)):
                yield from _leaves(item, _join(here, key))
        else:
            dim = SPEC.get(type(obj), {}).get(f.name, (None, None))[0]
            yield here, value, SI_UNITS[dim] if dim else ""


def _plain_data(x):
    if isinstance(x, dict):
        return {k: _plain_data(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_plain_data(v) for v in x]
    return x
