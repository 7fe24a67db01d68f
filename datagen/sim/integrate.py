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

import numba
import numpy as np
from scipy.linalg import eig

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


@dataclass
class ForceModel:
    """Everything the compiled force evaluation needs, as flat arrays (see :mod:`datagen.sim.simulate`)."""

    xi_s: np.ndarray  # (n_g,)
    f_s: np.ndarray  # (n_g,)
    Kt: np.ndarray  # (n_g, n_g)
    # bearings (n_b) and their balls (max n_j per bearing)
    hertz: np.ndarray
    clearance: np.ndarray
    cos_alpha: np.ndarray
    n_j: np.ndarray  # int64, balls in all rows
    ball_off: np.ndarray  # (n_b, n_j) current angular offset of each ball from the cage angle (state)
    ball_cos: np.ndarray  # (n_b, n_j) cos and sin of ball_off (state)
    ball_sin: np.ndarray
    slip_rev: np.ndarray  # (n_b, n_j) int64, index of the slip draw in use (state)
    next_thr: np.ndarray  # (n_b, n_j) cage angle at which the next draw starts (state)
    base_off: np.ndarray  # (n_b, n_j) kinematic offset
    slip: np.ndarray  # (n_b, n_rev, n_j) slip draws (rad)
    # defects (n_d)
    d_bearing: np.ndarray  # int64
    d_kind: np.ndarray  # int64: 0 outer race, 1 inner race, 2 ball
    d_first: np.ndarray  # int64, first ball index of the defect's row
    d_count: np.ndarray  # int64, balls in the row
    d_ball: np.ndarray  # int64, faulty ball (ball faults)
    d_extent: np.ndarray  # rad
    d_table: np.ndarray  # (n_d, n_pts) depth (m), entry first in the direction of travel
    d_steep: np.ndarray  # (n_d, n_pts) int8: a ball at this table point makes the next step refined
    # meshes (n_m)
    backlash: np.ndarray
    c_mesh: np.ndarray
    k_table: np.ndarray  # (n_m, n_k) mesh stiffness over one period (N/m)
    e_table: np.ndarray  # (n_m, n_k) profile deviation (m)
    mesh_period: np.ndarray  # int64, table length in use per mesh
    # kinematics, linear in the input shaft angle theta (rad, from the start):
    cage0: np.ndarray  # (n_b,) cage angle = cage0 + cage_rate theta
    cage_rate: np.ndarray
    d_pos0: np.ndarray  # (n_d,) defect angle (inner race) or ball spin angle = d_pos0 + d_rate theta
    d_rate: np.ndarray
    mesh_phase0: np.ndarray  # (n_m,) table position = mesh_phase0 + mesh_rate theta
    mesh_rate: np.ndarray


