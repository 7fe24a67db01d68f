"""The physical and consistency checks of a parsed manifest: what the simulator and the machine's own
rules say about every value the manifest can produce. Frequencies against the output rate, each
class's fault by the physics' fault rules and the randomized machine by the machine's rules, both at
the low and at the high end of every distribution (each rule bounds a value from one side, so the ends
are the extremes), then the drawn plan: the first sample of each class simulates, a held-out split
selects something but not a whole class. Each check takes parsed values, not YAML, and returns its
problems as ``(field path, reason)`` pairs in the order found; the parser records them."""
from __future__ import annotations

import re

import numpy as np

from ...machines.load import MachineError, load_machine
from ...sim import bearing as brg
from ...sim.gear_mesh import fault_problems as gear_fault_problems
from ..sampling import _layout, draw_values, plan, sample, slots
from .errors import machine_lines
from .fields import FIELD_OF
from .values import num

_LPM_ONLY = re.compile(r"casing\.|bearings\.[^.]+\.pedestal\.|sensors\.[^.]+\.(node|direction)$")


def frequency_problems(machine, conditions, fs_out: float) -> list[tuple[str, str]]:
    """Requested frequencies against the output rate: gear mesh frequencies at the highest speed
    must lie in the anti-alias passband."""
    from ...sim.lpm import line_ratios
    from ...sim.simulate import Settings

    top = conditions.top_speed_hz
    try:
        ratios = line_ratios(machine)
    except ValueError:
        return []
    limit = Settings().passband * fs_out
    out = []
    for m in machine.meshes:
        g = machine.gears[m.driver]
        f_mesh = g.n_teeth * ratios[g.shaft] * top
        if f_mesh >= limit:
            out.append(("signal.fs_out", f"{fs_out:g} Hz is too low for the {m.driver}/{m.driven} mesh frequency "
                                         f"{f_mesh:g} Hz at speed up to {top:g} Hz (it must lie below "
                                         f"{Settings().passband:g} fs_out = {limit:g} Hz, the anti-alias "
                                         f"passband); note that operating_conditions.speed_hz is in Hz, not rpm"))
    return out


def nyquist_problems(path: str, top: float, fs_out: float, what: str = "") -> list[tuple[str, str]]:
    """``top`` (Hz), the highest frequency ``path`` can add, against the output rate."""
    if top >= 0.5 * fs_out:
        return [("signal.fs_out", f"{fs_out:g} Hz is too low for {path} {what}up to {top:g} Hz (it must "
                                  f"lie below 0.5 fs_out = {0.5 * fs_out:g} Hz)")]
    return []


def class_fault_problems(spec, path: str, machine) -> list[tuple[str, str]]:
    """The physics' rules of a fault (:func:`datagen.sim.bearing.fault_problems`,
    :func:`datagen.sim.gear_mesh.fault_problems`) on the class's fault ``spec`` (a
    :class:`~.model.FaultSpec` at ``path``) with every field at the low, then at the high end of its
    distribution, on each bearing or gear it may be on."""
    part = spec.component
    names = spec.fields[part].outcomes()
    rule, parts = ((brg.fault_problems, machine.bearings) if part == "bearing" else
                   (gear_fault_problems, machine.gears))
    out = []
    for name in names:
        on = f" on {part} {name}" if len(names) > 1 else ""
        for end, pick in (("low", 0), ("high", 1)):
            values = {k: name if k == part else d.support()[pick] for k, d in spec.fields.items()}
            for line in rule(spec.build(values), parts[name]):
                attr, _, reason = line.partition(": ")
                field = FIELD_OF.get(attr, attr)
                dist = spec.fields.get(field)
                ranged = dist is not None and dist.outcomes() != (dist.support()[0],)
                problem = (f"{path}.{field}", reason + (f" (at the {end} end of {dist}{on})" if ranged else on))
                if problem not in out:
                    out.append(problem)
    return out


