"""What excites a machine besides its faults, as forces and torques on the model's DOFs, and the
random processes of the bearing kinematics; each evaluated per block of steps with numpy.

* Unbalance (ISO 21940-11): a rotating force ``u (phi'^2 [cos phi, sin phi] - phi'' [-sin phi, cos phi])``
  of ``u = m e`` at the shaft's unbalance plane; it also sweeps the load zone.
* Parallel misalignment: a coupling reaction pulsating at twice the shaft speed in a fixed direction.
* An induction motor: the magnetic pull at twice line frequency, the rotor-bar passing force at
  ``rotor_bars`` times the shaft speed (both vertical), a torque ripple at twice line frequency in
  proportion to the load, and the speed falling with load torque (slip).
* Structural background: white forces on every bearing pedestal and on every casing (frame) mode, and
  random impacts on the pedestals (debris over-rolled), Poisson in time.
* The cage phase walks at random (cumulative slip: ball-pass intervals jitter by ``slip``), and a
  ball defect meets a race only while the wandering spin axis brings it into the contact.

Forces on a shaft are applied at its bearing nodes by the lever rule (statically equivalent).
"""
from __future__ import annotations

import dataclasses
import math

import numba
import numpy as np
from scipy.signal import lfilter

from ..machines.schema import Machine
from .scenario import LoadProfile, SpeedProfile
from .timing import SpeedProfiles

BACKGROUND_CLOCK = 100e3  # Hz: the structural background is white to 50 kHz
PROCESS_CLOCK = 20e3  # Hz: the clock of the slow random processes (cage wander, ball-defect latitude)

def loaded_speed(machine: Machine, speed: SpeedProfile, load: LoadProfile) -> SpeedProfile:
    """The shaft speed under load: an induction motor's speed falls with its torque,
    ``f = f_0 (1 - drop T / T_rated)`` (linear torque-slip law below rated torque); ``speed`` is the
    no-load speed. Unchanged without a motor."""
    motor = machine.motor
    if motor is None or motor.rated_speed_drop == 0.0:
        return speed
    factor = 1.0 - motor.rated_speed_drop * load.load_nm / motor.rated_torque
    if not factor > 0:
        raise ValueError(f"load.load_nm: {load.load_nm:g} N*m stalls the motor (rated {motor.rated_torque:g} N*m, "
                         f"speed drop {motor.rated_speed_drop:g} at rated torque)")
    end = None if speed.end_speed_hz is None else speed.end_speed_hz * factor
    return dataclasses.replace(speed, speed_hz=speed.speed_hz * factor, end_speed_hz=end)


def lever(model, machine: Machine, shaft: str, position: float | None, direction: str) -> np.ndarray:
    """Unit load vector of a force along ``direction`` at ``position`` (None: midspan) on ``shaft``,
    shared between its two bearing nodes by the lever rule."""
    brs = sorted(((n, b) for n, b in machine.bearings.items() if b.shaft == shaft), key=lambda kv: kv[1].position)
    v = np.zeros(len(model.dofs))
    if len(brs) != 2:
        return v
    (n1, b1), (n2, b2) = brs
    span = b2.position - b1.position
    pos = b1.position + span / 2 if position is None else position
    v[model.index(f"{n1}.shaft.{direction}")] += (b2.position - pos) / span
    v[model.index(f"{n2}.shaft.{direction}")] += (pos - b1.position) / span
    return v


@dataclasses.dataclass
class Excitation:
    """External forces ``f(t) = B @ values(t)``: ``B`` (n_dof, n_ch) unit load vectors, ``values`` the
    channels' amplitudes per block (``t`` the block's times, ``theta`` the input shaft angle)."""

    B: np.ndarray
    names: list[str]
    _terms: list  # (function of (t, theta, theta', theta'', load torque) -> amplitudes, channels kept of them)
    _background: "OnClock | None"
    _n_det: int  # channels before the background ones

    def values(self, t: np.ndarray, kin: SpeedProfiles, theta: np.ndarray) -> np.ndarray:
        rate, acc, load = 2 * np.pi * kin.frequency(t), kin.acceleration(t), kin.load(t)
        out = np.empty((len(t), len(self.names)))
        c = 0
        for term, kept in self._terms:
            columns = term(t, theta, rate, acc, load)
            for k in kept:
                out[:, c] = columns[k]
                c += 1
        if self._background is not None:
            out[:, self._n_det:] = self._background.block(t)
        return out


