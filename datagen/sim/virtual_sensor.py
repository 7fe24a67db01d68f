"""Virtual sensors: how the simulator forms each sensor's acceleration at ``fs_out`` from the
integration, one approach per class (docs/cms.md, "Virtual sensors"), chosen once per recording by
``datagen.sim.simulate._virtual_sensor``.

A :class:`VirtualSensor` tells the compiled loop what to record: ``rows``, the accelerations (the
first ``n_sensors`` rows those of the sensors' nodes), ``velocities``, velocities recorded after
them, and ``needs_forces``, whether it reads each block's nonlinear forces. ``push`` takes each
integrated block, ``finish`` gives the signals.

* :class:`Recovery` (Approach A, and the lumped model's sensors): the acceleration of the sensor's
  node from the coordinates, through its transfer path (:class:`~datagen.sim.sensors.PathFilter`),
  anti-alias filtered and decimated.
* :class:`ImpulseResponse` (Approach B): the bearing forces on the casing hubs, decimated, convolved
  at the end with the full casing's accelerances (:func:`datagen.fe.frf.force_response`).
"""
from __future__ import annotations

import abc
from typing import NamedTuple

import numpy as np

from ..fe.frf import force_response
from ..machines.schema import Machine
from .cms import CmsModel
from .sensors import Decimator, PathFilter


class OutputGrid(NamedTuple):
    """The output samples: anti-alias filter ``fir``, ``factor`` internal steps per output sample,
    internal index ``first`` of output sample 0, ``n_out`` samples."""

    fir: np.ndarray
    factor: int
    first: int
    n_out: int

    def decimator(self, n_channels: int, history: int = 0) -> Decimator:
        """A :class:`~datagen.sim.sensors.Decimator` onto the grid, from ``history`` samples before sample 0."""
        return Decimator(self.fir, self.factor, self.first - history * self.factor, history + self.n_out, n_channels)


class VirtualSensor(abc.ABC):
    """One approach: the rows the loop records, a ``push`` per block, the signals at ``finish``."""

    rows: np.ndarray  # (n_rows, n_dof) accelerations recorded, the sensors' nodes first
    velocities: np.ndarray | None = None  # (n_v, n_dof) velocities recorded after them
    needs_forces: bool = False  # push reads the block's nonlinear forces

    @abc.abstractmethod
    def push(self, out: np.ndarray, forces: np.ndarray) -> None:
        """One integrated block: ``out`` (n, n_rows + n_v) the recorded rows; ``forces`` (n, n_g) the
        nonlinear forces in the mirrored bearing frames when ``needs_forces`` (else empty)."""

    @abc.abstractmethod
    def finish(self) -> dict[str, np.ndarray]:
        """Each sensor's acceleration at ``fs_out`` (m/s^2, before the accelerometer), by name."""


class Recovery(VirtualSensor):
    """Approach A: each sensor's acceleration from rows over the coordinates, along its axis
    (``along``, (n_s, n_dof)) and across it (``cross``, mixed in by its transfer path), and, for
    housing modes, ``support`` (2 n_s, n_dof, or None): the second derivatives of the force its node
    passes into its support, along and across; through the sensor's
    :class:`~datagen.sim.sensors.PathFilter` (drawn from ``rng`` at the internal rate ``fs``), then
    decimated onto ``grid``."""

    def __init__(self, sensors: dict, along: np.ndarray, cross: np.ndarray, support: np.ndarray | None, fs: float,
                 grid: OutputGrid, rng: np.random.Generator):
        self.names = list(sensors)
        self.rows = np.vstack([along, cross] + ([] if support is None else [support]))
        self.housing = support is not None
        self.paths = [PathFilter(s, fs, rng) for s in sensors.values()]
        self.decimator = grid.decimator(len(sensors))

    def push(self, out: np.ndarray, forces: np.ndarray) -> None:
        n = len(self.paths)
        self.decimator.push(np.column_stack([path(out[:, i], out[:, n + i], *((out[:, 2 * n + i], out[:, 3 * n + i])
                                                                              if self.housing else ()))
                                             for i, path in enumerate(self.paths)]))

    def finish(self) -> dict[str, np.ndarray]:
        return {name: self.decimator.out[:, s] for s, name in enumerate(self.names)}


class ImpulseResponse(VirtualSensor):
    """Approach B: the Hertzian and viscous contact forces on the casing hubs (the bearings' forces
    and, from their relative velocities, contact damping), decimated onto ``grid`` from ``history``
    samples before sample 0 (the response to the start-up), convolved with the accelerances of the
    full casing (``structure.impulse``, modal damping ``structure.impulse_damping``). The loop still
    records Approach A's rows (``structure.sensors``, no cross-axis motion): they check divergence
    and are the internal-rate signals of ``record_forces``. ``G`` and ``mirror``: the generalised
    coordinates' rows and the mirroring of each (:mod:`datagen.sim.simulate`)."""

    needs_forces = True

    def __init__(self, machine: Machine, structure: CmsModel, G: np.ndarray, mirror: np.ndarray, grid: OutputGrid,
                 history: int, fs_out: float):
        self.impulse, self.damping = structure.impulse, structure.impulse_damping
        self.history, self.fs_out = history, fs_out
        self.names = list(machine.sensors)
        self.rows = np.vstack([structure.sensors, np.zeros_like(structure.sensors)])
        bearings = list(machine.bearings)
        self.velocities = G[:2 * len(bearings)]
        self.hub = np.array([2 * bearings.index(n.rpartition(".")[0].removesuffix(".pedestal")) + "xy".index(n[-1])
                             for n in self.impulse.input_names])
        self.contact_damping = np.repeat([b.damping for b in machine.bearings.values()], 2)[self.hub]
        self.mirror = mirror[self.hub]
        self.forces = grid.decimator(len(self.hub), history)

    def push(self, out: np.ndarray, forces: np.ndarray) -> None:
        # in the unmirrored frame
        self.forces.push((forces[:, self.hub] + self.contact_damping * out[:, len(self.rows) + self.hub]) * self.mirror)

    def finish(self) -> dict[str, np.ndarray]:
        response = force_response(self.impulse, self.damping, self.forces.out, self.fs_out)[self.history:]
        return {name: response[:, self.impulse.output_names.index(name)] for name in self.names}