@numba.njit(cache=True, fastmath=_FASTMATH)
def run_block(z, pu, E_re, E_im, I0_re, I0_im, I1_re, I1_im, PT, R, S, D, xi_s, f_s, Kt, hertz, clearance,
              cos_alpha, n_j, ball_off, ball_cos, ball_sin, slip_rev, next_thr, base_off, slip, d_bearing, d_kind,
              d_first, d_count, d_ball, d_extent, d_table, d_steep, backlash, c_mesh, k_table, e_table, mesh_period,
              cage0, cage_rate, d_pos0, d_rate, mesh_phase0, mesh_rate, theta, ext, sens_out, force_out, force_sum,
              refine, init):
    """Advance ``len(theta) - 1`` steps from modal state ``z = [Re z; Im z]``; ``pu`` carries
    ``P u_n`` (same layout) between calls. ``theta`` (input shaft angle) and ``ext`` (external load
    channels) hold their values at the block's start and at each step's end. Row 0 of the
    coefficients ``E, I0, I1`` is for the step, row 1 for its refinement into ``refine[1]`` sub-steps,
    used when at the previous evaluation a ball sat on a steep part of a defect (``d_steep``;
    ``refine[0]`` carries that flag between calls): the force history through a spall's abrupt exit
    is then sampled finely enough. ``PT = [Re P, Im P]^T`` (n_c, 2m), ``R`` and ``S`` real rows over
    ``[Re z; Im z]``. With ``init`` only ``pu`` is set, from the forces at ``z`` and the inputs at
    index 0. Returns the number of steps completed (fewer when a sensor value is not finite).

    Generalised forces: ``u = [g; ext]``, ``g`` the bearings' Hertz forces (x, y each) and the mesh
    forces minus their static values plus their linearisation (see :mod:`datagen.sim.statics`)."""
    m = E_re.shape[1]
    n_steps = 1 if init else theta.shape[0] - 1
    n_c = PT.shape[0]
    n_s = S.shape[0]
    n_g = xi_s.shape[0]
    n_b = hertz.shape[0]
    n_m = backlash.shape[0]
    n_pts = d_table.shape[1]
    two_pi = 2.0 * np.pi
    inv_two_pi = 1.0 / two_pi
    u = np.zeros(n_c)
    depth = np.zeros(ball_off.shape[1])
    xi = np.zeros(R.shape[0])
    fout = np.zeros(n_g)
    p = np.zeros(2 * m)
    npu = np.zeros(2 * m)
    record = force_out.shape[0] == n_steps
    n_e = ext.shape[1]
    for step in range(n_steps):
        n_sub = refine[1] if refine[0] else 1
        row = 1 if refine[0] else 0
        refine[0] = 0
        for sub in range(n_sub):
            w = (sub + 1.0) / n_sub
            th = theta[0] if init else theta[step] + (theta[step + 1] - theta[step]) * w
            # predictor: zero-order hold of the forces over the step
            for k in range(m):
                if init:
                    p[k], p[m + k] = z[k], z[m + k]
                else:
                    zr, zi, ur, ui = z[k], z[m + k], pu[k], pu[m + k]
                    p[k] = E_re[row, k] * zr - E_im[row, k] * zi + I0_re[row, k] * ur - I0_im[row, k] * ui
                    p[m + k] = E_re[row, k] * zi + E_im[row, k] * zr + I0_re[row, k] * ui + I0_im[row, k] * ur
            for r in range(R.shape[0]):
                acc = 0.0
                for k in range(2 * m):
                    acc += R[r, k] * p[k]
                xi[r] = acc
            # bearings
            for b in range(n_b):
                nj = n_j[b]
                phi_c = cage0[b] + cage_rate[b] * th
                for j in range(nj):
                    if phi_c >= next_thr[b, j]:  # the ball passes the unloaded side: next slip draw
                        slip_rev[b, j] += 1
                        ball_off[b, j] = base_off[b, j] + slip[b, slip_rev[b, j], j]
                        ball_cos[b, j] = np.cos(ball_off[b, j])
                        ball_sin[b, j] = np.sin(ball_off[b, j])
                        next_thr[b, j] += two_pi
                faulty = False
                for d in range(d_bearing.shape[0]):
                    if d_bearing[d] != b:
                        continue
                    if not faulty:
                        for j in range(nj):
                            depth[j] = 0.0
                        faulty = True
                    ext_d = d_extent[d]
                    pos0 = d_pos0[d] + d_rate[d] * th
                    ball = d_kind[d] == 2
                    lo = d_first[d] + d_ball[d] if ball else d_first[d]
                    hi = lo + 1 if ball else d_first[d] + d_count[d]
                    for j in range(lo, hi):
                        for half in range(2 if ball else 1):
                            if ball:  # the spot on the ball faces the outer race, half a turn later the inner
                                rel = pos0 + np.pi * half
                                rel -= two_pi * np.floor(rel * inv_two_pi)
                            else:
                                rel = phi_c + ball_off[b, j] - pos0
                                rel -= two_pi * np.floor(rel * inv_two_pi)
                            if rel < ext_d:
                                x = rel / ext_d * (n_pts - 1)
                                i0 = min(int(x), n_pts - 2)
                                fr = x - i0
                                depth[j] += d_table[d, i0] * (1.0 - fr) + d_table[d, i0 + 1] * fr
                                if d_steep[d, i0]:
                                    refine[0] = 1
                dx = xi[2 * b] + xi_s[2 * b]
                dy = xi[2 * b + 1] + xi_s[2 * b + 1]
                ca = cos_alpha[b]
                cl = clearance[b]
                cc = np.cos(phi_c)
                sc = np.sin(phi_c)
                fx = 0.0
                fy = 0.0
                for j in range(nj):
                    cj = cc * ball_cos[b, j] - sc * ball_sin[b, j]
                    sj = sc * ball_cos[b, j] + cc * ball_sin[b, j]
                    dlt = dx * cj + dy * sj - cl
                    if faulty:
                        dlt -= depth[j]
                    dlt = max(dlt * ca, 0.0)
                    q = dlt * np.sqrt(dlt)
                    fx += q * cj
                    fy += q * sj
                kb = hertz[b] * ca
                fout[2 * b] = kb * fx
                fout[2 * b + 1] = kb * fy
                u[2 * b] = -kb * fx - f_s[2 * b]
                u[2 * b + 1] = -kb * fy - f_s[2 * b + 1]
            # gear meshes: contact, separation inside the backlash, back-flank contact
            for mm in range(n_m):
                i = 2 * n_b + mm
                v = xi[n_g + mm]
                period = mesh_period[mm]
                pos = mesh_phase0[mm] + mesh_rate[mm] * th
                pos -= period * np.floor(pos / period)
                i0 = int(pos)
                fr = pos - i0
                i1 = i0 + 1 if i0 + 1 < period else 0
                k = k_table[mm, i0] * (1.0 - fr) + k_table[mm, i1] * fr
                dl = xi[i] + xi_s[i] - (e_table[mm, i0] * (1.0 - fr) + e_table[mm, i1] * fr)
                f = 0.0
                if dl > 0.0:
                    f = max(k * dl + c_mesh[mm] * v, 0.0)
                elif dl < -backlash[mm]:
                    f = min(k * (dl + backlash[mm]) + c_mesh[mm] * v, 0.0)
                fout[i] = f
                u[i] = -f - f_s[i] + c_mesh[mm] * v
            for r in range(n_g):
                acc = 0.0
                for c in range(n_g):
                    acc += Kt[r, c] * xi[c]
                u[r] += acc
            for e in range(n_e):
                u[n_g + e] = ext[0, e] if init else ext[step, e] + (ext[step + 1, e] - ext[step, e]) * w
            # corrector: first-order hold between the forces at both ends of the step
            for k in range(2 * m):
                npu[k] = 0.0
            for c in range(n_c):
                uc = u[c]
                for k in range(2 * m):
                    npu[k] += PT[c, k] * uc
            if init:
                for k in range(2 * m):
                    pu[k] = npu[k]
                return 0
            for k in range(m):
                dr = npu[k] - pu[k]
                di = npu[m + k] - pu[m + k]
                z[k] = p[k] + I1_re[row, k] * dr - I1_im[row, k] * di
                z[m + k] = p[m + k] + I1_re[row, k] * di + I1_im[row, k] * dr
            for k in range(2 * m):
                pu[k] = npu[k]
        ok = True
        for s in range(n_s):
            a = 0.0
            for k in range(2 * m):
                a += S[s, k] * z[k]
            for c in range(n_c):
                a += D[s, c] * u[c]
            sens_out[step, s] = a
            ok = ok and np.isfinite(a)
        for r in range(n_g):
            force_sum[r] += fout[r]
            if record:
                force_out[step, r] = fout[r]
        if not ok:
            return step
    return n_steps


