"""Fidelity ``cms``: the finite-element casing and shafts, reduced by Craig-Bampton component mode
synthesis, assembled with the lumped drive train and the nonlinear bearing and mesh elements.

The components meet at shared physical DOFs (primal assembly, ``M = sum_s L_s^T M_s L_s``):

* the casing superelement (:func:`datagen.fe.casing.casing_superelement`): the six DOFs of each
  bearing-housing centre node ``<bearing>.pedestal.{x,y,z,rx,ry,rz}`` and its fixed-interface modes
  ``casing.mode<k>``; the hub replaces the lumped pedestal, resonator and casing modes. Or an
  imported casing (``cms.casing.matrices``): full FE matrices reduced here, or a Craig-Bampton
  superelement exported from another FE code, its hub nodes named ``<bearing>.pedestal``;
* one superelement per shaft: Timoshenko beams in bending (:func:`datagen.fe.beam.shaft_line`) with
  the gears and inner rings as rigid disks, boundary ``<bearing>.shaft.x/y`` and ``<gear>.centre.x/y``,
  and ``<shaft>.mode<k>``; it replaces the lumped shaft masses and springs;
* the drive train, contact damping and nonlinear elements of the lumped model
  (:func:`datagen.sim.lpm.complete`), whose coordinates ``xi = G q`` are unchanged: the Hertzian
  bearing forces act between ``<bearing>.shaft`` and the casing's ``<bearing>.pedestal``.

Damping is modal per component: ``C_s = M_s V diag(2 zeta_r omega_r) V^T M_s`` over the modes
``V`` (mass-normalised) of the free component, i.e. each mode of the casing on its pads (the six
rigid-body modes on the pads with the pads' ratio, the elastic ones with the casing's) and each
free-free bending mode of a shaft gets its own ratio; contact, mesh and coupling damping are the
lumped model's.

Domain randomization perturbs the reduced casing without reducing again: all its frequencies by
``frequency_scale`` (stiffness by its square), each fixed-interface frequency by a random factor
``exp(N(0, frequency_spread))``, and the Guyan (hub) stiffness block by ``boundary_stiffness_scale``.

Virtual sensors: Approach A recovers the acceleration of a casing node from the coordinates,
``u_s'' = Psi_sb u_b'' + Phi_sk eta''`` (rows of the Craig-Bampton transformation); Approach B
(``virtual_sensor: impulse_response``) convolves the bearing forces on the hubs with impulse
responses of the full casing's modal model (:mod:`datagen.fe.frf`), valid to higher frequency.

References: IMAC XXIX (2011), "Linking Models and Experiments, Vol. 2", pp. 399-406 (the UNSW
gearbox casing, CB-reduced, coupled to the lumped model); Craig & Bampton, AIAA J. 6 (1968) 1313.
"""
from __future__ import annotations

import dataclasses
import functools
import hashlib
from pathlib import Path

import numpy as np
from scipy.linalg import eigh

from ..fe import matrices_io
from ..fe.beam import Disk, Segment, shaft_line
from ..fe.cache import cached
from ..fe.frf import ModalModel, modal_model, read_modal_model, write_modal_model
from ..fe.model import COMPONENTS, FEModel, Superelement, restrict
from ..fe.reduction import reduce
from ..machines.schema import FECasing, Machine
from .lpm import Builder, LumpedModel, complete, gear_geometry, rotor_share

_RIGID_ON_PADS = 6  # the casing's lowest modes: its rigid-body motion on the rubber pads


@dataclasses.dataclass(frozen=True, eq=False)
class CmsModel:
    model: LumpedModel
    sensors: np.ndarray  # (n_sensors, n) acceleration recovery rows over model.dofs (Approach A)
    impulse: ModalModel | None = None  # the full casing's modes (Approach B), else None
    impulse_damping: np.ndarray | None = None  # (n_r,) damping ratio of each of its modes


def casing_geometry(machine: Machine):
    """The :class:`datagen.fe.casing.CasingGeometry` of ``machine.cms.casing``: bearing walls placed
    so that the hub centres (mid-length of each hub) are the shafts' bearing centres."""
    from ..fe.casing import Bore, CasingGeometry, Pads

    c = machine.cms.casing
    bores, spacing = [], None
    for shaft, bore in c.bores.items():
        de, nde = sorted((b for b in machine.bearings.items() if b[1].shaft == shaft), key=lambda kv: kv[1].position)
        spacing = nde[1].position - de[1].position
        bores.append(Bore(bore.x, bore.y, f"{de[0]}.pedestal", f"{nde[0]}.pedestal", bore.radius, bore.boss_radius))
    pads = Pads(c.pads.vertical, c.pads.shear, c.pads.size)
    return CasingGeometry(c.width, c.height, spacing - c.boss_length + c.wall, c.wall, c.base, c.flange, c.boss_length,
                          c.rib_thickness, tuple(bores), c.material, pads)


