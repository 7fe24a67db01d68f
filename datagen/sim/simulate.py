"""``simulate(machine, scenario, duration_s, seed) -> Recording``: the simulator, of either fidelity.

Steps: mesh stiffness tables and bearing defect profiles from geometry; statics and linearisation
(:mod:`datagen.sim.statics`); diagonalisation for the step ``h = 1 / (oversampling fs_out)``
(:mod:`datagen.sim.integrate`); the compiled loop over blocks of steps, whose time-dependent inputs
(nominal shaft angles, cage angles, mesh stiffness, load and inertial torques) are computed per
block with numpy; the virtual sensors (:mod:`datagen.sim.virtual_sensor`: zero-phase anti-alias
filtering and decimation to ``fs_out``); tacho and noise.

Fidelity ``lpm`` is the lumped-parameter model (:mod:`datagen.sim.lpm`); ``cms`` replaces its casing,
pedestals and shaft springs with Craig-Bampton superelements (:mod:`datagen.sim.cms`). Both share
the nonlinear elements, the integrator and the measurement chain, and give the same columns.

Kinematics: a bearing on a shaft turning in the negative sense is simulated in the frame mirrored
about its y axis, where it turns positively (exact, the x coordinate changes sign).
"""
from __future__ import annotations

import copy
import dataclasses
import functools
import math

import numpy as np
from threadpoolctl import ThreadpoolController

from ..machines.schema import Machine, machine_to_dict
from . import bearing as brg
from .gear_mesh import fault_problems as gear_fault_problems, mesh_stiffness, overlap_problems
from .excitation import (PROCESS_CLOCK, OnClock, OrnsteinUhlenbeck, RandomWalk, cage_wander_step,
                         excitation, loaded_speed)
from .integrate import ForceModel, Inputs, State, initial_forces, modal_arrays, modal_system, new_state, run_block
from .sensors import acquire, antialias_filter, tacho_pulses
from .cms import CmsModel, cms_model
from .lpm import rotor_lines
from .recording import Recording
from .scenario import (BEARING_FAULTS, FAULT_TYPES, FIDELITIES, GEAR_FAULTS, VIRTUAL_SENSORS, BearingFault, GearFault,
                       LoadProfile, Scenario, SpeedProfile)
from .statics import OperatingPoint, operating_point
from .timing import SpeedProfiles
from ..units import parse_quantity
from .virtual_sensor import ImpulseResponse, OutputGrid, Recovery, VirtualSensor

_BLOCK = 16384
_MAX_ACCEL = 1e8  # m/s^2; beyond this the integration has diverged
_DEFECT_KIND = {"bearing_outer_race": 0, "bearing_inner_race": 1, "bearing_ball": 2}


class SimulationError(RuntimeError):
    """The integration diverged or produced non-finite values."""


@dataclasses.dataclass(frozen=True)
class Settings:
    oversampling: int | None = None  # integration rate / output rate; None: from the model (steps_per_period)
    steps_per_period: float = 10.0  # internal steps per period of the linearised model's highest mode
    max_internal_hz: float = 5e6  # a model needing a faster step is refused (SimulationError)
    refine_substeps: int = 4  # sub-steps of a step through the steep part of a defect
    refine_depth: float = 0.5e-6  # m: depth change per step above which a defect is steep
    settle_s: float = 0.05  # simulated before t = 0 and discarded (start-up transient)
    antialias_attenuation_db: float = 90.0
    passband: float = 0.45  # fraction of fs_out kept flat by the anti-alias filter
    stopband: float = 0.55  # fraction of fs_out from which it attenuates by antialias_attenuation_db
    record_forces: bool = False  # keep forces, sensor signals and the force model at the internal rate (diagnostics)
    fidelity: str = "lpm"  # "lpm" lumped-parameter model, "cms" finite-element casing and shafts (datagen.sim.cms)
    virtual_sensor: str = "recovery"  # cms: "recovery" (Approach A) or "impulse_response" (Approach B)


_PAD = 256  # output samples simulated beyond both ends for the filter edges
_SURFACE_POINTS = 8192  # race surface table per turn
_WANDER_TURNS = 4.0  # correlation time of a ball defect's latitude, in spin turns


def oversampling(settings: Settings, op: OperatingPoint, fs_out: float) -> int:
    """Internal steps per output sample: ``settings.oversampling``, or the least integer for which the
    step resolves the highest natural frequency of the linearised model with ``steps_per_period``
    steps (so the physics does not depend on the output rate; at least 2)."""
    if settings.oversampling is not None:
        return settings.oversampling
    f_top = float(np.max(op.natural_frequencies()))
    rate = settings.steps_per_period * f_top
    if rate > settings.max_internal_hz:
        raise SimulationError(f"integration step: the model's highest mode at {f_top:.3g} Hz needs an internal rate "
                              f"of {rate:.3g} Hz, above max_internal_hz = {settings.max_internal_hz:.3g} Hz; check the "
                              f"bearing and mesh stiffness")
    return max(2, math.ceil(rate / fs_out - 1e-9))


