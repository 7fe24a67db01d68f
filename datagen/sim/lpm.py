"""Assembly of the lumped-parameter model (LPM): masses, linear springs and the nonlinear elements.

Degrees of freedom (the default gearbox has 34, as Sawalhi & Randall's model):

* per bearing ``<b>.shaft.x/y`` (shaft and inner ring), ``<b>.pedestal.x/y`` (outer ring and housing)
  and ``<b>.resonator.y`` (the high-frequency housing resonance carrying fault impacts);
* per gear ``<g>.centre.x/y`` (shaft bending at the gear);
* one rotation per torsional rotor (gears included), measured from the nominal rigid rotation, each
  in the sense of rotation of its own shaft line;
* one translation per casing mode ``casing.x/y``.

The nonlinear elements act on *generalised coordinates* ``xi = G q``: two per bearing (inner-ring
displacement relative to the outer ring, x and y) and one per gear mesh (the deflection along the
line of action, ``delta = r_b1 theta_1 - r_b2 theta_2 + y_1 - y_2``). The model equation is

    M q'' + C q' + K q = F_ext(t) + G^T f_nl(G q, G q', t)

with ``K, C`` the linear springs and dampers (shafts, pedestals, casing, couplings, the motor's speed
control, bearing contact damping, mean mesh damping) and ``f_nl`` the Hertzian ball forces and the
gear mesh force. :func:`assemble` returns the matrices, ``G`` and the named external load vectors;
the statics and the linearisation about the operating point are in :mod:`datagen.sim.statics`.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..machines.schema import Gear, Machine

GRAVITY = 9.80665  # m/s^2


@dataclass(frozen=True)
class GearGeometry:
    base_radius: float  # m
    mass: float  # kg
    inertia: float  # kg m^2


def gear_geometry(gear: Gear) -> GearGeometry:
    """Base radius ``r_b = m z cos(alpha) / 2``; mass and polar inertia of a solid disc with a bore
    (outer radius = pitch radius) unless given."""
    r_p = gear.module * gear.n_teeth / 2.0
    r_i = gear.bore_diameter / 2.0
    mass = gear.mass if gear.mass is not None else gear.material.density * np.pi * (r_p**2 - r_i**2) * gear.face_width
    inertia = gear.inertia if gear.inertia is not None else 0.5 * mass * (r_p**2 + r_i**2)
    return GearGeometry(r_p * np.cos(gear.pressure_angle), float(mass), float(inertia))


@dataclass(frozen=True)
class LumpedModel:
    dofs: tuple[str, ...]
    M: np.ndarray  # (n,) diagonal mass / inertia of a lumped model, (n, n) with superelements
    K: np.ndarray  # (n, n) linear stiffness
    C: np.ndarray  # (n, n) linear damping
    G: np.ndarray  # (n_g, n) generalised coordinates of the nonlinear elements
    coords: tuple[str, ...]  # names of the generalised coordinates
    loads: dict[str, np.ndarray]  # named unit load vectors (n,)
    line_ratio: dict[str, float]  # shaft name -> speed / input speed
    resonator_stiffness: dict[str, float]  # tuned k_r per bearing (N/m)

    def index(self, name: str) -> int:
        return self.dofs.index(name)


class Builder:
    """Collects DOFs, lumped masses, linear two-point or line elements and dense superelement blocks."""

    def __init__(self):
        self.names: list[str] = []
        self.mass: list[float] = []
        self.k_terms: list[tuple[dict[str, float], float, float]] = []
        self.blocks: list[tuple[tuple[str, ...], np.ndarray, np.ndarray, np.ndarray]] = []

    def dof(self, name: str, mass: float) -> None:
        if name in self.names:
            self.mass[self.names.index(name)] += mass
        else:
            self.names.append(name)
            self.mass.append(mass)

    def spring(self, a: str, b: str | None, k: float, c: float) -> None:
        """Spring-damper between DOF ``a`` and ``b`` (``None`` = ground)."""
        self.k_terms.append(({a: 1.0} if b is None else {a: 1.0, b: -1.0}, k, c))

    def block(self, names, M: np.ndarray, K: np.ndarray, C: np.ndarray) -> None:
        """A component's matrices over its coordinates ``names``, added at the DOFs of those names."""
        for name in names:
            self.dof(name, 0.0)
        self.blocks.append((tuple(names), M, K, C))

    def matrices(self):
        """``M`` (a vector while every mass is lumped, else the full matrix), ``K``, ``C``."""
        n = len(self.names)
        K, C = np.zeros((n, n)), np.zeros((n, n))
        for w, k, c in self.k_terms:
            v = self.vector(w)
            K += k * np.outer(v, v)
            C += c * np.outer(v, v)
        M = np.array(self.mass)
        if self.blocks:
            M = np.diag(M)
            for names, Mb, Kb, Cb in self.blocks:
                idx = np.ix_(*[[self.names.index(nm) for nm in names]] * 2)
                M[idx] += Mb
                K[idx] += Kb
                C[idx] += Cb
        return M, K, C

    def vector(self, w: dict[str, float]) -> np.ndarray:
        v = np.zeros(len(self.names))
        for name, coeff in w.items():
            v[self.names.index(name)] += coeff
        return v


