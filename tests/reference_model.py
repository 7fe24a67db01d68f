"""An independent reference for the simulator: the full nonlinear model in physical coordinates
(lumped, or with superelements and a full mass matrix), integrated by scipy's ``solve_ivp`` (used
by tests/test_integrator.py, tests/test_cms.py and benchmarks/bench_simulator.py)."""
from __future__ import annotations

import numpy as np
from scipy.integrate import solve_ivp

from datagen.sim import bearing as brg

TWO_PI = 2.0 * np.pi


def rel_rms(a, ref, axis=0):
    a, ref = np.asarray(a), np.asarray(ref)
    return np.sqrt(np.mean((a - ref) ** 2, axis=axis) / np.mean(ref**2, axis=axis))


def steady(name: str) -> dict:
    """Overrides of machine ``name`` that the reference follows exactly: no random background force
    and no cage wander (its deterministic excitations, surfaces and defects stay)."""
    from datagen.machines.load import load_machine

    from idealised import BACKGROUND_OFF

    return {**BACKGROUND_OFF, **{f"bearings.{b}.slip": 0 for b in load_machine(name).bearings}}


def shaft_senses(machine) -> dict[str, float]:
    """+1 for the motor's shaft, alternating across each external mesh."""
    gear_shaft = {g: gear.shaft for g, gear in machine.gears.items()}
    drivens = {gear_shaft[m.driven] for m in machine.meshes}
    start = next((gear_shaft[m.driver] for m in machine.meshes if gear_shaft[m.driver] not in drivens),
                 next(iter(machine.shafts)))
    sense = {start: 1.0}
    for _ in machine.meshes:
        for m in machine.meshes:
            a, b = gear_shaft[m.driver], gear_shaft[m.driven]
            if a in sense and b not in sense:
                sense[b] = -sense[a]
    return sense


