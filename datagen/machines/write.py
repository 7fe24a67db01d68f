"""A machine as a YAML file that :func:`datagen.machines.load.load_machine` reads back to the same
machine: every quantity a leaf ``{value, unit, source}`` in SI units, materials inline, values left
at their defaults written too (with their source), fields that are ``None`` by default left out."""
from __future__ import annotations

import dataclasses

import yaml

from ..units import SI_UNITS
from .rules import SPEC
from .schema import Machine


def machine_yaml(machine: Machine, sources: dict[str, str], header: str = "") -> str:
    """The YAML text of ``machine``; ``sources`` maps dotted paths (as ``datagen machines show`` lists
    them) to the source written with each value (missing: ``schema default``); ``header`` becomes
    comment lines at the top."""
    tree = _node(machine, "", sources)
    comments = "".join(f"# {line}".rstrip() + "\n" for line in header.splitlines())
    return comments + yaml.dump(tree, Dumper=_Dumper, sort_keys=False, allow_unicode=True, width=1000)


class _Leaf(dict):
    """A ``{value, unit, source}`` leaf, written on one line as the presets write it."""


class _Dumper(yaml.SafeDumper):
    pass


_Dumper.add_representer(_Leaf, lambda dumper, leaf: dumper.represent_mapping("tag:yaml.org,2002:map", leaf,
                                                                            flow_style=True))


def _node(obj, path: str, sources: dict[str, str]):
    if dataclasses.is_dataclass(obj):
        spec = SPEC.get(type(obj), {})
        out = {}
        for f in dataclasses.fields(obj):
            value, here = getattr(obj, f.name), f"{path}.{f.name}" if path else f.name
            dim = spec.get(f.name, (None, None))[0]
            if value is None and dim is None:
                continue  # an optional name or group: its default
            if dim is not None and not isinstance(value, (bool, str)):
                out[f.name] = _Leaf(value=value, unit=SI_UNITS[dim], source=sources.get(here) or "schema default")
            else:
                out[f.name] = _node(value, here, sources)
        return out
    if isinstance(obj, dict):
        return {k: _node(v, f"{path}.{k}", sources) for k, v in obj.items()}
    if isinstance(obj, tuple):
        return [_node(v, f"{path}.{i}", sources) for i, v in enumerate(obj)]
    return obj