@functools.lru_cache(maxsize=4)
def _casing(geometry, element_size: float, order: int, n_modes: int) -> Superelement:
    from ..fe.casing import casing_superelement

    return casing_superelement(geometry, element_size, order, n_modes=n_modes)


def casing_superelement(machine: Machine) -> Superelement:
    """The machine's reduced casing, built from its geometry or imported (``cms.casing.matrices``),
    from the on-disk cache (computed on first use) and kept in memory."""
    c = machine.cms.casing
    if c.matrices is not None:
        return _imported(c.matrices, _digest(c.matrices), c.n_modes, _hubs(machine))
    return _casing(casing_geometry(machine), c.element_size, c.element_order, c.n_modes)


def reduction_key(machine: Machine, virtual_sensor: str = "recovery") -> tuple:
    """What the cached computations of ``machine`` depend on: the casing's geometry (or imported
    file), mesh and reduction settings, and for the impulse response its cut-off and sensors. Two
    machines with the same key share them; a parameter that changes it must not vary per recording."""
    c = machine.cms.casing
    source = (c.matrices, _digest(c.matrices)) if c.matrices is not None else casing_geometry(machine)
    key = (source, c.element_size, c.element_order, c.n_modes)
    if virtual_sensor == "impulse_response":
        key += (c.impulse_response_f_max, tuple(sorted(c.sensors.items())))
    return key


def require_cms(machine: Machine) -> None:
    if machine.cms is None:
        raise ValueError(f"fidelity: machine {machine.name!r} has no cms section (finite-element casing and shafts)")


def prepare(machine: Machine, virtual_sensor: str = "recovery") -> None:
    """Compute (or find in the cache) the reduced casing, and the full casing's modal model for the
    impulse response, before any recording needs them."""
    require_cms(machine)
    casing_superelement(machine)
    if virtual_sensor == "impulse_response":
        _impulse_model(machine)


def _hubs(machine: Machine) -> tuple[str, ...]:
    return tuple(f"{b}.pedestal" for b in machine.bearings)


def _files(path) -> list[Path]:
    p = Path(path)
    return sorted(f for f in p.iterdir() if f.is_file()) if p.is_dir() else [p]


def _digest(path) -> str:
    """SHA-256 of a file, or of the files of a directory (names and contents); computed again only
    when a file's size or modification time changes."""
    return _hashed(str(path), tuple((f.name, f.stat().st_size, f.stat().st_mtime_ns) for f in _files(path)))


@functools.lru_cache(maxsize=16)
def _hashed(path: str, signature: tuple) -> str:
    h = hashlib.sha256()
    for f in _files(path):
        h.update(f.name.encode())
        h.update(f.read_bytes())
    return h.hexdigest()


def _is_reduced(path) -> bool:
    return _has_modal_coordinates(str(path), _digest(path))


@functools.lru_cache(maxsize=16)
def _has_modal_coordinates(path: str, digest: str) -> bool:
    return not matrices_io._physical(matrices_io.read_matrices(path)).all()


@functools.lru_cache(maxsize=4)
def _imported(path: str, digest: str, n_modes: int, hubs: tuple[str, ...]) -> Superelement:
    """An imported casing: a Craig-Bampton superelement as it is, or a full model reduced here
    (``n_modes`` fixed-interface modes, the hub nodes' DOFs as the boundary; cached by content)."""
    where = f"cms.casing.matrices: {path}"
    if _is_reduced(path):
        se = matrices_io.read_superelement(path, name="casing")
    else:
        model = matrices_io.read_model(path)
        missing = [h for h in hubs if h not in model.dofs.names]
        if missing:
            raise ValueError(f"{where} has no node {', '.join(missing)} (the bearing-housing centres)")
        boundary = {h: tuple(COMPONENTS[k] for k in sorted(model.dofs.comp[model.dofs.node == model.dofs.names[h]]))
                    for h in hubs}
        se = cached({"model": "imported casing", "sha256": digest, "n_modes": n_modes, "boundary": boundary},
                    lambda: reduce(model, boundary, "casing", n_modes=n_modes))
    needed = [f"{h}.{d}" for h in hubs for d in "xy" if f"{h}.{d}" not in se.dofs[:se.n_boundary]]
    if needed:
        raise ValueError(f"{where} has no boundary DOF {', '.join(needed)}")
    nb = se.n_boundary
    K_mm, M_mm = se.K[nb:, nb:], se.M[nb:, nb:]
    if not (np.allclose(K_mm, np.diag(np.diag(K_mm)), atol=1e-9 * np.abs(K_mm).max(initial=1.0))
            and np.allclose(M_mm, np.eye(len(M_mm)), atol=1e-6)):
        raise ValueError(f"{where}: the modal coordinates are not mass-normalised fixed-interface modes "
                         "(the modal blocks of M and K must be I and diag(omega^2))")
    return se


