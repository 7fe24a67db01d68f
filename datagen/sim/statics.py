"""Static equilibrium at the operating point and the linearised model the integrator splits off.

With ``xi_s`` the static generalised coordinates and ``f_s`` the static nonlinear forces, the
deviation ``x = q - q_s`` obeys

    M x'' + C0 x' + K0 x = dF_ext(t) + G^T g,   g = f_nl(xi_s + G x, t) - f_s + Kt G x (+ c_m G x')

with ``K0 = K + G^T Kt G`` and ``C0 = C + G^T Ct G``: the mean mesh stiffness and damping and the
tangent bearing stiffness move into the linear part, which the integrator solves exactly; ``g`` is
only the deviation of the nonlinear forces from their linearisation.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.linalg import eigh

from ..machines.schema import Machine
from .bearing import bearing_statics
from .lpm import LumpedModel, assemble, gear_geometry

_CAGE_SAMPLES = 4  # ball positions averaged over one ball pitch for the static bearing stiffness


@dataclass(frozen=True)
class OperatingPoint:
    model: LumpedModel
    K0: np.ndarray
    C0: np.ndarray
    Kt: np.ndarray  # (n_g, n_g) tangent stiffness of the nonlinear elements
    Ct: np.ndarray  # (n_g, n_g) mesh damping moved into C0
    xi_s: np.ndarray  # static generalised coordinates (m)
    f_s: np.ndarray  # static nonlinear generalised forces (restoring, N)
    q_s: np.ndarray  # static displacement of every DOF from the linear solve
    static_load: np.ndarray  # (n,) static external load vector
    mesh_force: np.ndarray  # (n_meshes,) static mesh force along the line of action (N)
    mesh_damping: np.ndarray  # (n_meshes,) c_m (N s/m)
    bearing_force: np.ndarray  # (n_bearings, 2) static force of the shaft on each bearing (N)

    def natural_frequencies(self) -> np.ndarray:
        """Undamped natural frequencies (Hz) of the linearised model."""
        w2 = eigh(self.K0, mass_matrix(self.model), eigvals_only=True)
        return np.sqrt(np.abs(w2)) / (2 * np.pi)


def mass_matrix(model: LumpedModel) -> np.ndarray:
    return np.diag(model.M) if model.M.ndim == 1 else model.M


def static_load(machine: Machine, model: LumpedModel, load_nm: float, radial_load_n: float) -> np.ndarray:
    f = load_nm * model.loads["load_torque"] + radial_load_n * model.loads["radial"]
    return f + model.loads["gravity"] if machine.operating.gravity else f


def mesh_damping(machine: Machine, k_mean: float, mesh) -> float:
    """``c_m = 2 zeta sqrt(k_mean m_e)``, ``m_e = I_1 I_2 / (I_1 r_b2^2 + I_2 r_b1^2)``."""
    g1, g2 = gear_geometry(machine.gears[mesh.driver]), gear_geometry(machine.gears[mesh.driven])
    m_e = g1.inertia * g2.inertia / (g1.inertia * g2.base_radius**2 + g2.inertia * g1.base_radius**2)
    return 2.0 * mesh.damping_ratio * np.sqrt(k_mean * m_e)


def operating_point(machine: Machine, mesh_tables: list, hertz: dict[str, float], load_nm: float,
                    radial_load_n: float, model: LumpedModel | None = None) -> OperatingPoint:
    """Solve the statics (bearings nonlinear, meshes at their mean stiffness), linearise, and tune each
    bearing's resonator so that the coupled mode it dominates sits at its target frequency.
    ``model`` defaults to the lumped model of ``machine``; one with superelements
    (:mod:`datagen.sim.cms`) has no resonators to tune."""
    model = assemble(machine) if model is None else model
    n_b, n_m = len(machine.bearings), len(machine.meshes)
    n_g = 2 * n_b + n_m
    Kt, Ct = np.zeros((n_g, n_g)), np.zeros((n_g, n_g))
    c_mesh = np.zeros(n_m)
    for m, (mesh, table) in enumerate(zip(machine.meshes, mesh_tables)):
        i = 2 * n_b + m
        Kt[i, i] = table.k_mean
        c_mesh[m] = mesh_damping(machine, table.k_mean, mesh)
        Ct[i, i] = c_mesh[m]
    for b in range(n_b):
        Kt[2 * b:2 * b + 2, 2 * b:2 * b + 2] = 1e8 * np.eye(2)
    F = static_load(machine, model, load_nm, radial_load_n)

    bearing_force = np.zeros((n_b, 2))
    disp = np.zeros((n_b, 2))
    for _ in range(4):
        K0 = model.K + model.G.T @ Kt @ model.G
        q = np.linalg.solve(K0, F)
        xi = model.G @ q
        new_force = np.array([Kt[2 * b:2 * b + 2, 2 * b:2 * b + 2] @ xi[2 * b:2 * b + 2] for b in range(n_b)]).reshape(n_b, 2)
        for b, (name, brg) in enumerate(machine.bearings.items()):
            disp[b], Kt[2 * b:2 * b + 2, 2 * b:2 * b + 2] = _averaged_statics(brg, new_force[b], hertz[name])
        converged = np.allclose(new_force, bearing_force, rtol=1e-9, atol=1e-9)
        bearing_force = new_force
        if converged:
            break

    xi_s = np.zeros(n_g)
    f_s = np.zeros(n_g)
    xi_s[:2 * n_b] = disp.ravel()
    f_s[:2 * n_b] = -bearing_force.ravel()
    mesh_force = np.zeros(n_m)
    for m, table in enumerate(mesh_tables):
        i = 2 * n_b + m
        mesh_force[m] = table.k_mean * xi[i]
        xi_s[i] = (mesh_force[m] + np.mean(table.k * table.e)) / table.k_mean
        f_s[i] = -mesh_force[m]

    if model.resonator_stiffness:
        model = _tune_resonators(machine, model, Kt)
    K0 = model.K + model.G.T @ Kt @ model.G
    C0 = model.C + model.G.T @ Ct @ model.G
    return OperatingPoint(model, K0, C0, Kt, Ct, xi_s, f_s, q, F, mesh_force, c_mesh, bearing_force)


def _averaged_statics(bearing, force, K):
    """Static relative displacement and tangent stiffness, averaged over ball positions within one pitch.
    An unloaded bearing is linearised at a nominal 1 N (the split is exact whatever Kt is)."""
    if np.hypot(*force) < 1.0:
        force = np.array([0.0, -1.0])
    pitch = 2 * np.pi / bearing.n_balls
    sols = [bearing_statics(bearing, force, K=K, cage_angle=pitch * s / _CAGE_SAMPLES) for s in range(_CAGE_SAMPLES)]
    return np.mean([s.displacement for s in sols], axis=0), np.mean([s.stiffness for s in sols], axis=0)


def _tune_resonators(machine: Machine, model: LumpedModel, Kt: np.ndarray, tol: float = 1e-4) -> LumpedModel:
    """Iterate ``k_r <- k_r (f_target / f_coupled)^2`` per bearing on the linearised model."""
    k_res = dict(model.resonator_stiffness)
    for _ in range(8):
        K0 = model.K + model.G.T @ Kt @ model.G
        w2, modes = eigh(K0, np.diag(model.M))
        freqs = np.sqrt(np.abs(w2)) / (2 * np.pi)
        worst = 0.0
        for name, b in machine.bearings.items():
            i = model.index(f"{name}.resonator.y")
            mode = int(np.argmax(modes[i, :] ** 2 * model.M[i]))
            target = b.pedestal.resonator_frequency
            worst = max(worst, abs(freqs[mode] / target - 1.0))
            k_res[name] *= (target / freqs[mode]) ** 2
        if worst < tol:
            break
        model = assemble(machine, k_res)
    return model
