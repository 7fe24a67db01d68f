"""A 3-D solid finite-element model of a gearbox housing, assembled with scikit-fem.

The housing is a rectangular box (outer ``width x height x depth`` along ``x, y, z``; walls
``wall`` thick; top closed) on a base plate ``base`` thick that overhangs the walls by
``flange``; each :class:`Bore` is a shaft line with a bearing housing on each of the two
bearing walls ``z = 0`` ("front") and ``z = depth`` ("back"): a cylindrical bore through the wall
and a boss protruding ``boss_length`` outside it; optional vertical ribs run from each boss down
to the base plate. The casing stands on four rubber pads, springs at the corners of the base.

Mesh: a tensor grid of hexahedra (at most ``element_size`` apart, with grid lines on every face
of the geometry) of which the cells inside the solid are kept; around each bore the in-plane
vertices of the square rings ``a <= s <= c`` (``s = max(|x - x_0|, |y - y_0|)``) are moved onto
circles, so that the bore (``s = a`` -> radius ``r``) and the boss (``s = b`` -> ``r_boss``) are
round and the mesh returns to the grid at ``s = c``. Elements: 20-node serendipity (``order=2``,
the default; one element through a wall resolves plate bending) or trilinear hexahedra, linear
isotropic elasticity,

    K = int_V eps(v) : C : eps(u) dV,   M = int_V rho u . v dV.

The nodes of each bore's surface (the hub) are tied by rigid links to a 6-DOF centre node on the
bore axis at the mid-length of the hub (RBE2-like, :func:`datagen.fe.model.rigid_links`), named
after the bearing whose outer ring it carries, so that its DOFs are the Craig-Bampton boundary.
The UNSW casing model (IMAC XXIX, 2011) had 104 340 DOF, solid and shell elements, rubber pads as
springs at the corners and one rigid-body-element centre node per bearing.
"""
from __future__ import annotations

import dataclasses
import itertools
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp
import skfem
from skfem.models.elasticity import lame_parameters

from ..machines.schema import Material
from .cache import cached
from .frf import ModalModel, modal_model, read_modal_model, write_modal_model
from .model import COMPONENTS, FEModel, Superelement, dof_map, rigid_links, with_springs
from .reduction import reduce

STEEL = Material(2.06e11, 0.3, 7850.0)


@dataclass(frozen=True)
class Bore:
    """A shaft line through the casing: bearing housings on both bearing walls."""

    x: float  # m, bore axis from the outer face x = 0
    y: float  # m, bore axis above the bottom of the base plate
    front: str  # name of the housing centre node on the wall z = 0
    back: str  # name of the housing centre node on the wall z = depth
    radius: float = 0.026  # m, bearing seat (a 1205's outer ring is 52 mm)
    boss_radius: float = 0.042  # m


@dataclass(frozen=True)
class Pads:
    """Rubber pads under the base corners, each a spring to the ground spread over a square
    footprint of side ``size``."""

    vertical: float = 5e5  # N/m per pad
    shear: float = 1.5e5  # N/m per pad, each horizontal direction
    size: float = 0.03  # m


def _unsw_bores() -> tuple[Bore, ...]:
    # 32 + 32 teeth of module 3 mm: centre distance 96 mm, symmetric about mid-width
    return (Bore(0.102, 0.14, "input_de.pedestal", "input_nde.pedestal"),
            Bore(0.198, 0.14, "output_de.pedestal", "output_nde.pedestal"))


@dataclass(frozen=True)
class CasingGeometry:
    """Dimensions (m) of the housing; defaults roughly the UNSW spur gearbox [A]: steel, 35 kg,
    80 301 DOF with 12.5 mm elements. The housing centres lie at ``z = (wall - boss_length)/2``
    and ``depth - (wall - boss_length)/2``, ``depth + boss_length - wall`` apart (0.205 m here;
    :func:`datagen.sim.cms.casing_geometry` sets the depth from a machine's bearing spacing)."""

    width: float = 0.30  # x, across the shafts
    height: float = 0.25  # y, base plate included
    depth: float = 0.20  # z, between the outer faces of the bearing walls
    wall: float = 0.010
    base: float = 0.020
    flange: float = 0.020  # base plate overhang beyond the walls, in x and z
    boss_length: float = 0.015  # boss protrusion outside a bearing wall
    rib_thickness: float = 0.0  # vertical ribs below the bosses, as deep as the bosses; 0: none
    bores: tuple[Bore, ...] = field(default_factory=_unsw_bores)
    material: Material = STEEL
    pads: Pads | None = field(default_factory=Pads)  # None: free-free


@dataclass(frozen=True)
class CasingMesh:
    mesh: skfem.MeshHex  # vertices already on the bores' circles
    hubs: dict[str, tuple[np.ndarray, np.ndarray]]  # housing name -> (centre point, bore facets)
    pads: tuple[np.ndarray, ...]  # vertices under each pad


