"""Fixed-step exponential (modal) integrator: exact for the linear part, predictor-corrector for the
nonlinear forces. The one hot loop of the project, compiled with numba.

The linearised first-order system ``s' = A s + B u(t)`` (``s = [x; x']``, ``A`` from ``M, C0, K0``) is
diagonalised, ``A = V diag(lambda) V^-1``; with ``z = V^-1 s`` each mode obeys ``z_k' = lambda_k z_k +
(P u)_k``. For forces linear in time over a step of length h (first-order hold) the update is exact
(Nigam & Jennings 1969; Cox & Matthews 2002, ETD):

    z_{n+1} = e^{lambda h} z_n + (I_0 - I_1) P u_n + I_1 P u_{n+1},
    I_0 = (e^{lambda h} - 1) / lambda,   I_1 = (e^{lambda h} - 1 - lambda h) / (lambda^2 h).

``u_{n+1}`` depends on the state through the nonlinear forces: it is evaluated once per step at the
predicted state ``e^{lambda h} z_n + I_0 P u_n`` (PEC; second order, one force evaluation per step).
Only conjugate-pair representatives are kept: ``s = Re(sum_k w_k V_k z_k)`` with ``w_k = 2`` for a
complex pair and 1 for a real (overdamped) mode.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numba
import numpy as np
from scipy.linalg import eig

from .bearing import contact_share

_contact_share = numba.njit(inline="always")(contact_share)

_FASTMATH = {"contract", "reassoc", "arcp", "nsz"}  # keeps NaN/Inf semantics for divergence checks


@dataclass(frozen=True)
class ModalSystem:
    lam: np.ndarray  # (m,) complex eigenvalues kept
    weight: np.ndarray  # (m,) 2 for a conjugate pair, 1 for a real mode
    E: np.ndarray  # (m,) e^{lambda h}
    I0: np.ndarray
    I1: np.ndarray
    P: np.ndarray  # (m, n_c) modal input matrix
    R: np.ndarray  # (n_r, m) readout rows: generalised coordinates then mesh velocities
    S: np.ndarray  # (n_s, m) sensor acceleration rows, then velocity rows
    D: np.ndarray  # (n_s, n_c) sensor feedthrough
    h: float


def etd_coefficients(lam: np.ndarray, h: float):
    """``e^{lambda h}``, ``I_0`` and ``I_1`` of the first-order-hold update (series for small lambda h)."""
    x = lam * h
    E = np.exp(x)
    small = np.abs(x) < 1e-3
    xs = np.where(small, 1.0, x)
    I0 = np.where(small, h * (1 + x / 2 + x**2 / 6 + x**3 / 24), (E - 1) / np.where(small, 1.0, lam))
    I1 = np.where(small, h * (0.5 + x / 6 + x**2 / 24 + x**3 / 120), h * (E - 1 - xs) / xs**2)
    return E, I0, I1


def modal_system(M: np.ndarray, K0: np.ndarray, C0: np.ndarray, B: np.ndarray, readout: np.ndarray,
                 velocity_readout: np.ndarray, sensors: np.ndarray, h: float,
                 velocities: np.ndarray | None = None) -> ModalSystem:
    """Diagonalise the linearised model ``M x'' + C0 x' + K0 x = B u`` (``M`` diagonal, given as a
    vector, or a full symmetric matrix) for step ``h``; ``readout`` and ``velocity_readout`` are rows
    over the DOFs whose displacement / velocity the force model needs, ``sensors`` rows whose
    acceleration is recorded, and ``velocities`` rows whose velocity is recorded after them."""
    n = len(M)

    def solve(X):  # M^-1 X
        return X / M[:, None] if M.ndim == 1 else np.linalg.solve(M, X)

    A = np.block([[np.zeros((n, n)), np.eye(n)], [-solve(K0), -solve(C0)]])
    lam, V = eig(A)
    scale = np.maximum(np.abs(lam), 1.0)
    keep = lam.imag > 1e-9 * scale
    real = np.abs(lam.imag) <= 1e-9 * scale
    if 2 * keep.sum() + real.sum() != 2 * n:
        raise RuntimeError("modal_system: eigenvalues are not in conjugate pairs")
    Vinv = np.linalg.inv(V)
    sel = keep | real
    w = np.where(keep[sel], 2.0, 1.0)
    lam_k, V_k = lam[sel], V[:, sel]
    Bm = solve(B)
    P = Vinv[sel][:, n:] @ Bm
    R = np.vstack([readout @ V_k[:n], velocity_readout @ V_k[n:]]) * w
    velocities = np.zeros((0, n)) if velocities is None else velocities
    S = np.vstack([(sensors @ V_k[n:]) * (w * lam_k), (velocities @ V_k[n:]) * w])
    D = np.vstack([sensors @ Bm, np.zeros((len(velocities), Bm.shape[1]))])
    E, I0, I1 = etd_coefficients(lam_k, h)
    return ModalSystem(lam_k, w, E, I0, I1, P, R, S, D, h)


class Modal(NamedTuple):
    """The modal update of :func:`run_block` as real arrays over ``[Re z; Im z]``: row 0 of ``E, I0,
    I1`` for the step, row 1 for its refinement into sub-steps; ``PT = [Re P, Im P]^T`` over the
    nonlinear forces, ``R`` the readout of their coordinates and the mesh velocities, ``S`` and
    ``D`` the sensor rows and their feedthrough of the nonlinear forces."""

    E_re: np.ndarray
    E_im: np.ndarray
    I0_re: np.ndarray
    I0_im: np.ndarray
    I1_re: np.ndarray
    I1_im: np.ndarray
    PT: np.ndarray
    R: np.ndarray
    S: np.ndarray
    D: np.ndarray


class ForceModel(NamedTuple):
    """The bearing and mesh force model as flat arrays, in the mirrored bearing frames, with every
    angle linear in the input shaft angle ``theta`` measured from the start of the integration."""

    xi_s: np.ndarray  # (n_g,) static generalised coordinates
    f_s: np.ndarray  # (n_g,) static nonlinear forces
    Kt: np.ndarray  # (n_g, n_g) their linearisation, moved into the linear part
    # bearings (n_b) and their balls (jmax = most balls in all rows of one bearing)
    hertz: np.ndarray  # N/m^1.5 per ball
    clearance: np.ndarray  # m (negative: preload)
    cos_alpha: np.ndarray
    n_j: np.ndarray  # int64, balls in all rows
    ball_off: np.ndarray  # (n_b, jmax) each ball's angle from the cage angle
    ball_cos: np.ndarray  # its cos and sin
    ball_sin: np.ndarray
    ball_gap: np.ndarray  # (n_b, jmax) m, each ball's diameter deficit (a larger ball: negative)
    ellipse: np.ndarray  # (n_b, 2) squared contact half-width across per metre of approach (m), outer and inner race
    # (n_b, n_sf + 1) race surface depth over one turn, the last point repeating the first (m; waviness, roughness)
    surf_outer: np.ndarray  # the outer race's
    surf_inner: np.ndarray  # the inner race's, over one turn of the ring
    surf_max: np.ndarray  # (n_b,) largest |outer| + |inner| depth: a ball further off contact skips the lookup
    # (n_b, n_sf + 1) the roughness a faulty bearing's defects add to its races (m; zero elsewhere), and its largest
    damage_outer: np.ndarray
    damage_inner: np.ndarray
    damage_max: np.ndarray  # (n_b,)
    cage0: np.ndarray  # (n_b,) cage angle = cage0 + cage_rate theta + cage wander
    cage_rate: np.ndarray
    ring_rate: np.ndarray  # (n_b,) inner-ring angle per radian of theta
    # defects (n_d)
    d_bearing: np.ndarray  # int64
    d_kind: np.ndarray  # int64: 0 outer race, 1 inner race, 2 ball
    d_first: np.ndarray  # int64, first ball index of the defect's row
    d_count: np.ndarray  # int64, balls in the row
    d_ball: np.ndarray  # int64, faulty ball (ball faults)
    d_extent: np.ndarray  # rad
    d_width: np.ndarray  # (n_d,) m across the rolling direction
    d_reach: np.ndarray  # (n_d,) m: a defect whose centre is further off the contact's cannot touch it
    d_table: np.ndarray  # (n_d, n_pts) depth (m), entry first in the direction of travel
    d_steep: np.ndarray  # (n_d, n_pts) int8: a ball at this table point makes the next step refined
    d_pos0: np.ndarray  # (n_d,) defect angle (inner race) or ball spin angle = d_pos0 + d_rate theta
    d_rate: np.ndarray
    # meshes (n_m)
    backlash: np.ndarray
    c_mesh: np.ndarray
    k_table: np.ndarray  # (n_m, n_k) mesh stiffness over one period (N/m)
    e_table: np.ndarray  # (n_m, n_k) profile deviation (m)
    k_healthy: np.ndarray  # (n_m, n_k) the same without tooth faults (for the fault's share of the force)
    e_healthy: np.ndarray
    mesh_faulty: np.ndarray  # (n_m,) int8
    mesh_period: np.ndarray  # int64, table length in use per mesh
    mesh_phase0: np.ndarray  # (n_m,) table position = mesh_phase0 + mesh_rate theta
    mesh_rate: np.ndarray


class Inputs(NamedTuple):
    """Time-dependent inputs of one block, at its start and at each step's end (``n + 1`` rows)."""

    theta: np.ndarray  # (n+1,) input shaft angle from the start (rad)
    pext: np.ndarray  # (n+1, 2m) modal projection P_ext f_ext of the external forces
    cage: np.ndarray  # (n+1, n_b) cage wander: random deviation of each cage angle (rad)
    offset: np.ndarray  # (n+1, n_d, 2) m, each defect's centre off the contact track (ball faults: outer, inner race)
    spin: np.ndarray  # (n+1, n_d) random deviation of a ball defect's spin angle (rad; 0 for race defects)