def simulate(machine: Machine, scenario: Scenario, duration_s: float, seed: int | np.random.SeedSequence = 0,
             settings: Settings = Settings()) -> Recording:
    """Simulate ``duration_s`` seconds of ``machine`` under ``scenario``.

    Deterministic in ``seed`` (an int or a ``numpy.random.SeedSequence``): independent streams are
    spawned for the cage's random walk, fault geometry (roughness, profile errors), initial angles,
    noise, the random perturbation of a ``cms`` structure (``settings.fidelity``), the transfer
    path's modes, the excitation forces and the healthy race surfaces. With a motor the shaft runs
    below the scenario's (no-load) speed in proportion to the load torque; the labels give that speed.
    Raises ``ValueError`` for a scenario that does not fit the machine and :class:`SimulationError`
    when the integration diverges.

    >>> from datagen import load_machine
    >>> machine = load_machine("unsw_spur_gearbox")
    >>> rec = simulate(machine, default_scenario(machine, "bearing_outer_race"), 0.1, seed=1)
    >>> rec.fs, rec.primary.shape, rec.labels["fault_component"]
    (48000.0, (4800,), 'output_de/row0')
    """
    with _blas().limit(limits=1, user_api="blas"):  # one core a recording, and the same bits whatever runs beside it
        return _simulate(machine, scenario, duration_s, seed, settings)


@functools.cache
def _blas() -> ThreadpoolController:
    """The process's thread pools, found once (3 ms a search)."""
    return ThreadpoolController()


