"""Linear finite-element components as data: DOF maps, full models and reduced superelements.

A DOF is a pair (node, component), the components being the translations ``x, y, z`` and the small
rotations ``rx, ry, rz`` (radians, right-handed about the global axes). Nodes may carry names; the
name of a DOF is ``"<node name>.<component>"``, so that a shaft's bearing-seat node named
``input_de.shaft`` has the DOFs ``input_de.shaft.x`` ..., the names of the lumped model
(:mod:`datagen.sim.lpm`). Unnamed nodes are called ``n<index>``.

The global frame is the casing's: ``x`` horizontal across the shafts, ``y`` vertical (parallel to
the gear line of action, as in the lumped model), ``z`` along the shafts.

Everything here is linear algebra over these maps: :func:`rigid_links` (RBE2-like master-slave
elimination) and :func:`with_springs` (grounded springs) return new models.
"""
from __future__ import annotations

from dataclasses import dataclass, replace
from typing import TYPE_CHECKING

import numpy as np
import scipy.sparse as sp

if TYPE_CHECKING:
    from .reduction import Reduction

COMPONENTS = ("x", "y", "z", "rx", "ry", "rz")


@dataclass(frozen=True, eq=False)
class DofMap:
    """What each row of a model's matrices is.

    ``node[i]`` and ``comp[i]`` are the node index (into ``points``) and the component index (into
    :data:`COMPONENTS`) of DOF ``i``; ``names`` maps node names to node indices.
    """

    node: np.ndarray  # (n,) int
    comp: np.ndarray  # (n,) int in 0..5
    points: np.ndarray  # (n_nodes, 3) m; NaN where unknown (imported matrices)
    names: dict[str, int]

    def __len__(self) -> int:
        return len(self.node)

    def node_index(self, node: str | int) -> int:
        if isinstance(node, str):
            if node not in self.names:
                raise KeyError(f"no node named {node!r}")
            return self.names[node]
        return int(node)

    def find(self, node: str | int, components: str | tuple[str, ...] = COMPONENTS) -> np.ndarray:
        """Indices of the DOFs of ``node`` (a name or an index) in the order of ``components``
        (``"xyz"`` or a tuple such as ``("x", "y", "rz")``); a missing DOF raises ``KeyError``."""
        n = self.node_index(node)
        comps = tuple(components) if isinstance(components, str) else components
        lookup = {int(c): int(i) for i, c in zip(np.flatnonzero(self.node == n), self.comp[self.node == n])}
        missing = [c for c in comps if COMPONENTS.index(c) not in lookup]
        if missing:
            raise KeyError(f"node {node!r} has no DOF {', '.join(missing)}")
        return np.array([lookup[COMPONENTS.index(c)] for c in comps], dtype=np.int64)

    def labels(self, dofs=None) -> tuple[str, ...]:
        """``"<node name>.<component>"`` of the given DOF indices (all by default)."""
        node_name = {v: k for k, v in self.names.items()}
        idx = np.arange(len(self)) if dofs is None else np.asarray(dofs)
        return tuple(f"{node_name.get(int(self.node[i]), f'n{int(self.node[i])}')}.{COMPONENTS[int(self.comp[i])]}"
                     for i in idx)

    def nearest(self, point) -> int:
        """Index of the node with DOFs closest to ``point`` (m)."""
        used = np.unique(self.node)
        d = np.linalg.norm(self.points[used] - np.asarray(point, dtype=float), axis=1)
        return int(used[np.argmin(d)])

    def named(self, **names: str | int) -> DofMap:
        """The same map with more node names (``name=node``; a name may replace an older one)."""
        new = {k: v for k, v in self.names.items() if k not in names}
        new.update({k: self.node_index(v) for k, v in names.items()})
        return replace(self, names=new)


@dataclass(frozen=True, eq=False)
class FEModel:
    """A linear structure ``M u'' + C u' + K u = f`` with sparse symmetric matrices over ``dofs``."""

    M: sp.csr_array
    K: sp.csr_array
    dofs: DofMap
    C: sp.csr_array | None = None

    @property
    def n_dofs(self) -> int:
        return self.K.shape[0]


@dataclass(frozen=True, eq=False)
class Superelement:
    """A reduced linear component over the coordinates ``q = [u_b; eta]``.

    ``dofs`` names the coordinates: first the ``n_boundary`` physical boundary DOFs, shared with
    the components it is assembled to (for example ``input_de.pedestal.x``), then the modal
    coordinates ``<name>.mode<k>`` of the fixed-interface modes of natural frequencies
    ``frequencies`` (Hz). ``basis`` (a :class:`datagen.fe.reduction.Reduction`) and ``full``
    (the DOF map of the unreduced model) recover interior DOFs (virtual sensors); they are
    ``None`` for superelements imported already reduced.
    """

    name: str
    dofs: tuple[str, ...]
    M: np.ndarray
    K: np.ndarray
    n_boundary: int
    frequencies: np.ndarray
    C: np.ndarray | None = None
    basis: Reduction | None = None
    full: DofMap | None = None

    def recovery(self, node: str | int, components: str | tuple[str, ...] = "xyz") -> np.ndarray:
        """Rows of the transformation ``T`` giving the displacement of DOFs of a node of the full
        model from the coordinates: ``u = R q`` (and ``u'' = R q''``), ``R`` of shape
        ``(len(components), len(dofs))``."""
        if self.basis is None or self.full is None:
            raise ValueError(f"superelement {self.name!r} carries no reduction basis to recover interior DOFs")
        return self.basis.rows(self.full.find(node, components))