class State(NamedTuple):
    """What the loop carries from block to block, updated in place."""

    z: np.ndarray  # (2m,) modal state [Re z; Im z]
    pu: np.ndarray  # (2m,) P u_n of the last step, same layout
    refine: np.ndarray  # int64 [flag, sub-steps]: refine the next step (a ball on a steep defect part)
    force_sum: np.ndarray  # (n_g,) sum of each nonlinear force over the steps
    force_sq: np.ndarray  # (n_g,) sum of its squares
    fault_sq: np.ndarray  # (n_g,) sum of the squared force change a defect or tooth fault causes


@numba.njit(cache=True, fastmath=_FASTMATH)
def run_block(md, fm, inp, st, sens_out, force_out, init):
    """Advance ``len(inp.theta) - 1`` steps of the modal model ``md`` with forces ``fm`` from state
    ``st``, writing the sensor rows into ``sens_out`` (and, when it has a row per step, the nonlinear
    forces into ``force_out``). A step is refined into ``st.refine[1]`` sub-steps when at the
    previous evaluation a ball sat on a steep part of a defect (``d_steep``): the force history
    through a spall's abrupt exit is then sampled finely enough. With ``init`` only ``st.pu`` is
    set, from the forces at ``st.z`` and the inputs at index 0. Returns the number of steps
    completed (fewer when a sensor value is not finite).

    Generalised forces ``u``: the bearings' Hertz forces (x, y each) and the mesh forces minus their
    static values plus their linearisation (see :mod:`datagen.sim.statics`); the external forces
    enter through ``inp.pext``, their sensor feedthrough is added by the caller."""
    z, pu, refine = st.z, st.pu, st.refine
    m = md.E_re.shape[1]
    n_steps = 1 if init else inp.theta.shape[0] - 1
    n_c = md.PT.shape[0]
    n_s = md.S.shape[0]
    n_b = fm.hertz.shape[0]
    n_m = fm.backlash.shape[0]
    n_d = fm.d_bearing.shape[0]
    n_pts = fm.d_table.shape[1]
    n_sf = fm.surf_outer.shape[1] - 1
    two_pi = 2.0 * np.pi
    inv_two_pi = 1.0 / two_pi
    u = np.zeros(n_c)
    jmax = fm.ball_cos.shape[1]
    depth = np.zeros(jmax)  # per ball: depth of the defects under it, the strip they cover across, its race
    lo = np.zeros(jmax)
    hi = np.zeros(jmax)
    ell = np.zeros(jmax)
    xi = np.zeros(md.R.shape[0])
    fout = np.zeros(n_c)
    ffault = np.zeros(n_c)
    p = np.zeros(2 * m)
    npu = np.zeros(2 * m)
    record = force_out.shape[0] == n_steps
    for step in range(n_steps):
        n_sub = refine[1] if refine[0] else 1
        row = 1 if refine[0] else 0
        refine[0] = 0
        for sub in range(n_sub):
            w = (sub + 1.0) / n_sub
            i_a = 0 if init else step
            i_b = 0 if init else step + 1
            wa = 1.0 if init else 1.0 - w
            th = inp.theta[i_a] * wa + inp.theta[i_b] * (1.0 - wa)
            # predictor: zero-order hold of the forces over the step
            for k in range(m):
                if init:
                    p[k], p[m + k] = z[k], z[m + k]
                else:
                    zr, zi, ur, ui = z[k], z[m + k], pu[k], pu[m + k]
                    p[k] = md.E_re[row, k] * zr - md.E_im[row, k] * zi + md.I0_re[row, k] * ur - md.I0_im[row, k] * ui
                    p[m + k] = md.E_re[row, k] * zi + md.E_im[row, k] * zr + md.I0_re[row, k] * ui + md.I0_im[row, k] * ur
            for r in range(md.R.shape[0]):
                acc = 0.0
                for k in range(2 * m):
                    acc += md.R[r, k] * p[k]
                xi[r] = acc
            # bearings
            for b in range(n_b):
                nj = fm.n_j[b]
                phi_c = fm.cage0[b] + fm.cage_rate[b] * th + inp.cage[i_a, b] * wa + inp.cage[i_b, b] * (1.0 - wa)
                ring = fm.ring_rate[b] * th
                faulty = False
                for d in range(n_d):
                    if fm.d_bearing[d] != b:
                        continue
                    if not faulty:
                        for j in range(nj):
                            depth[j] = 0.0
                            lo[j] = np.inf
                            hi[j] = -np.inf
                        faulty = True
                    ext_d = fm.d_extent[d]
                    pos0 = fm.d_pos0[d] + fm.d_rate[d] * th + inp.spin[i_a, d] * wa + inp.spin[i_b, d] * (1.0 - wa)
                    ball = fm.d_kind[d] == 2
                    j_lo = fm.d_first[d] + fm.d_ball[d] if ball else fm.d_first[d]
                    j_hi = j_lo + 1 if ball else fm.d_first[d] + fm.d_count[d]
                    for j in range(j_lo, j_hi):
                        for half in range(2 if ball else 1):
                            if ball:  # the spot on the ball faces the outer race, half a turn later the inner
                                rel = pos0 + np.pi * half
                            else:
                                rel = phi_c + fm.ball_off[b, j] - pos0
                            rel -= two_pi * np.floor(rel * inv_two_pi)
                            off = inp.offset[i_a, d, half] * wa + inp.offset[i_b, d, half] * (1.0 - wa)
                            if rel < ext_d and abs(off) < fm.d_reach[d]:
                                x = rel / ext_d * (n_pts - 1)
                                i0 = min(int(x), n_pts - 2)
                                fr = x - i0
                                depth[j] += fm.d_table[d, i0] * (1.0 - fr) + fm.d_table[d, i0 + 1] * fr
                                lo[j] = min(lo[j], off - 0.5 * fm.d_width[d])
                                hi[j] = max(hi[j], off + 0.5 * fm.d_width[d])
                                # the race it meets: outer for outer-race defects and the ball's outward half
                                ell[j] = fm.ellipse[b, 1 if fm.d_kind[d] == 1 or (ball and half == 1) else 0]
                                if fm.d_steep[d, i0]:
                                    refine[0] = 1
                dx = xi[2 * b] + fm.xi_s[2 * b]
                dy = xi[2 * b + 1] + fm.xi_s[2 * b + 1]
                ca = fm.cos_alpha[b]
                cl = fm.clearance[b]
                smax = fm.surf_max[b]
                dmax = fm.damage_max[b]
                cc = np.cos(phi_c)
                sc = np.sin(phi_c)
                ax = dx * cc + dy * sc  # the deflection in the cage frame, where the balls' directions are fixed
                ay = dy * cc - dx * sc
                turn_o = phi_c * inv_two_pi  # the cage's angle over the outer race and over the inner ring, in turns
                turn_i = (phi_c - ring) * inv_two_pi
                fx = 0.0
                fy = 0.0
                fx0 = 0.0
                fy0 = 0.0
                for j in range(nj):
                    bc = fm.ball_cos[b, j]
                    bs = fm.ball_sin[b, j]
                    dlt = ax * bc + ay * bs - cl - fm.ball_gap[b, j]
                    if dlt + smax + dmax <= 0.0:  # off contact whatever the surfaces and defects
                        continue
                    io, jn, fo, fn = 0, 0, 0.0, 0.0
                    if smax + dmax > 0.0:  # race surfaces under the ball: outer fixed, inner turning with the ring
                        # the ball's angle in turns once: written into both sums, fast-math let LLVM factor 1/2pi
                        # out of each (one more multiply per ball, spills; 1.6-3 % of the step)
                        ball_turn = fm.ball_off[b, j] * inv_two_pi
                        a = turn_o + ball_turn
                        xo = (a - np.floor(a)) * n_sf
                        a = turn_i + ball_turn
                        xn = (a - np.floor(a)) * n_sf
                        io = min(int(xo), n_sf - 1)
                        jn = min(int(xn), n_sf - 1)
                        fo = xo - io
                        fn = xn - jn
                        dlt -= (fm.surf_outer[b, io] * (1.0 - fo) + fm.surf_outer[b, io + 1] * fo
                                + fm.surf_inner[b, jn] * (1.0 - fn) + fm.surf_inner[b, jn + 1] * fn)
                    h = max(dlt * ca, 0.0)
                    q = h * np.sqrt(h)
                    if faulty:
                        fx0 += q * bc
                        fy0 += q * bs
                        if dmax > 0.0:  # the races as the defects' debris left them
                            dlt -= (fm.damage_outer[b, io] * (1.0 - fo) + fm.damage_outer[b, io + 1] * fo
                                    + fm.damage_inner[b, jn] * (1.0 - fn) + fm.damage_inner[b, jn + 1] * fn)
                            h = max(dlt * ca, 0.0)
                            q = h * np.sqrt(h)
                        if depth[j] != 0.0:
                            # the share of the contact over the defect loses the defect's depth, the rest keeps its approach
                            eta = _contact_share(0.5 * (lo[j] + hi[j]), hi[j] - lo[j], np.sqrt(ell[j] * h))
                            hd = max((dlt - depth[j]) * ca, 0.0)
                            q = (1.0 - eta) * q + eta * hd * np.sqrt(hd)
                    fx += q * bc
                    fy += q * bs
                fx, fy = cc * fx - sc * fy, sc * fx + cc * fy
                fx0, fy0 = (cc * fx0 - sc * fy0, sc * fx0 + cc * fy0) if faulty else (fx, fy)
                kb = fm.hertz[b] * ca
                fout[2 * b] = kb * fx
                fout[2 * b + 1] = kb * fy
                ffault[2 * b] = kb * (fx - fx0)
                ffault[2 * b + 1] = kb * (fy - fy0)
                u[2 * b] = -kb * fx - fm.f_s[2 * b]
                u[2 * b + 1] = -kb * fy - fm.f_s[2 * b + 1]
            # gear meshes: contact, separation inside the backlash, back-flank contact
            for mm in range(n_m):
                i = 2 * n_b + mm
                v = xi[n_c + mm]
                period = fm.mesh_period[mm]
                pos = fm.mesh_phase0[mm] + fm.mesh_rate[mm] * th
                pos -= period * np.floor(pos / period)
                i0 = int(pos)
                fr = pos - i0
                i1 = i0 + 1 if i0 + 1 < period else 0
                f = _mesh_force(fm.k_table[mm, i0] * (1.0 - fr) + fm.k_table[mm, i1] * fr,
                                xi[i] + fm.xi_s[i] - (fm.e_table[mm, i0] * (1.0 - fr) + fm.e_table[mm, i1] * fr),
                                v, fm.c_mesh[mm], fm.backlash[mm])
                ffault[i] = 0.0
                if fm.mesh_faulty[mm]:
                    ffault[i] = f - _mesh_force(
                        fm.k_healthy[mm, i0] * (1.0 - fr) + fm.k_healthy[mm, i1] * fr,
                        xi[i] + fm.xi_s[i] - (fm.e_healthy[mm, i0] * (1.0 - fr) + fm.e_healthy[mm, i1] * fr),
                        v, fm.c_mesh[mm], fm.backlash[mm])
                fout[i] = f
                u[i] = -f - fm.f_s[i] + fm.c_mesh[mm] * v
            for r in range(n_c):
                acc = 0.0
                for c in range(n_c):
                    acc += fm.Kt[r, c] * xi[c]
                u[r] += acc
            # corrector: first-order hold between the forces at both ends of the step
            for k in range(2 * m):
                npu[k] = inp.pext[i_a, k] * wa + inp.pext[i_b, k] * (1.0 - wa)
            for c in range(n_c):
                uc = u[c]
                for k in range(2 * m):
                    npu[k] += md.PT[c, k] * uc
            if init:
                for k in range(2 * m):
                    pu[k] = npu[k]
                return 0
            for k in range(m):
                dr = npu[k] - pu[k]
                di = npu[m + k] - pu[m + k]
                z[k] = p[k] + md.I1_re[row, k] * dr - md.I1_im[row, k] * di
                z[m + k] = p[m + k] + md.I1_re[row, k] * di + md.I1_im[row, k] * dr
            for k in range(2 * m):
                pu[k] = npu[k]
        ok = True
        for s in range(n_s):
            a = 0.0
            for k in range(2 * m):
                a += md.S[s, k] * z[k]
            for c in range(n_c):
                a += md.D[s, c] * u[c]
            sens_out[step, s] = a
            ok = ok and np.isfinite(a)
        for r in range(n_c):
            st.force_sum[r] += fout[r]
            st.force_sq[r] += fout[r] * fout[r]
            st.fault_sq[r] += ffault[r] * ffault[r]
            if record:
                force_out[step, r] = fout[r]
        if not ok:
            return step
    return n_steps