def line_ratios(machine: Machine) -> dict[str, float]:
    """Speed of each shaft relative to the motor shaft, following the meshes (z_driver / z_driven)."""
    gear_shaft = {g: gear.shaft for g, gear in machine.gears.items()}
    motor_shaft = _motor_shaft(machine)
    ratio = {motor_shaft: 1.0}
    pending = list(machine.meshes)
    while pending:
        progressed = False
        for mesh in list(pending):
            a, b = gear_shaft[mesh.driver], gear_shaft[mesh.driven]
            if a in ratio:
                ratio[b] = ratio[a] * machine.gears[mesh.driver].n_teeth / machine.gears[mesh.driven].n_teeth
                pending.remove(mesh)
                progressed = True
        if not progressed:
            raise ValueError(f"meshes: cannot reach gear {pending[0].driver} from the motor shaft {motor_shaft}")
    for s in machine.shafts:
        ratio.setdefault(s, 1.0)
    return ratio


def _motor_shaft(machine: Machine) -> str:
    for mesh in machine.meshes:
        driver = machine.gears[mesh.driver].shaft
        if all(machine.gears[m.driven].shaft != driver for m in machine.meshes):
            return driver
    return next(iter(machine.shafts))


def rotor_lines(machine: Machine) -> dict[str, str]:
    """Shaft line of every torsional rotor: gears by their shaft; other rotors by the links that join
    them to a gear (rotors reached from no gear belong to the motor's line)."""
    line = {g: gear.shaft for g, gear in machine.gears.items()}
    names = set(machine.torsion.rotors) | set(machine.gears)
    changed = True
    while changed:
        changed = False
        for link in machine.torsion.links:
            for u, v in ((link.a, link.b), (link.b, link.a)):
                if u in line and v not in line:
                    line[v] = line[u]
                    changed = True
    for r in names:
        line.setdefault(r, _motor_shaft(machine))
    return line


def rotor_share(shaft, bearings, bearing) -> float:
    """Part of ``shaft.rotor_mass`` lumped at ``bearing`` (one of the shaft's two ``(name, bearing)``,
    sorted by position) by the lever rule about ``shaft.rotor_position`` (midspan when None)."""
    if shaft.rotor_mass == 0.0 or len(bearings) != 2:
        return 0.0
    (_, b1), (_, b2) = bearings
    span = b2.position - b1.position
    pos = b1.position + span / 2 if shaft.rotor_position is None else shaft.rotor_position
    far = b2.position - pos if bearing is b1 else pos - b1.position
    return shaft.rotor_mass * far / span


def assemble(machine: Machine, resonator_stiffness: dict[str, float] | None = None) -> LumpedModel:
    """Assemble the LPM of ``machine``; resonator springs default to ``m_r (2 pi f_r)^2`` of the isolated
    oscillator (:func:`datagen.sim.statics.operating_point` tunes them on the coupled model)."""
    k_res = dict(resonator_stiffness or {})
    for name, b in machine.bearings.items():
        p = b.pedestal
        k_res.setdefault(name, p.resonator_mass * (2 * np.pi * p.resonator_frequency) ** 2)
    return _assemble(machine, k_res)


def _assemble(machine: Machine, k_res: dict[str, float]) -> LumpedModel:
    bld = Builder()
    geo = {g: gear_geometry(gear) for g, gear in machine.gears.items()}

    for mode in machine.casing.modes:
        name = f"casing.{mode.direction}"
        bld.dof(name, mode.mass)
        k = mode.mass * (2 * np.pi * mode.frequency) ** 2
        bld.spring(name, None, k, 2 * mode.damping_ratio * np.sqrt(k * mode.mass))
    casing_dirs = {m.direction for m in machine.casing.modes}

    for s_name, shaft in machine.shafts.items():
        bearings = sorted((b for b in machine.bearings.items() if b[1].shaft == s_name), key=lambda kv: kv[1].position)
        gears = [(g, gear) for g, gear in machine.gears.items() if gear.shaft == s_name]
        nodes = [(b.position, f"{name}.shaft") for name, b in bearings] + [(g.position, f"{gname}.centre") for gname, g in gears]
        nodes.sort()
        area = np.pi * shaft.diameter**2 / 4.0
        positions = np.array([p for p, _ in nodes])
        edges = np.concatenate(([positions[0]], (positions[1:] + positions[:-1]) / 2, [positions[-1]]))
        for (pos, node), lo, hi in zip(nodes, edges[:-1], edges[1:]):
            m = shaft.material.density * area * (hi - lo)
            for d in "xy":
                bld.dof(f"{node}.{d}", m)
        for name, b in bearings:
            for d in "xy":
                bld.dof(f"{name}.shaft.{d}", b.inner_ring_mass + rotor_share(shaft, bearings, b))
        for gname, gear in gears:
            for d in "xy":
                bld.dof(f"{gname}.centre.{d}", geo[gname].mass)
        if len(bearings) == 2:
            (b1, B1), (b2, B2) = bearings
            span = B2.position - B1.position
            inertia_area = np.pi * shaft.diameter**4 / 64.0
            for gname, gear in gears:
                a, bb = gear.position - B1.position, B2.position - gear.position
                k_gear = 3 * shaft.material.young * inertia_area * span / (a**2 * bb**2)
                for d in "xy":
                    bld.spring(f"{gname}.centre.{d}", f"{b1}.shaft.{d}", k_gear * bb / span, 0.0)
                    bld.spring(f"{gname}.centre.{d}", f"{b2}.shaft.{d}", k_gear * a / span, 0.0)

    for name, b in machine.bearings.items():
        p = b.pedestal
        for d in "xy":
            node = f"{name}.pedestal.{d}"
            bld.dof(node, p.mass)
            bld.spring(node, f"casing.{d}" if d in casing_dirs else None, p.stiffness, p.damping)
        res = f"{name}.resonator.y"
        bld.dof(res, p.resonator_mass)
        k = k_res[name]
        bld.spring(res, f"{name}.pedestal.y", k, 2 * p.resonator_damping_ratio * np.sqrt(k * p.resonator_mass))
    return complete(bld, machine, k_res, weighs=lambda name: name.endswith(".y"))