def randomized_problems(items, machine_path: str, base: dict, fidelity: str,
                        virtual_sensor: str) -> list[tuple[str, str]]:
    """Load the machine at ``machine_path`` with the overrides ``base`` and every randomized parameter
    (``items``, :class:`~.model.Randomized`) at the low, then at the high end of its support (the
    machine's rules are ranges, so the ends are the extremes). With fidelity cms, a parameter may not
    change the finite-element casing or its reduction, computed once."""
    out = _cms_randomized_problems(items, machine_path, base, virtual_sensor) if fidelity == "cms" else []
    by_path = {r.path: r for r in items}
    reported = set()
    for end, pick in (("low", 0), ("high", 1)):
        values = {r.path: r.dist.support()[pick] for r in items}
        try:
            load_machine(machine_path, {**base, **values})
        except MachineError as e:
            for line in machine_lines(e):
                path = line.partition(": ")[0]
                owner = by_path.get(path) or next((r for p, r in by_path.items() if p in line), None)
                if owner is None:
                    where, why = "randomize", f"with every randomized parameter at its {end} end: {line}"
                else:
                    where = f"randomize.{owner.pattern}"
                    why = f"at the {end} end of {owner.dist} ({owner.path} = {num(values[owner.path])}): {line}"
                if (where, line) not in reported:
                    reported.add((where, line))
                    out.append((where, why))
    return out


def _cms_randomized_problems(items, machine_path: str, base: dict, virtual_sensor: str) -> list[tuple[str, str]]:
    """No randomized parameter may be one the cms model does not use, or one its cached
    reduction depends on."""
    from ...sim.cms import reduction_key

    out = []
    for r in items:
        if _LPM_ONLY.match(r.path):
            out.append((f"randomize.{r.pattern}", f"{r.path} belongs to the lumped model's casing, pedestals "
                        "or sensor nodes, which fidelity cms replaces; it would not vary anything"))
            continue
        try:
            low, high = (load_machine(machine_path, {**base, r.path: r.dist.support()[k]}) for k in (0, 1))
        except MachineError:
            continue  # reported by randomized_problems
        if low.cms is not None and reduction_key(low, virtual_sensor) != reduction_key(high, virtual_sensor):
            out.append((f"randomize.{r.pattern}", f"{r.path} changes the finite-element casing or its reduction, "
                        "computed once and cached (minutes each): randomize the reduced model instead "
                        "(cms.casing.frequency_scale, frequency_spread, boundary_stiffness_scale, damping_ratio)"))
    return out


def plan_problems(manifest) -> list[tuple[str, str]]:
    """Checks that need the drawn samples of ``manifest`` (a :class:`~.model.Manifest`): held-out
    conditions, and the first sample of each class against the simulator's own scenario check."""
    from ...sim.simulate import check_scenario

    out = []
    lay = _layout(manifest)
    first = {}
    for i, c in enumerate(lay.cls):
        first.setdefault(int(c), i)
    for c, i in sorted(first.items()):
        spec = sample(manifest, i)
        try:  # the randomized machine parameters were checked at their extremes already
            check_scenario(manifest.nominal_machine, spec.scenario)
        except ValueError as e:
            out.append((f"classes[{c}]", f"its first sample ({spec.sample_id}) does not simulate: {e}"))
    held = manifest.splits.held_out
    if held is None:
        return out
    specs = plan(manifest)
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
        out.append((f"{here}.field", f"no recording has a {held.field} (classes: "
                                     f"{', '.join(c.name for c in manifest.classes)})"))
        return out
    if sum(chosen.values()) == 0:
        key = "values" if held.values is not None else "range"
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
        out.append((f"{here}.{key}", f"selects no recording: {held.field} takes {drawn}{cont}"))
        return out
    everything = [n for n in have if have[n] and chosen[n] == have[n]]
    if everything:
        out.append((here, f"selects every recording of class{'es' * (len(everything) > 1)} "
                          f"{', '.join(everything)}: {'they' if len(everything) > 1 else 'it'} would never be "
                          f"seen in training"))
    return out
