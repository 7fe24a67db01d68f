"""Units of the inputs (machine presets, overrides, manifests) and their factors to SI."""
from __future__ import annotations

import math
import re

STANDARD_GRAVITY = 9.80665  # m/s^2, for mV/g

# Multiplicative factors to SI; the SI unit comes first in each dimension.
UNITS_BY_DIMENSION: dict[str, dict[str, float]] = {
    "length": {"m": 1.0, "mm": 1e-3, "um": 1e-6, "µm": 1e-6, "in": 0.0254},
    "mass": {"kg": 1.0, "g": 1e-3},
    "force": {"N": 1.0, "kN": 1e3},
    "force density": {"N/sqrt(Hz)": 1.0},
    "impulse": {"N*s": 1.0, "N*ms": 1e-3},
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
_QUANTITY = re.compile(r"(?P<number>[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)\s*(?P<unit>.*)")


class ValueProblem(ValueError):
    """One problem with one value; the caller adds its path."""


def parse_quantity(text: str, dimension: str | None = None) -> float:
    """The SI value of ``"number [unit]"`` (``"0.5"`` is already SI).

    With ``dimension`` (a key of :data:`UNITS_BY_DIMENSION`) the unit must be of that dimension.
    Raises :class:`ValueProblem` naming the problem.

    >>> parse_quantity("7.12 mm"), parse_quantity("1800 rpm"), parse_quantity("0.5")
    (0.00712, 30.0, 0.5)
    """
    match = _QUANTITY.fullmatch(text.strip())
    if match is None:
        raise ValueProblem(f"expected a number with an optional unit, got {text!r}")
    unit = match["unit"]
    return to_si(as_number(match["number"]), unit_factor(unit, dimension) if unit else 1.0)


def unit_factor(unit, dimension: str | None) -> float:
    """The factor to SI of ``unit``, which must be of ``dimension`` unless that is None."""
    if not isinstance(unit, str) or unit not in UNITS:
        raise ValueProblem(f"unknown unit {unit!r}; known: {', '.join(UNITS)}")
    unit_dim, f = UNITS[unit]
    if dimension is not None and unit_dim != dimension:
        raise ValueProblem(f"unit {unit!r} is a {unit_dim}, expected a {dimension} "
                           f"({', '.join(UNITS_BY_DIMENSION[dimension])})")
    return f


def to_si(value: float, f: float) -> float:
    """``value * f`` rounded to 15 digits, so that 7.12 mm reads 0.00712 and not 0.0071200000000000005."""
    return value if f == 1.0 else float(f"{value * f:.15g}")


def as_number(value) -> float:
    """A finite float from a number or its text (YAML 1.1 reads 5e8, without a dot, as a string)."""
    if isinstance(value, bool) or not isinstance(value, (int, float, str)):
        raise ValueProblem(f"expected a number, got {value!r}")
    try:
        out = float(value)
    except ValueError:
        raise ValueProblem(f"expected a number, got {value!r}") from None
    if not math.isfinite(out):
        raise ValueProblem(f"must be finite, got {value!r}")
    return out


def dimension_of(si_unit: str) -> str | None:
    """The dimension whose SI unit is ``si_unit``, None if none."""
    return next((dim for dim, unit in SI_UNITS.items() if unit == si_unit), None)


def format_si(value, dimension: str | None) -> str:
    """A value as messages show it: floats with their SI unit, anything else as its repr."""
    if not isinstance(value, float):
        return repr(value)
    return f"{value:g}" + (f" {SI_UNITS[dimension]}" if dimension not in (None, "dimensionless") else "")