def _rings(bore: Bore, g: CasingGeometry) -> tuple[float, float, float]:
    """Half-sides ``a < b < c`` of the square rings mapped onto the bore, the boss and back to the
    grid: ``a, b`` keep the areas of the circles (``(2a)^2 = pi r^2``); ``c`` reaches to the
    middle between neighbouring bores and stays inside the walls around."""
    a, b = 0.5 * np.sqrt(np.pi) * bore.radius, 0.5 * np.sqrt(np.pi) * bore.boss_radius
    room = [bore.x - g.wall, g.width - g.wall - bore.x, bore.y - g.base, g.height - g.wall - bore.y]
    room += [0.5 * max(abs(o.x - bore.x), abs(o.y - bore.y)) for o in g.bores if o is not bore]
    c = min([1.25 * bore.boss_radius] + room)
    if not bore.radius < bore.boss_radius < c:
        raise ValueError(f"casing: the boss of bore ({bore.x}, {bore.y}) (radius {bore.boss_radius} m) does not fit "
                         f"between its bore (radius {bore.radius} m), the walls and the other bores (room {c:.4f} m)")
    return a, b, c


def _grid(lines: list[float], h: float) -> np.ndarray:
    breaks = np.unique(np.round(lines, 9))
    out = [breaks[:1]]
    for lo, hi in itertools.pairwise(breaks):
        out.append(np.linspace(lo, hi, max(1, int(np.ceil((hi - lo) / h - 1e-9))) + 1)[1:])
    return np.concatenate(out)


def casing_mesh(g: CasingGeometry, element_size: float = 0.0125) -> CasingMesh:
    """Hexahedral mesh of the housing (see the module docstring)."""
    t, p, f, W, H, D = g.wall, g.boss_length, g.flange, g.width, g.height, g.depth
    rings = [_rings(b, g) for b in g.bores]
    around = [b.x + s * r for b, abc in zip(g.bores, rings) for r in abc for s in (-1, 1)]
    ribs = [b.x + s * g.rib_thickness / 2 for b in g.bores for s in (-1, 1)] if g.rib_thickness > 0 else []
    xl = [-f, 0, t, W - t, W, W + f] + around + ribs
    yl = [0, g.base, H - t, H] + [b.y + s * r for b, abc in zip(g.bores, rings) for r in abc for s in (-1, 1)]
    zl = [-max(f, p), -p, -f, 0, t, D - t, D, D + f, D + p, D + max(f, p)]
    grid = skfem.MeshHex.init_tensor(*(_grid(lines, element_size) for lines in (xl, yl, zl)))
    keep = _solid_cells(g, rings, *grid.p[:, grid.t].mean(axis=1))
    grid = skfem.MeshHex(grid.p, np.ascontiguousarray(grid.t[:, keep])).remove_unused_nodes()
    hubs, p_round = {}, grid.p.copy()
    for bore, abc in zip(g.bores, rings):
        hubs.update(_hub_facets(g, bore, abc[0], grid))
        p_round[:2] = _round_bore(p_round[:2], bore, *abc)
    return CasingMesh(skfem.MeshHex(p_round, grid.t), hubs, _pad_vertices(g, grid.p) if g.pads else ())


def _solid_cells(g: CasingGeometry, rings, xc, yc, zc) -> np.ndarray:
    """Which grid cells (centres ``xc, yc, zc``) are inside the housing: base plate, walls around
    the cavity, bosses and ribs outside the bearing walls, less the bores."""
    t, p, W, H, D = g.wall, g.boss_length, g.width, g.height, g.depth
    base = (yc < g.base) & (np.abs(xc - W / 2) < W / 2 + g.flange) & (np.abs(zc - D / 2) < D / 2 + g.flange)
    box = (yc > g.base) & (yc < H) & (xc > 0) & (xc < W) & (zc > 0) & (zc < D)
    cavity = (xc > t) & (xc < W - t) & (zc > t) & (zc < D - t) & (yc < H - t)
    outside = ((zc < 0) & (zc > -p)) | ((zc > D) & (zc < D + p))
    keep = base | (box & ~cavity)
    for bore, (a, b, _) in zip(g.bores, rings):
        s = np.maximum(np.abs(xc - bore.x), np.abs(yc - bore.y))
        keep |= outside & (s > a) & (s < b)
        keep |= outside & (np.abs(xc - bore.x) < g.rib_thickness / 2) & (yc > g.base) & (yc < bore.y)
        keep &= ((zc > t) & (zc < D - t)) | (s > a)
    return keep