class Reference:
    """``M q'' + C q' + K q = F + G^T f_nl(G q, G q', theta(t))`` in physical coordinates.

    ``K, C`` are the model's linear springs and dampers (``operating_point.model``, not the
    linearised ``K0, C0``); the mesh damping acts only inside the mesh force law. Bearings of a shaft
    turning backwards are evaluated in the frame mirrored about y (their x row of ``G`` changes sign),
    the frame of the force model's ball angles. The nonlinear forces follow the documented physics
    (:mod:`datagen.sim.bearing`): normal approach ``(n.d - c_r) cos(alpha)``, radial force
    ``K cos(alpha) max(., 0)^1.5 n`` per ball, of which the share over a defect
    (:func:`~datagen.sim.bearing.contact_share`, the defect centred on the track) loses its depth, the approach reduced by the ball's size deficit
    and the outer and inner race surfaces under it (interpolated on their tables, the inner one turning
    with the ring); the external forces of the simulator's excitation at time ``t`` (deterministic
    ones only); no cage wander (slip 0) and ball defects on the track (no wander); the mesh force ``max(k delta + c v, 0)`` in contact (``delta = G q - e``), 0 inside the
    backlash, ``min(k (delta + b) + c v, 0)`` on the back flank.

    Initial state ``q_s``: the unique solution of ``K q = F + G^T f_s`` together with ``G q = xi_s``
    (K alone is singular: shafts float on their bearings, the output line on the mesh); this is the
    state the kernel's deviation ``x = 0`` stands for. Constant speed only.
    """

    def __init__(self, machine, rec):
        d = rec.diagnostics
        op, fm = d["operating_point"], d["force_model"]
        model = op.model
        self.fm = fm
        self.n_b, self.n_m = len(machine.bearings), len(machine.meshes)
        sense = shaft_senses(machine)
        mirror = np.ones(2 * self.n_b + self.n_m)
        for i, b in enumerate(machine.bearings.values()):
            mirror[2 * i] = sense.get(b.shaft, 1.0)
        self.G = mirror[:, None] * model.G
        self.M, self.K, self.C, self.F = model.M, model.K, model.C, op.static_load
        w = np.abs(self.K).max()  # the constraint rows scaled like the stiffness rows: both solved as tightly
        A = np.vstack([self.K, w * self.G])
        rhs = np.concatenate([self.F + self.G.T @ fm.f_s, w * fm.xi_s])
        self.q_s = np.linalg.lstsq(A, rhs, rcond=None)[0]
        self.static_residual = max(np.linalg.norm(self.K @ self.q_s - rhs[:len(self.K)]) / np.linalg.norm(rhs[:len(self.K)]),
                                   np.linalg.norm(self.G @ self.q_s - fm.xi_s) / np.linalg.norm(fm.xi_s))
        self.sensor_rows = d["sensor_rows"]
        self.excitation, self.kinematics = d["excitation"], d["kinematics"]
        if self.excitation._background is not None:
            raise ValueError("the reference takes deterministic forces only: set every background.* density to 0")
        self.M_inv = np.diag(1.0 / self.M) if self.M.ndim == 1 else np.linalg.inv(self.M)
        self.omega = TWO_PI * rec.labels["speed_hz"]  # the loaded motor's speed
        t = d["t_internal"]
        self.t0 = t[0] - (t[1] - t[0])  # the integration starts one step before the first sample
        # what forces() looks up at every call, built once: the race surfaces' angle grid (the tables
        # close the turn), each defect's fields with its depth-table grid and the balls of its row, and each mesh's
        # tables over one period closed by their first point
        self._surface_grid = np.linspace(0.0, TWO_PI, fm.surf_outer.shape[1])
        self._defects = [(fm.d_kind[dd], fm.d_bearing[dd], fm.d_extent[dd], fm.d_table[dd],
                          np.linspace(0.0, fm.d_extent[dd], fm.d_table[dd].size), fm.d_pos0[dd], fm.d_rate[dd],
                          fm.d_width[dd], fm.d_first[dd] + fm.d_ball[dd],
                          np.arange(fm.d_first[dd], fm.d_first[dd] + fm.d_count[dd])) for dd in range(len(fm.d_kind))]
        self._mesh_tables = []
        for m in range(self.n_m):
            period = fm.mesh_period[m]
            self._mesh_tables.append((np.arange(period + 1), np.append(fm.k_table[m, :period], fm.k_table[m, 0]),
                                      np.append(fm.e_table[m, :period], fm.e_table[m, 0])))

    def forces(self, q, qd, th):
        fm, xi = self.fm, self.G @ q
        out = np.zeros(len(xi))  # generalised nonlinear forces (restoring)
        n_b, grid = self.n_b, self._surface_grid
        # every bearing's balls at once, a row per bearing (the balls past a bearing's n_j are dropped
        # where the forces are summed)
        ang = (fm.cage0 + fm.cage_rate * th)[:, None] + fm.ball_off
        on_outer, on_inner = ang % TWO_PI, (ang - (fm.ring_rate * th)[:, None]) % TWO_PI
        surface = np.empty_like(ang)
        for b in range(n_b):
            surface[b] = np.interp(on_outer[b], grid, fm.surf_outer[b]) + np.interp(on_inner[b], grid, fm.surf_inner[b])
        ca = fm.cos_alpha[:, None]
        c, s = np.cos(ang), np.sin(ang)
        intact = np.maximum((xi[0:2 * n_b:2, None] * c + xi[1:2 * n_b:2, None] * s - fm.clearance[:, None] - fm.ball_gap
                             - surface) * ca, 0.0)
        Q = fm.hertz[:, None] * intact**1.5  # the intact Hertz law
        if len(fm.d_kind):
            depth, width, race = np.zeros(ang.shape), np.zeros(ang.shape), np.zeros(ang.shape, dtype=int)
            for kind, b, extent, table, d_grid, pos0, rate, d_width, j, js in self._defects:
                pos = pos0 + rate * th
                if kind == 2:  # ball spot: faces the outer race, half a spin later the inner
                    for half in (0, 1):
                        rel = (pos + half * np.pi) % TWO_PI
                        if rel < extent:
                            depth[b, j] += np.interp(rel, d_grid, table)
                            width[b, j], race[b, j] = d_width, half
                else:
                    rel = (ang[b, js] - pos) % TWO_PI
                    inside = rel < extent
                    if inside.any():  # a ball over the defect
                        hit = js[inside]
                        depth[b, hit] += np.interp(rel[inside], d_grid, table)
                        width[b, hit], race[b, hit] = d_width, kind
            # the share of each contact over a defect centred on it (a Hertz ellipse of half-width a
            # across) loses the defect's depth from its approach
            for b, j in zip(*np.nonzero(depth > 0)):
                share = brg.contact_share(0.0, width[b, j], np.sqrt(fm.ellipse[b, race[b, j]] * intact[b, j]))
                delta = max(intact[b, j] - depth[b, j] * ca[b, 0], 0.0)
                Q[b, j] = fm.hertz[b] * ((1 - share) * intact[b, j]**1.5 + share * delta**1.5)
        for b in range(n_b):
            nj = fm.n_j[b]
            out[2 * b], out[2 * b + 1] = -ca[b, 0] * (Q[b, :nj] @ c[b, :nj]), -ca[b, 0] * (Q[b, :nj] @ s[b, :nj])
        v = self.G[2 * self.n_b:] @ qd
        for m in range(self.n_m):
            i = 2 * self.n_b + m
            pos = (fm.mesh_phase0[m] + fm.mesh_rate[m] * th) % fm.mesh_period[m]
            grid, k_table, e_table = self._mesh_tables[m]
            k = np.interp(pos, grid, k_table)
            e = np.interp(pos, grid, e_table)
            dl, cm, bl = xi[i] - e, fm.c_mesh[m], fm.backlash[m]
            f = max(k * dl + cm * v[m], 0.0) if dl > 0 else (min(k * (dl + bl) + cm * v[m], 0.0) if dl < -bl else 0.0)
            out[i] = -f
        return out

    def accel(self, t, q, qd):
        return self.accel_and_forces(t, q, qd)[0]

    def accel_and_forces(self, t, q, qd):
        """The accelerations and the nonlinear forces (:meth:`forces`) at time ``t``."""
        th = self.omega * (t - self.t0)
        exc, kin = self.excitation, self.kinematics
        tt = np.array([t])
        f = self.F + exc.B @ exc.values(tt, kin, kin.angle(tt))[0]
        fnl = self.forces(q, qd, th)
        return self.M_inv @ (f - self.C @ qd - self.K @ q + self.G.T @ fnl), fnl

    def solve(self, t_eval, max_step=np.inf, rtol=1e-9, atol_scale=1.0):
        """Sensor accelerations and nonlinear forces at ``t_eval``; ``atol_scale`` scales the absolute
        tolerances (1e-14 m on displacements, 1e-10 m/s on velocities)."""
        n = len(self.M)
        y0 = np.concatenate([self.q_s, np.zeros(n)])
        atol = atol_scale * np.concatenate([np.full(n, 1e-14), np.full(n, 1e-10)])
        sol = solve_ivp(lambda t, y: np.concatenate([y[n:], self.accel(t, y[:n], y[n:])]), (self.t0, t_eval[-1]),
                        y0, method="DOP853", t_eval=t_eval, rtol=rtol, atol=atol, max_step=max_step)
        assert sol.success, sol.message
        acc, frc = map(np.array, zip(*(self.accel_and_forces(t, y[:n], y[n:]) for t, y in zip(sol.t, sol.y.T))))
        return acc @ self.sensor_rows.T, frc

    def errors(self, rec):
        """Relative rms errors of ``rec``'s internal sensor accelerations and of its nonlinear forces'
        fluctuation about the statics against this reference (steps no longer than the loop's), and
        the reference forces."""
        d = rec.diagnostics
        t = d["t_internal"]
        acc, frc = self.solve(t, max_step=t[1] - t[0])
        static = -d["force_model"].f_s
        return rel_rms(d["accel_internal"], acc), rel_rms(d["forces"] - static, -frc - static), frc