def white_std(density, fs: float):
    """Standard deviation per sample at rate ``fs`` of white noise of one-sided density ``density``
    (per sqrt(Hz)), flat to ``fs / 2``: ``density sqrt(fs / 2)``."""
    return np.asarray(density, float) * math.sqrt(fs / 2.0)


class WhiteForce:
    """Independent white Gaussian forces of ``density`` (N/sqrt(Hz), one or one per channel) at sample
    rate ``fs``; consecutive blocks share their end points (a block of ``n`` values starts with the last
    of the previous one)."""

    def __init__(self, density, fs: float, n_channels: int, rng: np.random.Generator):
        self.std, self.n, self.rng = white_std(density, fs), n_channels, rng
        self.last = self.std * rng.standard_normal(n_channels)

    def block(self, n: int) -> np.ndarray:
        out = np.empty((n, self.n))
        out[0] = self.last
        out[1:] = self.std * self.rng.standard_normal((n - 1, self.n))
        self.last = out[-1]
        return out


class Impacts:
    """Random impacts on ``n_points`` pedestals, x and y channels each: Poisson in time at ``rate`` per
    second on a clock of ``fs``, each a triangular force pulse of half-width ``half`` samples whose
    integral is a log-normal impulse of median ``impulse`` (N s, ln-std 1) in a random direction of the
    pedestal's plane; a pulse that runs past a block ends in the next. Consecutive blocks share their
    end points."""

    def __init__(self, rate: float, impulse: float, fs: float, n_points: int, rng: np.random.Generator,
                 half: int = 3):
        self.rate, self.impulse, self.fs, self.n, self.rng = rate, impulse, fs, n_points, rng
        self.shape = (1.0 - np.abs(np.arange(-half, half + 1)) / half) * fs / half  # N per N s: sums to fs
        self.pending = np.zeros((2 * half + 1, 2 * n_points))
        self.last = np.zeros(2 * n_points)

    def block(self, n: int) -> np.ndarray:
        width = len(self.shape)
        new = np.zeros((n - 1 + width, 2 * self.n))
        new[:width] += self.pending
        for p in range(self.n):
            count = self.rng.poisson(self.rate * (n - 1) / self.fs)
            start = self.rng.integers(0, n - 1, count) if n > 1 else np.zeros(0, np.int64)
            impulse = self.impulse * np.exp(self.rng.standard_normal(count))
            angle = self.rng.uniform(0.0, 2.0 * np.pi, count)
            rows = (start[:, None] + np.arange(width)).ravel()
            for c, direction in ((2 * p, np.cos(angle)), (2 * p + 1, np.sin(angle))):
                np.add.at(new[:, c], rows, ((impulse * direction)[:, None] * self.shape).ravel())
        out = np.empty((n, 2 * self.n))
        out[0] = self.last
        out[1:] = new[:n - 1]
        self.pending = new[n - 1:]
        self.last = out[-1]
        return out


class Stacked:
    """Random processes side by side: ``block(n)`` of each, column after column."""

    def __init__(self, processes):
        self.processes = processes

    def block(self, n: int) -> np.ndarray:
        return np.hstack([p.block(n) for p in self.processes])