def complete(bld: Builder, machine: Machine, k_res: dict[str, float], weighs) -> LumpedModel:
    """Add to ``bld`` (which holds the lateral structure: ``<b>.shaft.x/y``, ``<b>.pedestal.x/y`` and
    ``<g>.centre.y`` among its DOFs) the bearings' contact damping and the drive train, and return
    the model with its nonlinear-element coordinates and load vectors; gravity acts on the DOFs
    for which ``weighs(name)`` is true (a unit vertical translation of them is a rigid motion)."""
    ratios = line_ratios(machine)
    lines = rotor_lines(machine)
    geo = {g: gear_geometry(gear) for g, gear in machine.gears.items()}
    for name, b in machine.bearings.items():
        for d in "xy":
            bld.spring(f"{name}.shaft.{d}", f"{name}.pedestal.{d}", 0.0, b.damping)

    tor = machine.torsion
    for r, rotor in tor.rotors.items():
        bld.dof(f"{r}.theta", rotor.inertia)
    for g in machine.gears:
        bld.dof(f"{g}.theta", geo[g].inertia)
    for link in tor.links:
        bld.spring(f"{link.a}.theta", f"{link.b}.theta", link.stiffness, link.damping)
    bld.spring(f"{tor.motor}.theta", None, tor.motor_stiffness, tor.motor_damping)

    coords: list[str] = []
    g_rows: list[dict[str, float]] = []
    for name in machine.bearings:
        for d in "xy":
            coords.append(f"{name}.{d}")
            g_rows.append({f"{name}.shaft.{d}": 1.0, f"{name}.pedestal.{d}": -1.0})
    for mesh in machine.meshes:
        w = {f"{mesh.driver}.theta": geo[mesh.driver].base_radius, f"{mesh.driven}.theta": -geo[mesh.driven].base_radius,
             f"{mesh.driver}.centre.y": 1.0, f"{mesh.driven}.centre.y": -1.0}
        coords.append(f"mesh.{mesh.driver}.{mesh.driven}")
        g_rows.append(w)

    M, K, C = bld.matrices()
    G = np.array([bld.vector(w) for w in g_rows]).reshape(len(g_rows), len(bld.names))

    def mass_times(v):
        return M * v if M.ndim == 1 else M @ v

    # external loads: load torque (resisting, in the load rotor's sense), rigid-body inertial torque
    # per unit input angular acceleration, radial load on the first shaft, gravity
    loads = {"load_torque": -bld.vector({f"{tor.load}.theta": 1.0})}
    loads["inertial"] = -mass_times(bld.vector({f"{r}.theta": ratios[lines[r]] for r in list(tor.rotors) + list(machine.gears)}))
    op = machine.operating
    first = next(iter(machine.shafts))
    brs = sorted((b for b in machine.bearings.items() if b[1].shaft == first), key=lambda kv: kv[1].position)
    radial = np.zeros(len(bld.names))
    if len(brs) == 2:
        (b1, B1), (b2, B2) = brs
        span = B2.position - B1.position
        pos = op.radial_load_position if op.radial_load_position is not None else B1.position + span / 2
        radial -= bld.vector({f"{b1}.shaft.y": (B2.position - pos) / span, f"{b2}.shaft.y": (pos - B1.position) / span})
    loads["radial"] = radial
    loads["gravity"] = -GRAVITY * mass_times(np.array([1.0 if weighs(n) else 0.0 for n in bld.names]))

    return LumpedModel(tuple(bld.names), M, K, C, G, tuple(coords), loads,
                       {s: ratios[s] for s in machine.shafts}, dict(k_res))
