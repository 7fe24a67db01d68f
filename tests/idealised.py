"""The presets without what makes them sound real (background, race surfaces, unbalance and the other
healthy-machine forces, gear runout, the transfer path and the accelerometer chain): the idealised
models of the seed papers, for tests of one mechanism at a time. The realism of the defaults has its
own tests (tests/test_realism_defaults.py)."""
from __future__ import annotations

import dataclasses

from datagen.machines.load import load_machine
from datagen.machines.schema import Background

BACKGROUND_OFF = {f"background.{f.name}": 0 for f in dataclasses.fields(Background)}  # every structural background


def ideal_overrides(name: str) -> dict:
    m = load_machine(name)
    out = dict(BACKGROUND_OFF)
    for b in m.bearings:
        out.update({f"bearings.{b}.surface.{k}": 0 for k in ("waviness", "roughness", "ball_size_spread")})
        out[f"bearings.{b}.cage_slip"] = 0
    for s in m.shafts:
        out.update({f"shafts.{s}.unbalance": 0, f"shafts.{s}.misalignment_force": 0})
    out.update({f"gears.{g}.eccentricity": 0 for g in m.gears})
    if m.motor is not None:
        out.update({f"motor.{k}": 0 for k in ("magnetic_pull", "bar_pass_force", "torque_ripple", "rated_speed_drop")})
    for s in m.sensors:
        out.update({f"sensors.{s}.path.n_modes": 0, f"sensors.{s}.path.housing.n_modes": 0,
                    f"sensors.{s}.mount_frequency": None, f"sensors.{s}.highpass": 0})
    return out


def ideal_machine(name: str, overrides: dict | None = None):
    """Preset ``name`` idealised, then ``overrides``."""
    return load_machine(name, {**ideal_overrides(name), **(overrides or {})})