def _hub_facets(g: CasingGeometry, bore: Bore, a: float, grid: skfem.MeshHex) -> dict:
    """``{housing name: (centre, facets)}``: the facets of the bore surface (the square ``s = a``
    of the grid) in the front and back housings, centres at mid-length of each bore."""
    dx, dy, z = grid.p[0] - bore.x, grid.p[1] - bore.y, grid.p[2]
    t, p, D = g.wall, g.boss_length, g.depth
    on_bore = np.isclose(np.maximum(np.abs(dx), np.abs(dy)), a, atol=1e-9)
    front, back = on_bore & (z < t + 1e-9), on_bore & (z > D - t - 1e-9)
    return {name: (np.array([bore.x, bore.y, z_mid]), np.flatnonzero(hub[grid.facets].all(axis=0)))
            for name, hub, z_mid in ((bore.front, front, (t - p) / 2), (bore.back, back, D + (p - t) / 2))}


def _round_bore(xy: np.ndarray, bore: Bore, a: float, b: float, c: float) -> np.ndarray:
    """Move in-plane vertices of the square rings ``a <= s <= c`` about the bore axis: ``s`` in
    ``[a, b]`` onto circles from ``r`` to ``r_boss`` (radially), ``s`` in ``[b, c]`` blended from the
    circle ``r_boss`` back to the grid square, linearly in ``s``."""
    d = xy - np.array([[bore.x], [bore.y]])
    s = np.abs(d).max(axis=0)
    r = np.hypot(*d)
    ring = (s >= a - 1e-12) & (s <= c + 1e-12) & (r > 0)
    r = np.where(r > 0, r, 1.0)
    to_circle = (bore.radius + np.clip((s - a) / (b - a), 0, 1) * (bore.boss_radius - bore.radius)) / r
    blend = np.clip((s - b) / (c - b), 0, 1)
    to_square = (1 - blend) * bore.boss_radius * s / (b * r) + blend
    scale = np.where(ring, np.where(s <= b, to_circle, to_square), 1.0)
    return np.array([[bore.x], [bore.y]]) + d * scale


def _pad_vertices(g: CasingGeometry, p: np.ndarray) -> tuple[np.ndarray, ...]:
    half = g.pads.size / 2
    bottom = np.isclose(p[1], 0.0)
    corners = [(cx, cz) for cx in (-g.flange + half, g.width + g.flange - half)
               for cz in (-g.flange + half, g.depth + g.flange - half)]
    return tuple(np.flatnonzero(bottom & (np.abs(p[0] - cx) <= half + 1e-9) & (np.abs(p[2] - cz) <= half + 1e-9))
                 for cx, cz in corners)


def casing_model(g: CasingGeometry, element_size: float = 0.0125, order: int = 2) -> FEModel:
    """Sparse ``M, K`` of the housing on its pads, the hubs tied to their centre nodes.

    Parameters
    ----------
    g : the geometry, material and pads.
    element_size : largest element edge (m); walls are one element thick when thinner.
    order : 2 for 20-node serendipity hexahedra, 1 for trilinear ones.

    Returns
    -------
    FEModel
        DOFs ``x, y, z`` of every node, then ``x .. rz`` of each housing centre node (named
        after ``Bore.front`` / ``Bore.back``).
    """
    cm = casing_mesh(g, element_size)
    basis = skfem.Basis(cm.mesh, {1: skfem.ElementHex1, 2: skfem.ElementHexS2}[order](), intorder=2 * order)
    K, M = elasticity_matrices(basis, g.material)
    n = basis.N
    dofs = dof_map(np.repeat(np.arange(n), 3), np.tile(np.arange(3), n), basis.doflocs.T)
    model = FEModel(K=K, M=M, dofs=dofs)
    links = {name: (centre, np.unique(basis.get_dofs(facets=facets).flatten()))
             for name, (centre, facets) in cm.hubs.items()}
    model = rigid_links(model, links)
    for pad in cm.pads:
        idx = np.concatenate([model.dofs.find(int(v), "xyz") for v in pad])
        k = np.tile([g.pads.shear, g.pads.vertical, g.pads.shear], len(pad)) / len(pad)
        model = with_springs(model, idx, k)
    return model