@numba.njit(cache=True, fastmath=_FASTMATH, inline="always")
def _mesh_force(k, dl, v, c, backlash):
    """Mesh force of stiffness ``k`` at deflection ``dl`` and velocity ``v``: contact (never pulling),
    separation inside the backlash, back-flank contact beyond it."""
    if dl > 0.0:
        return max(k * dl + c * v, 0.0)
    if dl < -backlash:
        return min(k * (dl + backlash) + c * v, 0.0)
    return 0.0


def modal_arrays(system: ModalSystem, n_c: int, n_sub: int) -> tuple[Modal, np.ndarray, np.ndarray]:
    """The :class:`Modal` arrays of ``system`` over its first ``n_c`` inputs (the nonlinear forces),
    coefficients for the step and for its refinement into ``n_sub`` sub-steps; and for the remaining
    (external) inputs ``[Re P; Im P]`` (2m, n_ext) and the sensor feedthrough (n_s, n_ext)."""
    c = np.ascontiguousarray
    split = lambda A: c(np.hstack([A.real, -A.imag]))  # noqa: E731  rows acting on [Re z; Im z]
    coef = [etd_coefficients(system.lam, system.h), etd_coefficients(system.lam, system.h / n_sub)]
    rows = [c(np.vstack([cf[i] for cf in coef])) for i in range(3)]
    P = np.vstack([system.P.real, system.P.imag])
    md = Modal(rows[0].real.copy(), rows[0].imag.copy(), rows[1].real.copy(), rows[1].imag.copy(),
               rows[2].real.copy(), rows[2].imag.copy(), c(P[:, :n_c].T), split(system.R), split(system.S),
               c(system.D[:, :n_c]))
    return md, c(P[:, n_c:]), c(system.D[:, n_c:])


def new_state(md: Modal) -> State:
    n_c = md.PT.shape[0]
    return State(np.zeros(md.PT.shape[1]), np.zeros(md.PT.shape[1]), np.array([0, 1], dtype=np.int64),
                 np.zeros(n_c), np.zeros(n_c), np.zeros(n_c))


def initial_forces(md: Modal, fm: ForceModel, inp: Inputs, st: State) -> None:
    """Set ``st.pu`` to ``P u_0`` at the state ``st.z`` and the inputs at index 0 of ``inp``, and
    ``st.refine[0]`` for the first step."""
    run_block(md, fm, inp, st, np.zeros((1, md.S.shape[0])), np.zeros((0, md.PT.shape[0])), True)