def _simulate(machine: Machine, scenario: Scenario, duration_s: float, seed, settings: Settings) -> Recording:
    check_scenario(machine, scenario)
    if not duration_s > 0:
        raise ValueError("duration_s: must be > 0")
    if settings.fidelity not in FIDELITIES:
        raise ValueError(f"fidelity: unknown {settings.fidelity!r} ({', '.join(FIDELITIES)})")
    if settings.virtual_sensor not in VIRTUAL_SENSORS:
        raise ValueError(f"virtual_sensor: unknown {settings.virtual_sensor!r} ({', '.join(VIRTUAL_SENSORS)})")
    if settings.virtual_sensor != "recovery" and settings.fidelity != "cms":
        raise ValueError("virtual_sensor: applies to fidelity cms only")
    ss = seed if isinstance(seed, np.random.SeedSequence) else np.random.SeedSequence(seed)
    (rng_slip, rng_geometry, rng_phase, rng_noise, rng_structure, rng_path, rng_excitation,
     rng_surface) = (np.random.default_rng(s) for s in ss.spawn(8))
    structure = cms_model(machine, rng_structure, settings.virtual_sensor) if settings.fidelity == "cms" else None
    scenario = dataclasses.replace(scenario, speed=loaded_speed(machine, scenario.speed, scenario.load))

    fs_out = machine.operating.fs_out
    hertz = {name: brg.hertz_constant(b) for name, b in machine.bearings.items()}
    tables, healthy = [], []  # the mesh tables, and the same without tooth faults (same profile errors)
    for m in machine.meshes:
        faults = _gear_faults(scenario, m.driver) + _gear_faults(scenario, m.driven)
        rng_healthy = copy.deepcopy(rng_geometry)
        tables.append(mesh_stiffness(machine.gears[m.driver], machine.gears[m.driven], _gear_faults(scenario, m.driver),
                                     _gear_faults(scenario, m.driven), m.samples_per_mesh, m.profile_error_rms,
                                     rng_geometry))
        healthy.append(mesh_stiffness(machine.gears[m.driver], machine.gears[m.driven], (), (), m.samples_per_mesh,
                                      m.profile_error_rms, rng_healthy) if faults else tables[-1])
    op = operating_point(machine, tables, hertz, scenario.load.load_nm, machine.operating.radial_load_n,
                         None if structure is None else structure.model)
    model = op.model
    n_b, n_m = len(machine.bearings), len(machine.meshes)
    n_g = 2 * n_b + n_m
    ovs = oversampling(settings, op, fs_out)
    fs = fs_out * ovs
    h = 1.0 / fs

    pad = _PAD * ovs  # internal samples beyond both ends for the filter edges
    n_settle = int(round(settings.settle_s * fs)) + pad
    n_out = int(round(duration_s * fs_out))
    n_total = n_settle + n_out * ovs + pad
    t0 = -n_settle * h

    sense = _shaft_senses(machine)
    mirror = np.ones(n_g)
    mirror[0:2 * n_b:2] = [sense[b.shaft] for b in machine.bearings.values()]
    G = mirror[:, None] * model.G
    fir = antialias_filter(ovs, settings.passband, settings.antialias_attenuation_db, settings.stopband)
    sensor = _virtual_sensor(machine, model, structure, G, mirror, settings, OutputGrid(fir, ovs, n_settle - 1, n_out),
                             rng_path)
    n_s = len(machine.sensors)
    exc = excitation(machine, model, sense, scenario.load.load_nm, t0, rng_excitation)
    system = modal_system(model.M, op.K0, op.C0, np.column_stack([G.T, exc.B]), G, G[2 * n_b:], sensor.rows, h,
                          sensor.velocities)
    md, P_ext, D_ext = modal_arrays(system, n_g, settings.refine_substeps)

    kin = SpeedProfiles(scenario.speed, scenario.load, duration_s)
    theta_0 = float(kin.angle(np.array([t0]))[0])
    step_angle = 2 * np.pi * _max_speed(scenario.speed) * h  # largest input shaft rotation in one step
    fm, processes = _force_model(machine, scenario, op, mirror, hertz, tables, healthy, step_angle, t0,
                                 settings.refine_depth, rng_slip, rng_geometry, rng_phase, rng_surface)

    block_out = np.empty((_BLOCK, system.S.shape[0]))
    internal = np.empty((n_total, n_s)) if settings.record_forces else None
    # the nonlinear forces: all of them for the diagnostics, else a block's if the sensor reads them
    record = np.zeros((n_total if settings.record_forces else 0, n_g))
    if sensor.needs_forces and not settings.record_forces:
        record = np.empty((_BLOCK, n_g))
    st = new_state(md)
    st.refine[1] = settings.refine_substeps

    def inputs(t):
        theta = kin.angle(t)
        ext = exc.values(t, kin, theta)
        return Inputs(theta - theta_0, ext @ P_ext.T, *(p.block(t) for p in processes)), ext

    initial_forces(md, fm, inputs(np.array([t0]))[0], st)
    for start in range(0, n_total, _BLOCK):
        stop = min(start + _BLOCK, n_total)
        t = t0 + h * np.arange(start, stop + 1)
        inp, ext = inputs(t)
        rec = record[start:stop] if settings.record_forces else record[:stop - start]
        out = block_out[:stop - start]
        done = run_block(md, fm, inp, st, out, rec, False)
        out[:done] += ext[1:done + 1] @ D_ext.T  # the external forces' direct feedthrough
        worst = np.max(np.abs(out[:done, :n_s])) if done else 0.0
        if done < stop - start or not worst < _MAX_ACCEL:
            raise SimulationError(
                f"integration diverged at t = {t0 + h * (start + done):.6f} s (acceleration {worst:.3g} m/s^2): "
                f"the nonlinear contact forces are too stiff for the step h = {h:.3g} s; raise "
                f"Settings.steps_per_period or check the bearing/mesh stiffness and clearance")
        sensor.push(out, rec)
        if internal is not None:
            internal[start:stop] = out[:, :n_s]

    accel, signals = {}, sensor.finish()
    for s, (name, spec) in enumerate(machine.sensors.items()):
        accel[name] = acquire(signals[name], spec, fs_out, rng_noise)
        if s == 0:
            clean = acquire(signals[name], dataclasses.replace(spec, noise_floor=0.0, adc_bits=0), fs_out, rng_noise)
    ratio = model.line_ratio[machine.tacho_shaft]
    tacho = tacho_pulses(lambda tt: ratio * kin.angle(tt) / (2 * np.pi), np.arange(n_out) / fs_out, fs_out)
    diagnostics = {"mean_force": st.force_sum / n_total, "operating_point": op, "modal": system,
                   "excitation_channels": exc.names}
    if settings.record_forces:
        diagnostics["forces"] = record
        diagnostics["accel_internal"] = internal
        diagnostics["t_internal"] = t0 + h * np.arange(1, n_total + 1)
        diagnostics["force_model"] = fm
        diagnostics["excitation"], diagnostics["kinematics"] = exc, kin
        diagnostics["sensor_rows"] = sensor.rows[:n_s]  # acceleration of each sensor = rows @ q''
    checks = {"fault_visibility": fault_visibility(st, fm, n_total), "signal_rms": float(np.sqrt(np.mean(clean**2)))}
    return Recording(fs_out, accel, tacho, labels(machine, scenario), _params(machine, scenario, op, tables, hertz,
                     settings, duration_s, ovs), _seed_value(seed), diagnostics, checks)


def _virtual_sensor(machine: Machine, model, structure: CmsModel | None, G: np.ndarray, mirror: np.ndarray,
                    settings: Settings, grid: OutputGrid, rng_path: np.random.Generator) -> VirtualSensor:
    """The sensors' approach (:mod:`datagen.sim.virtual_sensor`), chosen once: for the lumped model
    its nodes' rows, the cross-axis motion each path mixes in and, for housing modes, the support
    forces' second derivatives; for ``cms`` the recovered rows (Approach A, no cross-axis motion) or
    the impulse response (Approach B, ``settings.virtual_sensor``)."""
    fs_out = machine.operating.fs_out
    fs = fs_out * grid.factor
    if structure is None:
        housing = any(s.path.housing.n_modes for s in machine.sensors.values())
        return Recovery(machine.sensors, sensor_rows(machine, model), cross_rows(machine, model),
                        support_rows(machine, model) if housing else None, fs, grid, rng_path)
    if settings.virtual_sensor == "impulse_response":
        return ImpulseResponse(machine, structure, G, mirror, grid, int(settings.settle_s * fs_out), fs_out)
    return Recovery(machine.sensors, structure.sensors, np.zeros_like(structure.sensors), None, fs, grid, rng_path)