def elasticity_matrices(basis: skfem.Basis, material: Material) -> tuple[sp.csr_array, sp.csr_array]:
    """Stiffness and mass of linear isotropic elasticity on the scalar ``basis`` ``phi_a``, the
    DOFs interleaved as ``3 a + i`` (node ``a``, direction ``i``):

        K_(ai)(bj) = lambda A^ij_ab + mu A^ji_ab + mu delta_ij sum_k A^kk_ab,
        A^ij_ab = int d_i phi_a d_j phi_b dV,   M_(ai)(bj) = delta_ij int rho phi_a phi_b dV,

    six scalar assemblies (``A^ji = (A^ij)^T``) instead of one over the 3 x 3 times as many
    vector basis pairs.
    """
    lam, mu = lame_parameters(material.young, material.poisson)
    A = {}
    for i in range(3):
        for j in range(i, 3):
            A[i, j] = skfem.asm(_gradient_product(i, j), basis)
            A[j, i] = A[i, j].T
    trace = A[0, 0] + A[1, 1] + A[2, 2]
    K = sum(sp.kron(lam * A[i, j] + mu * A[j, i] + (mu * trace if i == j else 0), _unit(i, j))
            for i in range(3) for j in range(3))
    M = sp.kron(skfem.asm(_product(material.density), basis), sp.eye_array(3))
    return sp.csr_array(K), sp.csr_array(M)


def _unit(i: int, j: int) -> sp.csr_array:
    return sp.csr_array(([1.0], ([i], [j])), shape=(3, 3))


def _gradient_product(i: int, j: int) -> skfem.BilinearForm:
    # skfem forms are (u, v): u the trial (column b), v the test (row a)
    return skfem.BilinearForm(lambda u, v, w: v.grad[i] * u.grad[j])


def _product(density: float) -> skfem.BilinearForm:
    return skfem.BilinearForm(lambda u, v, w: density * u * v)


def hub_boundary(g: CasingGeometry) -> dict[str, tuple[str, ...]]:
    """The Craig-Bampton boundary of the housing: all six DOFs of every housing centre node
    (24 for two shafts, as the UNSW casing superelement)."""
    return {name: COMPONENTS for b in g.bores for name in (b.front, b.back)}


def casing_superelement(g: CasingGeometry, element_size: float = 0.0125, order: int = 2, n_modes: int | None = 140,
                        f_cut: float | None = None, name: str = "casing", directory=None) -> Superelement:
    """The Craig-Bampton superelement of the housing on :func:`hub_boundary`, computed once per
    geometry, mesh and reduction settings and cached on disk (:mod:`datagen.fe.cache`)."""
    settings = {"model": "casing", "geometry": g, "element_size": element_size, "order": order,
                "n_modes": n_modes, "f_cut": f_cut, "name": name}
    return cached(settings, lambda: reduce(casing_model(g, element_size, order), hub_boundary(g), name,
                                           n_modes=n_modes, f_cut=f_cut), directory)


def casing_modal_model(g: CasingGeometry, sensors: dict[str, tuple[tuple[float, float, float], str]],
                       element_size: float = 0.0125, order: int = 2, f_max: float = 25e3,
                       directory=None) -> ModalModel:
    """The normal modes of the full housing below ``f_max`` (Hz) between the bearing forces and the
    accelerometers (a :class:`datagen.fe.frf.ModalModel`), for the virtual sensors of "Approach B"
    (:func:`datagen.fe.frf.force_response`); computed once per geometry, mesh, cut-off and sensor
    set and cached on disk (:mod:`datagen.fe.cache`; only the rows at the hubs and sensors are
    kept, so a new sensor set repeats the eigensolution).

    Parameters
    ----------
    g, element_size, order : the model, as :func:`casing_model`.
    sensors : ``{name: (point, comp)}``: an accelerometer reads the translation ``comp``
        (``"x"``, ``"y"`` or ``"z"``) of the casing node nearest ``point`` (m).
    f_max : modal cut-off (Hz); every mode below it is kept.
    directory : the cache directory (default :func:`datagen.fe.cache.cache_dir`).

    Returns
    -------
    ModalModel
        Inputs: the ``x`` and ``y`` DOFs of every housing centre node, in the order of
        :func:`hub_boundary` (``input_de.pedestal.x``, ``input_de.pedestal.y``, ...); outputs:
        one DOF per sensor, named after the sensors.
    """
    points = {str(name): (tuple(float(c) for c in point), str(comp)) for name, (point, comp) in sensors.items()}
    bad = {name: comp for name, (_, comp) in points.items() if comp not in ("x", "y", "z")}
    if bad:
        raise ValueError(f"casing_modal_model: sensor components must be 'x', 'y' or 'z', got {bad}")
    settings = {"model": "casing-modes", "geometry": g, "element_size": element_size, "order": order,
                "f_max": float(f_max), "sensors": points}

    def build():
        model = casing_model(g, element_size, order)
        inputs = np.concatenate([model.dofs.find(name, "xy") for name in hub_boundary(g)])
        outputs = np.array([model.dofs.find(model.dofs.nearest(p), c)[0] for p, c in points.values()], dtype=np.int64)
        mm = modal_model(model, inputs, outputs, f_max)
        return dataclasses.replace(mm, output_names=tuple(points))

    return cached(settings, build, directory, write=write_modal_model, read=read_modal_model)