def kernel_arrays(system: ModalSystem, fm: ForceModel, n_sub: int) -> tuple:
    """The constant arguments of :func:`run_block` after the state, in order; coefficients for the
    step and for its refinement into ``n_sub`` sub-steps."""
    c = np.ascontiguousarray
    split = lambda A: c(np.hstack([A.real, -A.imag]))  # noqa: E731  rows acting on [Re z; Im z]
    coef = [etd_coefficients(system.lam, system.h), etd_coefficients(system.lam, system.h / n_sub)]
    rows = [c(np.vstack([cf[i] for cf in coef])) for i in range(3)]
    return (rows[0].real.copy(), rows[0].imag.copy(), rows[1].real.copy(), rows[1].imag.copy(), rows[2].real.copy(),
            rows[2].imag.copy(), c(np.vstack([system.P.real, system.P.imag]).T), split(system.R), split(system.S),
            c(system.D), fm.xi_s, fm.f_s, fm.Kt, fm.hertz, fm.clearance, fm.cos_alpha, fm.n_j, fm.ball_off,
            fm.ball_cos, fm.ball_sin, fm.slip_rev, fm.next_thr, fm.base_off, fm.slip, fm.d_bearing, fm.d_kind,
            fm.d_first, fm.d_count, fm.d_ball, fm.d_extent, fm.d_table, fm.d_steep, fm.backlash, fm.c_mesh, fm.k_table,
            fm.e_table, fm.mesh_period, fm.cage0, fm.cage_rate, fm.d_pos0, fm.d_rate, fm.mesh_phase0, fm.mesh_rate)


def initial_forces(arrays: tuple, ext0: np.ndarray, refine: np.ndarray) -> np.ndarray:
    """``P u_0`` as ``[Re; Im]`` at zero deviation, theta = 0 and external loads ``ext0``; ``arrays``
    from :func:`kernel_arrays`. Sets ``refine[0]`` for the first step."""
    m, n_s, n_g = arrays[0].shape[1], arrays[8].shape[0], arrays[10].shape[0]
    pu = np.zeros(2 * m)
    run_block(np.zeros_like(pu), pu, *arrays, np.zeros(1), ext0.reshape(1, -1), np.zeros((1, n_s)),
              np.zeros((0, n_g)), np.zeros(n_g), refine, True)
    return pu