def shaft_beam(machine: Machine, shaft: str) -> FEModel:
    """Timoshenko beam model of the bending of ``shaft`` between its bearings (DOFs ``x, y, rx, ry``):
    gears as rigid disks (mass, and diametral inertia ``m (3 (r_p^2 + r_i^2) + w^2) / 12`` of a disc of
    the pitch radius) on nodes ``<gear>.centre``, inner rings as point masses on the bearing seats
    ``<bearing>.shaft``."""
    return _beam(*_shaft_parts(machine, shaft))


def shaft_superelement(machine: Machine, shaft: str) -> Superelement:
    """Craig-Bampton superelement of :func:`shaft_beam`: boundary ``x, y`` of the bearing seats and
    gear nodes, ``machine.cms.shafts.n_modes`` fixed-interface modes; computed once per shaft design
    (every recording of a dataset assembles it)."""
    return _shaft_superelement(*_shaft_parts(machine, shaft), shaft, machine.cms.shafts.n_modes)


def _shaft_parts(machine: Machine, shaft: str) -> tuple[Segment, tuple[Disk, ...], float]:
    s = machine.shafts[shaft]
    disks = []
    for g, gear in machine.gears.items():
        if gear.shaft == shaft:
            geo = gear_geometry(gear)
            r2 = (gear.module * gear.n_teeth / 2) ** 2 + (gear.bore_diameter / 2) ** 2
            disks.append(Disk(f"{g}.centre", gear.position, geo.mass, geo.inertia,
                              geo.mass * (3 * r2 + gear.face_width**2) / 12))
    bearings = sorted(((b, brg) for b, brg in machine.bearings.items() if brg.shaft == shaft),
                      key=lambda kv: kv[1].position)
    disks += [Disk(f"{b}.shaft", brg.position, brg.inner_ring_mass + rotor_share(s, bearings, brg), 0.0, 0.0)
              for b, brg in bearings]
    return Segment(s.length, s.diameter, s.material), tuple(disks), machine.cms.shafts.element_length


def _beam(segment: Segment, disks: tuple[Disk, ...], element_length: float) -> FEModel:
    return restrict(shaft_line([segment], disks, max_element_length=element_length), ("x", "y", "rx", "ry"))


@functools.lru_cache(maxsize=16)
def _shaft_superelement(segment: Segment, disks: tuple[Disk, ...], element_length: float, name: str,
                        n_modes: int) -> Superelement:
    beam = _beam(segment, disks, element_length)
    return reduce(beam, {d.name: "xy" for d in disks}, name, n_modes=n_modes)


def perturb(se: Superelement, casing: FECasing, rng: np.random.Generator) -> Superelement:
    """The reduced casing with its stiffness perturbed as ``casing``'s randomization fields say."""
    K = se.K * casing.frequency_scale**2
    nb = se.n_boundary
    K[:nb, :nb] *= casing.boundary_stiffness_scale
    factor = np.ones(len(se.frequencies))
    if casing.frequency_spread > 0:
        factor = np.exp(rng.normal(0.0, casing.frequency_spread, len(factor)))
    modal = np.arange(nb, len(se.dofs))
    K[modal, modal] *= factor**2
    return dataclasses.replace(se, K=K, frequencies=se.frequencies * casing.frequency_scale * factor)


def modal_damping(M: np.ndarray, K: np.ndarray, ratios) -> np.ndarray:
    """``C = M V diag(2 zeta_r omega_r) V^T M`` over the mass-normalised modes ``V`` of ``(K, M)``:
    exactly the damping ratios ``zeta_r`` (scalar, or a function of the mode index array) in the
    component's own modes."""
    w2, V = eigh(K, M)
    omega = np.sqrt(np.abs(w2))
    zeta = ratios(np.arange(len(w2))) if callable(ratios) else np.full(len(w2), ratios)
    MV = M @ V
    return (MV * (2 * zeta * omega)) @ MV.T


def casing_ratios(casing: FECasing):
    """Damping ratio of each mode of the casing on its pads: the pads' for the rigid-body modes."""
    return lambda r: np.where(r < _RIGID_ON_PADS, casing.pads.damping_ratio, casing.damping_ratio)