def fault_visibility(st: State, fm: ForceModel, n_steps: int) -> float:
    """The fault's share of the forces it acts through: rms of the force change the defects and tooth
    faults cause, over the rms fluctuation of those bearings' and meshes' forces (0 when healthy)."""
    n_b = len(fm.hertz)
    faulty = np.zeros(len(st.force_sum), bool)
    for b in fm.d_bearing:
        faulty[2 * b:2 * b + 2] = True
    faulty[2 * n_b:] = fm.mesh_faulty.astype(bool)
    if not faulty.any():
        return 0.0
    var = st.force_sq[faulty] / n_steps - (st.force_sum[faulty] / n_steps) ** 2
    return float(np.sqrt(st.fault_sq[faulty].sum() / n_steps / max(var.sum(), 1e-30)))


def cross_rows(machine: Machine, model) -> np.ndarray:
    """Per sensor, the row of the perpendicular direction at its node (a resonator: its pedestal;
    zero where the model has none): the cross-axis motion its transfer path mixes in."""
    rows = np.zeros((len(machine.sensors), len(model.dofs)))
    for i, s in enumerate(machine.sensors.values()):
        node = s.node.replace(".resonator", ".pedestal")
        dof = f"{node}.{'x' if s.direction == 'y' else 'y'}"
        if dof in model.dofs:
            rows[i, model.index(dof)] = 1.0
    return rows


def support_rows(machine: Machine, model) -> np.ndarray:
    """Per sensor on a bearing's node, the rows of ``F''`` along and across its axis (two blocks of
    rows, N/s^2 per unit of acceleration): the second derivative of the force the bearing's pedestal
    spring passes into its support, ``k_p (a_pedestal - a_support)`` (the casing mode in that direction,
    or the ground). The pedestal damper's share, ``c_p / k_p`` of the rate (a few % at 5 kHz), is left out."""
    rows = np.zeros((2, len(machine.sensors), len(model.dofs)))
    for i, s in enumerate(machine.sensors.values()):
        bearing = s.node.partition(".")[0]
        if bearing not in machine.bearings:
            continue
        k = machine.bearings[bearing].pedestal.stiffness
        for j, d in enumerate((s.direction, "x" if s.direction == "y" else "y")):
            rows[j, i, model.index(f"{bearing}.pedestal.{d}")] = k
            if f"casing.{d}" in model.dofs:
                rows[j, i, model.index(f"casing.{d}")] = -k
    return rows.reshape(-1, len(model.dofs))


def _seed_value(seed) -> int | list[int]:
    if isinstance(seed, np.random.SeedSequence):
        return [int(e) for e in seed.entropy] if np.ndim(seed.entropy) else int(seed.entropy)
    return int(seed)


def sensor_rows(machine: Machine, model) -> np.ndarray:
    rows = np.zeros((len(machine.sensors), len(model.dofs)))
    for i, (name, s) in enumerate(machine.sensors.items()):
        dof = f"{s.node}.{s.direction}"
        if dof not in model.dofs:
            raise ValueError(f"sensors.{name}.node: no DOF {dof} in the model")
        rows[i, model.index(dof)] = 1.0
    return rows


def _shaft_senses(machine: Machine) -> dict[str, float]:
    """+1 for shafts turning like the motor, -1 for those reversed by an odd number of external meshes."""
    sense = {s: None for s in machine.shafts}
    lines = rotor_lines(machine)
    sense[lines[machine.torsion.motor]] = 1.0
    for _ in machine.meshes:
        for m in machine.meshes:
            a, b = machine.gears[m.driver].shaft, machine.gears[m.driven].shaft
            if sense[a] is not None and sense[b] is None:
                sense[b] = -sense[a]
    return {s: (v if v is not None else 1.0) for s, v in sense.items()}


def _gear_faults(scenario: Scenario, gear: str) -> tuple:
    return tuple(f for f in scenario.faults if isinstance(f, GearFault) and f.gear == gear)


def mean_latitude(fault: BearingFault, rng: np.random.Generator) -> float:
    """A ball defect's mean latitude off the rolling track (rad): the fault's, or when it is None drawn
    uniformly over the sphere (``sin`` uniform in [-1, 1]) from a stream spawned from ``rng``."""
    return fault.latitude if fault.latitude is not None else math.asin(rng.spawn(1)[0].uniform(-1.0, 1.0))