def excitation(machine: Machine, model, sense: dict[str, float], load_nm: float, t0: float,
               rng: np.random.Generator) -> Excitation:
    """The external forces of ``machine`` (``model`` its assembled model, ``sense`` the sense of rotation
    of each shaft, ``load_nm`` the mean load torque, ``t0`` the start of the integration); phases and
    the background drawn from ``rng``. The background is white up to half :data:`BACKGROUND_CLOCK`
    whatever the integration step."""
    cols, names, terms = [], [], []
    ratio = model.line_ratio

    def add(channels, term):  # channels (name, vector) whose amplitudes one call of term gives; zero vectors dropped
        kept = [k for k, (_, vector) in enumerate(channels) if np.any(vector)]
        for k in kept:
            names.append(channels[k][0])
            cols.append(channels[k][1])
        if kept:
            terms.append((term, kept))

    add([("load_torque", model.loads["load_torque"])], lambda t, th, w, a, load: [load - load_nm])  # its mean is static
    add([("inertial", model.loads["inertial"])], lambda t, th, w, a, load: [a])
    for s_name, shaft in machine.shafts.items():
        r, sg = ratio[s_name], sense[s_name]
        if shaft.unbalance > 0:
            u, phase = shaft.unbalance, rng.uniform(0, 2 * np.pi)

            def unbalance(t, th, w, a, load, u=u, r=r, sg=sg, p=phase):
                # F = u (phi'^2 [cos, sin] - phi'' [-sin, cos]), phi = sg r theta + phase
                c, s, w2, ar = np.cos(sg * r * th + p), np.sin(sg * r * th + p), (r * w) ** 2, sg * r * a
                return [u * (w2 * c + ar * s), u * (w2 * s + ar * -c)]

            add([(f"unbalance.{s_name}.{d}", lever(model, machine, s_name, shaft.unbalance_position, d)) for d in "xy"],
                unbalance)
        if shaft.misalignment_force > 0:
            f, phase, beta = shaft.misalignment_force, rng.uniform(0, 2 * np.pi), rng.uniform(0, 2 * np.pi)
            add([(f"misalignment.{s_name}.{d}", proj * lever(model, machine, s_name, shaft.misalignment_position, d))
                 for d, proj in (("x", math.cos(beta)), ("y", math.sin(beta)))],
                lambda t, th, w, a, load, f=f, r=r, p=phase: [f * np.cos(2 * r * th + p)] * 2)
    motor = machine.motor
    if motor is not None:
        from .lpm import rotor_lines

        m_shaft = rotor_lines(machine)[machine.torsion.motor]
        r, two_fl = ratio[m_shaft], 2 * motor.line_frequency
        radial = lever(model, machine, m_shaft, motor.position, "y")
        p1, p2, p3 = rng.uniform(0, 2 * np.pi, 3)
        add([("motor.radial", radial)],
            lambda t, th, w, a, load: [motor.magnetic_pull * np.cos(2 * np.pi * two_fl * t + p1)
                                       + motor.bar_pass_force * np.cos(motor.rotor_bars * r * th + p2)])
        torque = np.zeros(len(model.dofs))
        torque[model.index(f"{machine.torsion.motor}.theta")] = 1.0
        add([("motor.torque", torque * motor.torque_ripple)],
            lambda t, th, w, a, load: [load * np.cos(2 * np.pi * two_fl * t + p3)])
    n_det = len(cols)
    background = None
    bg = machine.background
    points = [(f"{b}.pedestal.{d}", bg.force_density) for b in machine.bearings for d in "xy" if bg.force_density > 0]
    if bg.frame_force_density > 0:
        frame = [d for d in model.dofs if d.startswith("casing.")]
        if not frame:
            raise ValueError("background.frame_force_density: the model has no casing modes (casing.modes) to drive")
        points += [(dof, bg.frame_force_density) for dof in frame]
    processes = []
    if points:
        processes.append(WhiteForce(np.array([p[1] for p in points]), BACKGROUND_CLOCK, len(points), rng))
    impacts = [f"{b}.pedestal.{d}" for b in machine.bearings for d in "xy"] if bg.impact_rate * bg.impact_impulse > 0 else []
    if impacts:  # drawn only then, after the white forces, so that machines without keep their streams
        processes.append(Impacts(bg.impact_rate, bg.impact_impulse, BACKGROUND_CLOCK, len(machine.bearings), rng))
    for prefix, dofs in (("background", [p[0] for p in points]), ("impacts", impacts)):
        for dof in dofs:
            v = np.zeros(len(model.dofs))
            v[model.index(dof)] = 1.0
            cols.append(v)
            names.append(f"{prefix}.{dof}")
    if processes:
        background = OnClock(Stacked(processes), BACKGROUND_CLOCK, t0)
    B = np.column_stack(cols) if cols else np.zeros((len(model.dofs), 0))
    return Excitation(B, names, terms, background, n_det)