def cms_model(machine: Machine, rng: np.random.Generator, virtual_sensor: str = "recovery") -> CmsModel:
    """Assemble the ``cms`` model of ``machine`` (see the module docstring); ``virtual_sensor`` is
    ``"recovery"`` (Approach A) or ``"impulse_response"`` (Approach B: the full casing's modal
    model is attached)."""
    require_cms(machine)
    c = machine.cms.casing
    casing = perturb(casing_superelement(machine), c, rng)
    bld = Builder()
    # imported matrices may bring their own damping; otherwise modal damping, exact per mode
    damping = casing.C if casing.C is not None else modal_damping(casing.M, casing.K, casing_ratios(c))
    bld.block(casing.dofs, casing.M, casing.K, damping)
    for shaft in dict.fromkeys(b.shaft for b in machine.bearings.values()):
        se = shaft_superelement(machine, shaft)
        bld.block(se.dofs, se.M, se.K, modal_damping(se.M, se.K, machine.cms.shafts.damping_ratio))
    casing_dofs = set(casing.dofs)
    model = complete(bld, machine, {}, weighs=lambda name: name.endswith(".y") and name not in casing_dofs)

    sensors = np.zeros((len(machine.sensors), len(model.dofs)))
    columns = [model.dofs.index(d) for d in casing.dofs]
    for i, name in enumerate(machine.sensors):
        sensors[i, columns] = _sensor_row(casing, c.sensors[name], name)
    if virtual_sensor != "impulse_response":
        return CmsModel(model, sensors)
    if c.damping_ratio == 0 or c.pads.damping_ratio == 0:
        raise ValueError("cms.casing.damping_ratio: the impulse response needs every mode damped (> 0), "
                         "pads.damping_ratio too")
    impulse = _impulse_model(machine)
    # the full casing perturbed alike: all frequencies scaled (its flexibility by the inverse
    # square), each mode's moved by its own random factor
    factor = c.frequency_scale * (np.exp(rng.normal(0.0, c.frequency_spread, impulse.n_modes))
                                  if c.frequency_spread > 0 else 1.0)
    residual = None if impulse.residual is None else impulse.residual / c.frequency_scale**2
    impulse = dataclasses.replace(impulse, frequencies=impulse.frequencies * factor, residual=residual)
    return CmsModel(model, sensors, impulse, casing_ratios(c)(np.arange(impulse.n_modes)))


def _sensor_row(casing: Superelement, p, name: str) -> np.ndarray:
    """Acceleration of a casing sensor over the superelement's coordinates: recovered through the
    reduction basis, or a boundary DOF of an imported superelement without one."""
    if casing.basis is not None:
        node = p.node if p.node is not None else casing.full.nearest((p.x, p.y, p.z))
        try:
            return casing.recovery(node, (p.direction,))[0]
        except KeyError as e:
            raise ValueError(f"cms.casing.sensors.{name}: {e.args[0]}") from None
    dof = f"{p.node}.{p.direction}"
    if dof not in casing.dofs[:casing.n_boundary]:
        raise ValueError(f"cms.casing.sensors.{name}: {dof} is not a boundary DOF of the imported superelement, "
                         "which has no basis to recover interior DOFs")
    return np.eye(len(casing.dofs))[casing.dofs.index(dof)]


@functools.lru_cache(maxsize=4)
def _impulse_cached(geometry, sensors: tuple, element_size: float, order: int, f_max: float):
    from ..fe.casing import casing_modal_model

    return casing_modal_model(geometry, dict(sensors), element_size, order, f_max)


def _impulse_model(machine: Machine):
    c = machine.cms.casing
    if c.matrices is None:
        sensors = tuple((name, ((p.x, p.y, p.z), p.direction)) for name, p in c.sensors.items())
        return _impulse_cached(casing_geometry(machine), sensors, c.element_size, c.element_order,
                               c.impulse_response_f_max)
    if _is_reduced(c.matrices):
        raise ValueError(f"virtual_sensor: impulse_response needs the full casing model; cms.casing.matrices "
                         f"({c.matrices}) holds a reduced superelement")
    sensors = tuple((name, p.node, p.direction) for name, p in c.sensors.items())
    return _imported_impulse(c.matrices, _digest(c.matrices), _hubs(machine), sensors, c.impulse_response_f_max)


@functools.lru_cache(maxsize=4)
def _imported_impulse(path: str, digest: str, hubs: tuple, sensors: tuple, f_max: float):
    model = matrices_io.read_model(path)

    def build():
        try:
            inputs = np.concatenate([model.dofs.find(h, "xy") for h in hubs])
            outputs = np.array([model.dofs.find(node, (d,))[0] for _, node, d in sensors], dtype=np.int64)
        except KeyError as e:
            raise ValueError(f"cms.casing.sensors: {e.args[0]} in {path}") from None
        mm = modal_model(model, inputs, outputs, f_max)
        return dataclasses.replace(mm, output_names=tuple(name for name, _, _ in sensors))

    return cached({"model": "imported casing modes", "sha256": digest, "hubs": hubs, "sensors": sensors,
                   "f_max": float(f_max)}, build, write=write_modal_model, read=read_modal_model)
