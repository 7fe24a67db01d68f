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
import types
import typing
from collections.abc import Iterable, Iterator
from pathlib import Path
from typing import NamedTuple

from ..inputs import Problems, YAMLProblem, did_you_mean, read_yaml, report, unknown_key
from ..units import SI_UNITS, ValueProblem, as_number, parse_quantity, to_si, unit_factor
from .rules import SPEC, bearing_problems, gear_problems, rule_problem
from .schema import Machine, Material

PRESET_DIR = Path(__file__).parent


class MachineError(ValueError):
    """An invalid machine file or override; the message lists every problem as ``path: reason``."""


LEAF_KEYS = ("value", "unit", "source")
_INVALID = object()  # a value that failed; its problem is already recorded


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


def machine_from_dict(data: dict) -> Machine:
    """The inverse of :func:`~datagen.machines.schema.machine_to_dict`, validated like a preset (SI values)."""
    if not isinstance(data, dict):
        raise MachineError("machine: expected a mapping")
    return _build_and_check("machine dict", _as_overrides(data))[0]


# ------------------------------------------------------------------------------------ loading


class _Override(NamedTuple):
    """A value given in SI (or as ``"number unit"``) by an override rather than as a YAML leaf."""

    value: object


@dataclasses.dataclass
class _Context:
    raw_materials: dict
    problems: Problems = dataclasses.field(default_factory=lambda: Problems("machine"))
    sources: dict[str, str] = dataclasses.field(default_factory=dict)
    materials: dict[str, object] = dataclasses.field(default_factory=dict)

    def problem(self, path: str, reason: str) -> None:
        self.problems.add(path, reason)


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
        ctx.problems.extend(p for check in _CHECKS for p in check(machine))
    if ctx.problems:
        raise MachineError(report(label, ctx.problems))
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
    except YAMLProblem as e:
        raise MachineError(f"{path}: {e}") from None
    if not isinstance(raw, dict):
        raise MachineError(f"{path}: expected a mapping at the top level")
    return _unshare(raw)


@functools.lru_cache(maxsize=32)
def _parse_yaml(path: str, mtime_ns: int):
    """Parsed once per file version: a dataset build loads the same preset for every sample.
    Callers get a copy (:func:`_unshare`)."""
    return read_yaml(Path(path).read_text(encoding="utf-8"))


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
            ctx.problem(_join(path, key), unknown_key(key, list(hints)))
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
            raise ValueProblem(f"a physical quantity needs {{{', '.join(LEAF_KEYS)}}}")
        else:
            value, source = _typed(node, shape), ""
    except ValueProblem as e:
        ctx.problem(path, str(e))
        return _INVALID
    ctx.sources[path] = source
    reason = rule_problem(rule, value, dim)
    if reason is not None:
        ctx.problem(path, reason)
        return _INVALID
    return value


def _from_leaf(node: dict, shape: _Shape, dim: str | None):
    unknown = [str(k) for k in node if k not in LEAF_KEYS]
    missing = [k for k in LEAF_KEYS if k not in node]
    if unknown or missing:
        detail = [f"unknown key {', '.join(unknown)}"] if unknown else []
        detail += [f"missing {', '.join(missing)}"] if missing else []
        raise ValueProblem(f"a value is {{{', '.join(LEAF_KEYS)}}}; {'; '.join(detail)}")
    source = node["source"]
    if not isinstance(source, str) or not source.strip():
        raise ValueProblem("source must be a non-empty string")
    factor = unit_factor(node["unit"], dim or "dimensionless")
    value = node["value"]
    if value is None:
        return _null(shape), source
    if shape.type is float:
        return to_si(as_number(value), factor), source
    return _typed(value, shape), source


def _from_override(value, shape: _Shape, dim: str | None):
    if value is None or (shape.type is not str and str(value).strip().lower() in ("none", "null")):
        return _null(shape)
    if shape.type is float and isinstance(value, str):
        return parse_quantity(value, dim)
    if shape.type is float:
        return as_number(value)
    if isinstance(value, str) and shape.type is not str:
        return _parse_plain(value, shape.type)
    return _typed(value, shape)


def _null(shape: _Shape):
    if not shape.optional:
        raise ValueProblem("must not be null")
    return None


def _parse_plain(text: str, kind: type):
    if kind is bool:
        flags = {"true": True, "yes": True, "1": True, "false": False, "no": False, "0": False}
        if text.strip().lower() not in flags:
            raise ValueProblem(f"expected true or false, got {text!r}")
        return flags[text.strip().lower()]
    try:
        return int(text)
    except ValueError:
        raise ValueProblem(f"expected an integer, got {text!r}") from None


def _typed(value, shape: _Shape):
    kind = shape.type
    if kind is int and (isinstance(value, bool) or not isinstance(value, int)):
        raise ValueProblem(f"expected an integer, got {value!r}")
    if not isinstance(value, kind):
        raise ValueProblem(f"expected {'a string' if kind is str else 'true or false'}, got {value!r}")
    return value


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
            ctx.problem(path, f"unknown key {part!r} in override {key!r}; {did_you_mean(part, valid)}"
                              f"(valid: {', '.join(valid) or 'none'})")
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
    return [p for name, b in m.bearings.items() for p in bearing_problems(b, f"bearings.{name}")]


def _check_gears(m: Machine) -> list[str]:
    out = []
    for name, g in m.gears.items():
        out += gear_problems(g, f"gears.{name}")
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
        housing = s.path.housing
        if housing.n_modes and not housing.f_min < housing.f_max:
            out.append(f"sensors.{name}.path.housing.f_min: {housing.f_min:g} Hz must lie below f_max "
                       f"({housing.f_max:g} Hz)")
        if housing.n_modes and part not in m.bearings:
            out.append(f"sensors.{name}.path.housing.n_modes: housing modes are driven by a bearing pedestal's "
                       f"force, and {s.node!r} is not a bearing's node")
        if housing.force_density and not housing.n_modes:
            out.append(f"sensors.{name}.path.housing.force_density: drives the housing's modes, and n_modes is 0")
        out += [f"sensors.{name}.path.modes.{i}.frequency: {mode.frequency:g} Hz must lie below the output Nyquist "
                f"frequency ({m.operating.fs_out / 2:g} Hz)" for i, mode in enumerate(s.path.modes)
                if not mode.frequency < m.operating.fs_out / 2]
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