def race_damage(machine: Machine, defects, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """The roughness (m) the ``defects`` add to the outer and inner race of each bearing, over one turn
    (``(n_b, n_sf + 1)`` each, the last point repeating the first): for each defect of damage
    (:func:`~datagen.sim.bearing.race_damage_rms`) above 0, a race roughness of that rms and the
    bearing's correlation length (:func:`~datagen.sim.bearing.race_surface`), drawn from a stream
    spawned from ``rng`` (the other fault geometry stays as it is without damage)."""
    names = list(machine.bearings)
    tables = np.zeros((2, len(names), _SURFACE_POINTS + 1))
    for f in defects:
        if (rms := brg.race_damage_rms(f)) > 0.0:
            i, b = names.index(f.bearing), machine.bearings[f.bearing]
            stream = rng.spawn(1)[0]
            for table, radius in zip(tables, (brg.outer_race_radius(b), brg.inner_race_radius(b))):
                table[i, :-1] += brg.race_surface(stream, _SURFACE_POINTS, 2 * np.pi * radius, 0.0, 1,
                                                  rms, b.surface.correlation_length)
    tables[:, :, -1] = tables[:, :, 0]
    return tables[0], tables[1]


def _force_model(machine, scenario, op: OperatingPoint, mirror, hertz, tables, healthy, step_angle, t0, refine_depth,
                 rng_slip, rng_geometry, rng_phase, rng_surface) -> tuple[ForceModel, list]:
    """Flat arrays of the bearing and mesh force model, in the mirrored bearing frames, with kinematics
    linear in the input shaft angle theta measured from the start of the integration; and the
    random processes of its inputs from ``t0`` on (cage wander per bearing, contact share of each
    defect, spin wander of each ball defect), on a clock of their own (:class:`~datagen.sim.excitation.OnClock`)."""
    ratios = op.model.line_ratio
    bearings = list(machine.bearings.values())
    names = list(machine.bearings)
    n_b = len(bearings)
    n_j = np.array([b.n_rows * b.n_balls for b in bearings], dtype=np.int64)
    jmax = int(n_j.max()) if n_b else 1
    ball_off, ball_gap = np.zeros((n_b, jmax)), np.zeros((n_b, jmax))
    surf_outer, surf_inner = np.zeros((n_b, _SURFACE_POINTS + 1)), np.zeros((n_b, _SURFACE_POINTS + 1))
    for i, b in enumerate(bearings):
        ball_off[i, :n_j[i]] = brg.ball_angles(b, 0.0)
        sf = b.surface
        ball_gap[i, :n_j[i]] = rng_surface.normal(0.0, sf.ball_size_spread, n_j[i])
        for table, radius in ((surf_outer, brg.outer_race_radius(b)), (surf_inner, brg.inner_race_radius(b))):
            table[i, :-1] = brg.race_surface(rng_surface, _SURFACE_POINTS, 2 * np.pi * radius, sf.waviness,
                                             sf.waviness_orders, sf.roughness, sf.correlation_length)
        if sf.ovality > 0:  # drawn only then, so that round bearings keep their streams
            surf_outer[i, :-1] += brg.ovality_depth(_SURFACE_POINTS, sf.ovality, rng_surface.uniform(0, np.pi))
        for table in (surf_outer, surf_inner):
            table[i, -1] = table[i, 0]
    speed = 2 * np.pi * _max_speed(scenario.speed)
    cage_rate = np.array([brg.cage_ratio(b) * (1.0 - b.cage_slip) * ratios[b.shaft] for b in bearings])
    cage0 = rng_phase.uniform(0, 2 * np.pi, n_b)
    h = 1.0 / PROCESS_CLOCK
    wander = OnClock(RandomWalk([cage_wander_step(b.slip, b.n_balls, r * speed, h)
                                 for b, r in zip(bearings, cage_rate)], rng_slip), PROCESS_CLOCK, t0)
    load_angle = np.array([math.atan2(f[1], mirror[2 * i] * f[0]) if math.hypot(*f) > 0 else -math.pi / 2
                           for i, f in enumerate(op.bearing_force)])

    defects = [f for f in scenario.faults if isinstance(f, BearingFault)]
    ellipse = np.array([brg.contact_ellipse(b) for b in bearings]).reshape(n_b, 2, 2)
    approach = [(brg.bearing_statics(machine.bearings[f.bearing], op.bearing_force[names.index(f.bearing)],
                                     K=hertz[f.bearing]).ball_loads.max() / hertz[f.bearing]) ** (2 / 3) for f in defects]
    races = [1 if _DEFECT_KIND[f.type] == 1 else 0 for f in defects]  # a ball defect's reach: as on the outer race
    profiles = [brg.defect_profile(f, machine.bearings[f.bearing], rng_geometry) for f in defects]
    damage_outer, damage_inner = race_damage(machine, defects, rng_geometry)
    d_table = np.zeros((len(defects), max((len(p.depth) for p in profiles), default=2)))
    d_pos0, d_rate = np.zeros(len(defects)), np.zeros(len(defects))
    # a race defect of no stated width spans the contact (a ball's diameter is wider than any contact)
    widths = np.array([f.width if f.width is not None else f.size if _DEFECT_KIND[f.type] == 2
                       else machine.bearings[f.bearing].ball_diameter for f in defects])
    reach = np.array([0.5 * w + 2 * math.sqrt(ellipse[names.index(f.bearing), r, 0] * dl)
                      for f, w, r, dl in zip(defects, widths, races, approach)])
    wander_std, wander_tau, wandering, latitude = [], [], [], []
    for k, (f, prof) in enumerate(zip(defects, profiles)):
        i, b = names.index(f.bearing), machine.bearings[f.bearing]
        kind = _DEFECT_KIND[f.type]
        # balls cross an inner-race defect backwards (the race overtakes them)
        d_table[k, :len(prof.depth)] = prof.depth[::-1] if kind == 1 else prof.depth
        if kind == 2:
            d_pos0[k], d_rate[k] = rng_phase.uniform(0, 2 * np.pi), brg.spin_ratio(b) * ratios[b.shaft]
            spin = d_rate[k] * speed
            wander_std += [f.axis_wander * b.ball_diameter / 2] * 2
            latitude += [mean_latitude(f, rng_geometry) * b.ball_diameter / 2] * 2
            wander_tau += [_WANDER_TURNS * 2 * np.pi / spin] * 2
            wandering.append(k)
        else:
            d_pos0[k] = load_angle[i] + f.angle - prof.extent / 2
            d_rate[k] = ratios[b.shaft] if kind == 1 else 0.0
    offset = DefectLatitude(len(defects), wandering, np.array(latitude),
                            OnClock(OrnsteinUhlenbeck(wander_std, wander_tau, h, rng_geometry), PROCESS_CLOCK, t0)
                            if wander_std else None)
    # a ball's spin slips too: its strikes, half a spin turn apart, jitter by spin_slip, cumulatively
    kinds = np.array([_DEFECT_KIND[f.type] for f in defects], dtype=np.int64)
    spin = OnClock(RandomWalk([cage_wander_step(f.spin_slip, 2, r * speed, h) if k == 2 else 0.0
                               for f, k, r in zip(defects, kinds, d_rate)],
                              rng_slip.spawn(1)[0]), PROCESS_CLOCK, t0)  # its own stream: the cage's stays as it is
    faulty_b = [names.index(f.bearing) for f in defects]
    rel_rate = np.where(kinds == 2, d_rate, np.abs(d_rate - cage_rate[faulty_b])) if defects else np.zeros(0)
    d_steep = _steep_points(d_table, [p.extent for p in profiles], rel_rate, step_angle, refine_depth)

    n_k = max((t.k.size for t in tables), default=1)
    k_table, e_table = np.zeros((len(tables), n_k)), np.zeros((len(tables), n_k))
    k_healthy, e_healthy = np.zeros((len(tables), n_k)), np.zeros((len(tables), n_k))
    for i, (t, th) in enumerate(zip(tables, healthy)):
        k_table[i, :t.k.size], e_table[i, :t.e.size] = t.k, t.e
        k_healthy[i, :th.k.size], e_healthy[i, :th.e.size] = th.k, th.e
    mesh_faulty = np.array([t is not th for t, th in zip(tables, healthy)], dtype=np.int8)
    drivers = [machine.gears[m.driver] for m in machine.meshes]
    mesh_rate = np.array([g.n_teeth * ratios[g.shaft] * t.samples_per_mesh / (2 * np.pi) for g, t in zip(drivers, tables)])
    as_int = lambda v: np.array(v, dtype=np.int64)  # noqa: E731
    fm = ForceModel(
        xi_s=mirror * op.xi_s, f_s=mirror * op.f_s, Kt=op.Kt * np.outer(mirror, mirror),
        hertz=np.array([hertz[n] for n in names]), clearance=np.array([b.radial_clearance for b in bearings]),
        ellipse=np.ascontiguousarray(ellipse[:, :, 0]),
        cos_alpha=np.array([math.cos(b.contact_angle) for b in bearings]), n_j=n_j,
        ball_off=ball_off, ball_cos=np.cos(ball_off), ball_sin=np.sin(ball_off), ball_gap=ball_gap,
        surf_outer=surf_outer, surf_inner=surf_inner,
        surf_max=np.abs(surf_outer).max(axis=1) + np.abs(surf_inner).max(axis=1) if n_b else np.zeros(0),
        damage_outer=damage_outer, damage_inner=damage_inner,
        damage_max=np.abs(damage_outer).max(axis=1) + np.abs(damage_inner).max(axis=1) if n_b else np.zeros(0),
        cage0=cage0, cage_rate=cage_rate, ring_rate=np.array([ratios[b.shaft] for b in bearings]),
        d_bearing=as_int(faulty_b), d_kind=kinds,
        d_first=as_int([f.row * machine.bearings[f.bearing].n_balls for f in defects]),
        d_count=as_int([machine.bearings[f.bearing].n_balls for f in defects]), d_ball=as_int([f.ball for f in defects]),
        d_extent=np.array([p.extent for p in profiles], dtype=float), d_width=widths.astype(float),
        d_reach=reach.astype(float), d_table=d_table, d_steep=d_steep,
        d_pos0=d_pos0, d_rate=d_rate,
        backlash=np.array([m.backlash for m in machine.meshes]), c_mesh=op.mesh_damping.copy(),
        k_table=k_table, e_table=e_table, k_healthy=k_healthy, e_healthy=e_healthy, mesh_faulty=mesh_faulty,
        mesh_period=as_int([t.k.size for t in tables]),
        mesh_phase0=rng_phase.uniform(0, 1, len(tables)) * np.array([t.k.size for t in tables]), mesh_rate=mesh_rate)
    return fm, [wander, offset, spin]


class DefectLatitude:
    """Per block, each defect's centre off the contact track (m), at the outer and the inner race: 0
    for race defects; for a ball defect (indices ``wandering``) its latitude wandering as the spin
    axis does about its ``mean`` (m, per channel) (:class:`~datagen.sim.excitation.OrnsteinUhlenbeck`,
    two channels per ball defect: a separate draw per race, so strikes on the two races come and go
    independently)."""

    def __init__(self, n_defects: int, wandering: list, mean: np.ndarray, wander):
        self.n, self.wandering, self.mean, self.wander = n_defects, wandering, mean, wander

    def block(self, t: np.ndarray) -> np.ndarray:
        out = np.zeros((len(t), self.n, 2))
        if self.wandering:
            out[:, self.wandering] = (self.wander.block(t) + self.mean).reshape(len(t), len(self.wandering), 2)
        return out


def _max_speed(speed: SpeedProfile) -> float:
    return max(speed.speed_hz * (1 + speed.amplitude), speed.end_speed_hz or 0.0)


def _steep_points(tables: np.ndarray, extents, rates, step_angle: float, depth_step: float) -> np.ndarray:
    """Table points where the depth a ball sees can change by more than ``depth_step`` in one step,
    widened by two steps of travel on both sides so that refinement starts before the edge.
    ``rates``: angle of the ball relative to the defect per radian of input shaft rotation."""
    steep = np.zeros(tables.shape, dtype=np.int8)
    for d, (table, extent, rate) in enumerate(zip(tables, extents, rates)):
        per_step = rate * step_angle / (extent / (table.size - 1))  # table intervals crossed per step
        change = np.abs(np.diff(table)) * max(per_step, 1.0)
        hot = np.flatnonzero(change > depth_step)
        reach = int(np.ceil(2 * per_step)) + 1
        for i in hot:
            steep[d, max(i - reach, 0):i + reach + 1] = 1
    return steep


def check_scenario(machine: Machine, scenario: Scenario) -> None:
    """Raise ``ValueError("<field>: <reason>")`` for a scenario the machine cannot run."""
    sp, ld = scenario.speed, scenario.load
    problems = []
    if sp.kind not in ("constant", "ramp", "fluctuating"):
        problems.append(f"speed.kind: unknown profile {sp.kind!r}")
    if not sp.speed_hz > 0:
        problems.append("speed.speed_hz: must be > 0")
    if sp.kind == "ramp" and not (sp.end_speed_hz or 0) > 0:
        problems.append("speed.end_speed_hz: a ramp needs an end speed > 0")
    if sp.kind == "fluctuating" and not (0 <= sp.amplitude < 1 and sp.frequency_hz > 0):
        problems.append("speed: fluctuation needs 0 <= amplitude < 1 and frequency_hz > 0")
    if ld.kind not in ("constant", "fluctuating"):
        problems.append(f"load.kind: unknown profile {ld.kind!r}")
    if not ld.load_nm >= 0:
        problems.append("load.load_nm: must be >= 0")
    if ld.kind == "fluctuating" and not (0 <= ld.amplitude <= 1 and ld.frequency_hz > 0):
        problems.append("load: fluctuation needs 0 <= amplitude <= 1 and frequency_hz > 0")
    for i, f in enumerate(scenario.faults):
        where = f"faults[{i}]"
        if f.type not in FAULT_TYPES or f.type == "healthy":
            problems.append(f"{where}.type: {f.type!r} is not a fault type ({', '.join(FAULT_TYPES[1:])})")
        elif f.type in BEARING_FAULTS:
            if not isinstance(f, BearingFault) or f.bearing not in machine.bearings:
                problems.append(f"{where}.bearing: {getattr(f, 'bearing', None)!r} is not a bearing of {machine.name} "
                                f"({', '.join(machine.bearings)})")
            else:
                problems += [f"{where}.{p}" for p in brg.fault_problems(f, machine.bearings[f.bearing])]
        elif not isinstance(f, GearFault) or f.gear not in machine.gears:
            problems.append(f"{where}.gear: {getattr(f, 'gear', None)!r} is not a gear of {machine.name} "
                            f"({', '.join(machine.gears) or 'it has none'})")
        else:
            problems += [f"{where}.{p}" for p in gear_fault_problems(f, machine.gears[f.gear])]
    for name, gear in machine.gears.items():
        problems += overlap_problems([(f"faults[{i}]", f) for i, f in enumerate(scenario.faults)
                                      if isinstance(f, GearFault) and f.gear == name], gear)
    if problems:
        raise ValueError("; ".join(problems))


def labels(machine: Machine, scenario: Scenario) -> dict:
    """Label columns of the first fault (``healthy`` when none). Sizes in mm; ``fault_severity`` is the
    gear fault's severity, for a bearing the spall length over the ball diameter (localized) or the
    share of the circumference (extended); ``none`` / 0 where not applicable."""
    sp = scenario.speed
    out = {"fault_type": "healthy", "fault_component": "none", "fault_extent": "none", "fault_size_mm": 0.0,
           "fault_depth_mm": 0.0, "fault_severity": 0.0, "speed_hz": float(sp.speed_hz),
           "load_nm": float(scenario.load.load_nm)}
    if not scenario.faults:
        return out
    f = scenario.faults[0]
    if isinstance(f, BearingFault):
        b = machine.bearings[f.bearing]
        extended = f.extent == "extended"
        out.update(fault_type=f.type, fault_component=f"{f.bearing}/row{f.row}" + (f"/ball{f.ball}" if f.type == "bearing_ball" else ""),
                   fault_extent=f.extent, fault_depth_mm=f.depth * 1e3,
                   fault_size_mm=(f.arc * brg.defect_surface(f.type, b)[0] if extended else f.size) * 1e3,
                   fault_severity=f.arc / (2 * np.pi) if extended else min(f.size / b.ball_diameter, 1.0))
    else:
        size = f.crack_depth if f.type == "gear_crack" and f.crack_depth is not None else (
            f.spall_length if f.type == "gear_spall" else 0.0)
        out.update(fault_type=f.type, fault_component=f"{f.gear}/tooth{f.tooth}" + (f"+{f.n_teeth - 1}" if f.n_teeth > 1 else ""),
                   fault_extent="localized", fault_size_mm=size * 1e3, fault_depth_mm=f.spall_depth * 1e3,
                   fault_severity=1.0 if f.type == "gear_missing_tooth" else float(f.severity))
    return out


def _params(machine, scenario, op: OperatingPoint, tables, hertz, settings: Settings, duration_s, ovs) -> dict:
    return {
        "machine": machine_to_dict(machine),
        "scenario": {"speed": dataclasses.asdict(scenario.speed), "load": dataclasses.asdict(scenario.load),
                     "faults": [{"kind": type(f).__name__, **dataclasses.asdict(f)} for f in scenario.faults]},
        "settings": {**dataclasses.asdict(settings), "oversampling": ovs},
        "duration_s": duration_s,
        "derived": {
            "hertz_constant": hertz,
            "resonator_stiffness": op.model.resonator_stiffness,
            "mesh_k_mean": [t.k_mean for t in tables],
            "contact_ratio": [t.contact_ratio for t in tables],
            "static_mesh_force": op.mesh_force.tolist(),
            "static_bearing_force": {n: op.bearing_force[i].tolist() for i, n in enumerate(machine.bearings)},
            "natural_frequencies_hz": op.natural_frequencies().tolist(),
            "n_dof": len(op.model.dofs),
        },
    }


def default_scenario(machine: Machine, fault_type: str = "healthy", fault_overrides: dict | None = None) -> Scenario:
    """The machine's operating point with one fault of ``fault_type`` at a sensible default place: a
    bearing fault on the bearing under the first sensor (else the first bearing), a gear fault on
    tooth 0 of the first mesh's driven gear. ``fault_overrides`` maps fault field names to values
    (numbers, or strings with units such as ``"2 mm"``).

    >>> from datagen import load_machine
    >>> fault = default_scenario(load_machine("unsw_spur_gearbox"), "gear_crack", {"severity": 0.3}).faults[0]
    >>> fault.gear, fault.tooth, fault.severity
    ('wheel', 0, 0.3)
    """
    op = machine.operating
    speed, load = SpeedProfile(op.speed_hz), LoadProfile(op.load_nm)
    overrides = dict(fault_overrides or {})
    if fault_type == "healthy":
        if overrides:
            raise ValueError(f"fault.{next(iter(overrides))}: a healthy scenario has no fault fields")
        return Scenario(speed, load, ())
    if fault_type in BEARING_FAULTS:
        node = next(iter(machine.sensors.values())).node.split(".")[0] if machine.sensors else ""
        fault = BearingFault(fault_type, node if node in machine.bearings else next(iter(machine.bearings), ""))
    elif fault_type in GEAR_FAULTS:
        if not machine.meshes:
            raise ValueError(f"fault: {machine.name} has no gears for a {fault_type} fault")
        fault = GearFault(fault_type, machine.meshes[0].driven, severity=1.0 if fault_type == "gear_missing_tooth" else 0.5)
    else:
        raise ValueError(f"fault: unknown fault type {fault_type!r} ({', '.join(FAULT_TYPES)})")
    fields = {f.name: f for f in dataclasses.fields(fault)}
    values = {}
    for key, raw in overrides.items():
        if key not in fields or key == "type":
            raise ValueError(f"fault.{key}: unknown field (valid: {', '.join(k for k in fields if k != 'type')})")
        current = getattr(fault, key)
        try:
            if isinstance(current, str):
                values[key] = str(raw)
            elif isinstance(current, int) and not isinstance(current, bool):
                values[key] = int(raw)
            else:
                values[key] = float(parse_quantity(raw)) if isinstance(raw, str) else float(raw)
        except (TypeError, ValueError) as e:
            raise ValueError(f"fault.{key}: cannot use {raw!r} ({e})") from None
    fault = dataclasses.replace(fault, **values)
    if isinstance(fault, BearingFault) and fault.extent == "extended":
        # a ground, rough eighth of the race (Sawalhi & Randall 2008 Part II): shallow, short ramps
        extended = {"arc": np.pi / 4, "depth": 5e-6, "entry": 0.1, "exit": 0.02}
        fault = dataclasses.replace(fault, **{k: v for k, v in extended.items() if k not in values})
    scenario = Scenario(speed, load, (fault,))
    check_scenario(machine, scenario)
    return scenario