class RandomWalk:
    """Independent Gaussian random walks with per-step standard deviations ``step_std`` (one per
    channel); consecutive blocks share their end points."""

    def __init__(self, step_std: np.ndarray, rng: np.random.Generator):
        self.std, self.rng = np.asarray(step_std, float), rng
        self.last = np.zeros(len(self.std))

    def block(self, n: int) -> np.ndarray:
        out = np.empty((n, len(self.std)))
        out[0] = self.last
        out[1:] = self.last + np.cumsum(self.std * self.rng.standard_normal((n - 1, len(self.std))), axis=0)
        self.last = out[-1]
        return out


class OrnsteinUhlenbeck:
    """Stationary Gaussian processes of standard deviations ``std`` and correlation times ``tau``
    (s), sampled every ``h`` s (exact discretisation ``x' = a x + sqrt(1 - a^2) std w``,
    ``a = exp(-h / tau)``); consecutive blocks share their end points."""

    def __init__(self, std: np.ndarray, tau: np.ndarray, h: float, rng: np.random.Generator):
        self.std, self.a, self.rng = np.asarray(std, float), np.exp(-h / np.asarray(tau, float)), rng
        self.last = self.std * rng.standard_normal(len(self.std))

    def block(self, n: int) -> np.ndarray:
        out = np.empty((n, len(self.std)))
        out[0] = self.last
        w = np.sqrt(1 - self.a**2) * self.std * self.rng.standard_normal((n - 1, len(self.std)))
        for c, a in enumerate(self.a):  # x_k = a x_{k-1} + w_k, from x_0 = last
            out[1:, c], _ = lfilter([1.0], [1.0, -a], w[:, c], zi=[a * self.last[c]])
        self.last = out[-1]
        return out


def cage_wander_step(slip: float, n_balls: int, cage_speed: float, h: float) -> float:
    """Per-step standard deviation (rad) of the cage phase's random walk for which ball-pass intervals
    (of the cage turning ``2 pi / n_balls`` at ``cage_speed`` rad/s) jitter by the fraction ``slip``:
    diffusion ``D = slip^2 (2 pi / n_balls) cage_speed`` (variance ``(slip 2 pi / n_balls)^2`` per
    interval, accumulating: Antoni & Randall's cumulative slip)."""
    return slip * math.sqrt(2 * np.pi / n_balls * cage_speed * h)


class OnClock:
    """A random process (``block(n)`` giving ``n`` values that start with the last one given) sampled
    on a fixed clock of ``rate`` Hz from ``t0`` and interpolated linearly to the times asked for, so
    that its realisation does not depend on the integration step."""

    def __init__(self, process, rate: float, t0: float):
        self.process, self.rate, self.t0 = process, rate, t0
        self.k0, self.values = 0, process.block(1)  # grid values from grid index k0 on

    def block(self, t: np.ndarray) -> np.ndarray:
        x = (t - self.t0) * self.rate - self.k0
        have = len(self.values)
        need = int(np.floor(x[-1])) + 2
        if need > have:
            self.values = np.concatenate([self.values, self.process.block(need - have + 1)[1:]])
        i = np.clip(np.floor(x).astype(np.int64), 0, len(self.values) - 2)
        out = _lerp_rows(self.values, i, x - i)
        drop = max(int(i[0]), 0)  # the grid before this block is not needed again
        self.values, self.k0 = self.values[drop:], self.k0 + drop
        return out


@numba.njit(cache=True)
def _lerp_rows(values, i, f):
    """``values[i] * (1 - f) + values[i + 1] * f`` row by row (``f`` per row), without numpy's temporaries."""
    out = np.empty((len(i), values.shape[1]))
    for n in range(len(i)):
        for c in range(values.shape[1]):
            out[n, c] = values[i[n], c] * (1.0 - f[n]) + values[i[n] + 1, c] * f[n]
    return out