def dof_map(node: np.ndarray, comp: np.ndarray, points: np.ndarray, names: dict[str, int] | None = None) -> DofMap:
    return DofMap(np.asarray(node, dtype=np.int64), np.asarray(comp, dtype=np.int64),
                  np.asarray(points, dtype=float).reshape(-1, 3), dict(names or {}))


def rigid_body_modes(dofs: DofMap, centre=(0.0, 0.0, 0.0)) -> np.ndarray:
    """The six rigid-body motions (translations ``x, y, z``, rotations about axes through
    ``centre``) sampled at every DOF of ``dofs``, shape ``(n, 6)``: ``u = a + theta x (p - centre)``
    on translations and ``theta`` on rotations."""
    return _rigid_rows(dofs.points[dofs.node], dofs.comp, centre)


def _rigid_rows(p: np.ndarray, c: np.ndarray, centre) -> np.ndarray:
    r = p - np.asarray(centre, dtype=float)
    R = np.zeros((len(c), 6))
    for k in range(3):
        R[c == k, k] = 1.0
        R[c == k + 3, k + 3] = 1.0
    # theta x r: x-row (theta_y r_z - theta_z r_y), y-row (theta_z r_x - theta_x r_z), z-row (theta_x r_y - theta_y r_x)
    R[c == 0, 4], R[c == 0, 5] = r[c == 0, 2], -r[c == 0, 1]
    R[c == 1, 5], R[c == 1, 3] = r[c == 1, 0], -r[c == 1, 2]
    R[c == 2, 3], R[c == 2, 4] = r[c == 2, 1], -r[c == 2, 0]
    return R


def rigid_links(model: FEModel, links: dict[str, tuple[np.ndarray, np.ndarray]]) -> FEModel:
    """Tie groups of nodes rigidly to new 6-DOF master nodes (RBE2-like), by elimination.

    ``links`` maps a master name to ``(point, slave_nodes)``. Every DOF of a slave node is replaced
    by the rigid motion of its master at ``point``,

        u_s = u_m + theta_m x (p_s - p_m),   theta_s = theta_m,

    i.e. ``u = R v`` with ``v`` the retained DOFs followed by the masters' DOFs ``x, y, z, rx, ry,
    rz``; the model becomes ``(R^T M R, R^T K R)``. The masters carry no mass of their own; three
    non-collinear slaves give them full rank.
    """
    dofs = model.dofs
    slave_nodes = [np.asarray(s, dtype=np.int64) for _, s in links.values()]
    all_slaves = np.concatenate(slave_nodes) if slave_nodes else np.zeros(0, np.int64)
    if len(np.unique(all_slaves)) != len(all_slaves):
        raise ValueError("rigid_links: a node is a slave of two masters")
    is_slave = np.isin(dofs.node, all_slaves)
    kept = np.flatnonzero(~is_slave)
    n_kept, n_master = len(kept), 6 * len(links)
    rows, cols, vals = [kept], [np.arange(n_kept)], [np.ones(n_kept)]
    points = [dofs.points]
    names = dict(dofs.names)
    node_new, comp_new = [dofs.node[kept]], [dofs.comp[kept]]
    for m, (name, (point, slaves)) in enumerate(links.items()):
        master_node = len(dofs.points) + m
        names[name] = master_node
        points.append(np.asarray(point, dtype=float).reshape(1, 3))
        node_new.append(np.full(6, master_node))
        comp_new.append(np.arange(6))
        s_dofs = np.flatnonzero(np.isin(dofs.node, slaves))
        Rm = _rigid_rows(dofs.points[dofs.node[s_dofs]], dofs.comp[s_dofs], point)
        r, c = np.nonzero(Rm)
        rows.append(s_dofs[r])
        cols.append(n_kept + 6 * m + c)
        vals.append(Rm[r, c])
    R = sp.csr_array((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
                     shape=(len(dofs), n_kept + n_master))
    new = dof_map(np.concatenate(node_new), np.concatenate(comp_new), np.vstack(points), names)
    return FEModel(_congruence(R, model.M), _congruence(R, model.K), new, _congruence(R, model.C))


def _congruence(R: sp.csr_array, A: sp.csr_array | None) -> sp.csr_array | None:
    return None if A is None else sp.csr_array(R.T @ A @ R)


def with_springs(model: FEModel, dofs: np.ndarray, stiffness) -> FEModel:
    """Add grounded springs ``stiffness`` (N/m or N·m/rad, scalar or one per DOF) on ``dofs``."""
    k = np.zeros(model.n_dofs)
    np.add.at(k, np.asarray(dofs, dtype=np.int64), np.broadcast_to(np.asarray(stiffness, dtype=float), np.shape(dofs)))
    return replace(model, K=sp.csr_array(model.K + sp.diags_array(k)))


def restrict(model: FEModel, components: str | tuple[str, ...]) -> FEModel:
    """The model on the DOFs of the given components only (the others held at zero); exact when
    they are uncoupled from the rest, as a straight beam's bending from its torsion and extension."""
    comps = tuple(components) if isinstance(components, str) else components
    keep = np.flatnonzero(np.isin(model.dofs.comp, [COMPONENTS.index(c) for c in comps]))
    def sub(A):
        return None if A is None else sp.csr_array(A[keep][:, keep])

    d = model.dofs
    return FEModel(sub(model.M), sub(model.K), dof_map(d.node[keep], d.comp[keep], d.points, d.names), sub(model.C))
