"""The manifest's fields: how a value is read (:class:`FieldType`: integer, real or name, the unit
strings it accepts and the factor from its manifest unit to SI), the fault fields of each fault type
(manifest name, dataclass attribute and unit) and the fields a held-out split may select on. The
parser reads values by these tables, the model converts drawn values by them."""
from __future__ import annotations

import math
from dataclasses import dataclass

DEG = math.pi / 180.0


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
FIELD_OF = {attr: name for name, (attr, _) in {**BEARING_FIELDS, **GEAR_FIELDS}.items()}  # attribute -> field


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
