"""The rules of a machine's values: per field, its dimension and bounds (:data:`SPEC`), and the rules
between a gear's fields. :mod:`datagen.machines.load` applies them to inputs, the physics to the
dataclasses it is given, so that both refuse the same machines."""
from __future__ import annotations

import math
import numbers
from collections.abc import Callable
from dataclasses import fields, is_dataclass
from typing import NamedTuple

from ..units import format_si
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
    HousingModes,
    Material,
    Motor,
    Operating,
    PathMode,
    Pedestal,
    Rotor,
    Sensor,
    Shaft,
    Surface,
    Torsion,
    TorsionalLink,
    TransferPath,
)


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
        "ovality": ("length", NON_NEGATIVE),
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
    HousingModes: {
        "n_modes": ("dimensionless", _at_least(0)),
        "f_min": ("frequency", POSITIVE),
        "f_max": ("frequency", POSITIVE),
        "density_exponent": ("dimensionless", _between(0.0, 3.0, "[0, 3)")),
        "modal_mass": ("mass", POSITIVE),
        "mass_spread": ("dimensionless", NON_NEGATIVE),
        "damping_ratio": ("dimensionless", _Rule(lambda v: 0 < v < 1, "must be in (0, 1)")),
        "damping_spread": ("dimensionless", NON_NEGATIVE),
        "force_density": ("force density", NON_NEGATIVE),
    },
    PathMode: {
        "frequency": ("frequency", POSITIVE),
        "damping_ratio": ("dimensionless", _Rule(lambda v: 0 < v < 1, "must be in (0, 1)")),
        "participation": ("dimensionless", NON_NEGATIVE),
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
    Background: {"force_density": ("force density", NON_NEGATIVE),
                 "frame_force_density": ("force density", NON_NEGATIVE),
                 "impact_rate": ("frequency", NON_NEGATIVE),
                 "impact_impulse": ("impulse", NON_NEGATIVE)},
    Gear: {
        "n_teeth": ("dimensionless", _at_least(6)),
        "module": ("length", POSITIVE),
        "pressure_angle": ("angle", _Rule(lambda v: 0 < v < math.pi / 4, "must be in (0, 45) deg")),
        "face_width": ("length", POSITIVE),
        "position": ("length", NON_NEGATIVE),
        "addendum_coeff": ("dimensionless", POSITIVE),
        "dedendum_coeff": ("dimensionless", POSITIVE),
        "bore_diameter": ("length", POSITIVE),  # the tooth foundation's hub ratio is r_root / r_bore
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


def rule_problem(rule: _Rule | None, value, dimension: str | None) -> str | None:
    """The reason ``value`` breaks ``rule`` (None if it keeps it, or is None)."""
    if value is None or rule is None or rule.test(value):
        return None
    return f"{rule.reason}, got {format_si(value, dimension)}"


def field_problems(obj, path: str) -> list[str]:
    """``"<path>.<field>: <reason>"`` for every field of dataclass ``obj`` (and of the dataclasses in
    it) that breaks its rule in :data:`SPEC`."""
    out = []
    spec = SPEC.get(type(obj), {})
    for f in fields(obj):
        value = getattr(obj, f.name)
        if is_dataclass(value):
            out += field_problems(value, f"{path}.{f.name}")
        else:
            dimension, rule = spec.get(f.name, (None, None))
            reason = rule_problem(rule, value, dimension)
            if reason is not None:
                out.append(f"{path}.{f.name}: {reason}")
    return out


def bearing_problems(bearing: Bearing, path: str) -> list[str]:
    """The rules between the fields of ``bearing``: balls smaller than the pitch circle, a clearance
    smaller than a ball, and a preload (negative clearance) below 0.1 % of the ball diameter."""
    out = []
    d = bearing.ball_diameter
    if d >= bearing.pitch_diameter:
        out.append(f"{path}.ball_diameter: must be smaller than pitch_diameter ({bearing.pitch_diameter:g} m)")
    if bearing.radial_clearance >= d:
        out.append(f"{path}.radial_clearance: must be smaller than ball_diameter ({d:g} m)")
    if bearing.radial_clearance <= -1e-3 * d:
        out.append(f"{path}.radial_clearance: a preload (negative clearance) must stay below "
                   f"0.1 % of the ball diameter ({1e-3 * d:g} m)")
    return out


def gear_problems(gear: Gear, path: str) -> list[str]:
    """The rules between the fields of ``gear``: an integer number of teeth, a dedendum deeper than the
    addendum (a tip clearance), and a bore inside the root circle."""
    out = []
    if not isinstance(gear.n_teeth, numbers.Integral):
        out.append(f"{path}.n_teeth: expected an integer, got {gear.n_teeth!r}")
    if not gear.addendum_coeff < gear.dedendum_coeff:
        out.append(f"{path}.dedendum_coeff: must exceed addendum_coeff ({gear.addendum_coeff:g}), "
                   f"got {gear.dedendum_coeff:g}")
    root = gear.module * (gear.n_teeth - 2.0 * gear.dedendum_coeff)
    if gear.bore_diameter >= root:
        out.append(f"{path}.bore_diameter: must be smaller than the root diameter ({root:g} m)")
    return out
