"""Frequency and impulse responses of a full FE model by modal superposition (virtual sensors).

"Approach B" of the high-fidelity mode: the bearing forces of the lumped-model simulation (with
the reduced casing) drive the *full* casing model, whose acceleration at an accelerometer is the
convolution of the forces with impulse responses synthesised from the casing's normal modes.

With the undamped modes ``K phi_r = omega_r^2 M phi_r``, mass-normalised (``Phi^T M Phi = I``,
``Phi^T K Phi = Omega^2``), and modal (proportional) damping ``Phi^T C Phi = diag(2 zeta_r
omega_r)``, the modal coordinates ``u = Phi q`` decouple,

    q_r'' + 2 zeta_r omega_r q_r' + omega_r^2 q_r = phi_r^T f,

and the accelerance (acceleration per force, (m/s^2)/N) from input DOF ``i`` to output DOF ``o``
is the sum of single-degree-of-freedom terms

    A_oi(omega) = sum_r phi_o,r phi_i,r (-omega^2) / (omega_r^2 - omega^2 + 2 i zeta_r omega_r omega).

Keeping only the modes below ``f_max`` truncates the sum; the missing modes still respond
quasi-statically below ``f_max``, with their residual flexibility (Craig & Kurdila 2006, §11.5)

    R_oi = [K^{-1}]_oi - sum_{r kept} phi_o,r phi_i,r / omega_r^2,

which :func:`modal_model` computes (one solve per input with the factorisation of ``K``) and the
accelerance adds as ``-omega^2 R_oi``: exact at ``omega = 0`` and accurate to a few % up to about
half the cut-off, where the truncated sum alone is not.

References
----------
D. J. Ewins, *Modal Testing: Theory, Practice and Application*, 2nd ed., Research Studies Press,
2000, §2.3-2.6 (receptance, mobility and accelerance of MDOF systems, proportional damping).
R. R. Craig, A. J. Kurdila, *Fundamentals of Structural Dynamics*, 2nd ed., Wiley, 2006, ch. 10-11
(mode-superposition, modal damping).
T. Ericsson, A. Ruhe, "The spectral transformation Lanczos method for the numerical solution of
large sparse generalized symmetric eigenvalue problems", Math. Comp. 35 (1980) 1251-1268.
A. V. Oppenheim, R. W. Schafer, *Discrete-Time Signal Processing*, 3rd ed., Pearson, 2010, §4.2
(band-limited sampling of continuous-time systems), §8.7 (linear convolution with the DFT).
"""
from __future__ import annotations

import warnings
from dataclasses import dataclass
from pathlib import Path

import numba
import numpy as np
import scipy.fft
import scipy.sparse as sp

from . import reduction
from .matrices_io import _atomic
from .model import FEModel

_CHUNK = 1 << 22  # complex elements of a (frequencies x modes) block: 64 MiB
_DECAY = np.log(1e8)  # zero padding: the impulse responses decay to 1e-8 of their start
_MAX_PADDING = 1 << 22  # samples of zero padding at most (84 s at 50 kHz)


@dataclass(frozen=True, eq=False)
class ModalModel:
    """Normal modes of a full model sampled at the DOFs where forces act and responses are read.

    ``frequencies`` (n_r,) are the undamped natural frequencies (Hz) in increasing order;
    ``inputs`` (n_in, n_r) and ``outputs`` (n_out, n_r) the rows of the mass-normalised mode
    shapes (``Phi^T M Phi = I``, units kg^-1/2) at the input and output DOFs, named
    ``input_names`` and ``output_names`` (``"output_de.pedestal.x"``, or a sensor's name);
    ``residual`` (n_out, n_in) the residual flexibility of the modes left out (m/N), or ``None``.
    """

    frequencies: np.ndarray
    inputs: np.ndarray
    outputs: np.ndarray
    input_names: tuple[str, ...]
    output_names: tuple[str, ...]
    residual: np.ndarray | None = None

    def __post_init__(self):
        n_r = len(self.frequencies)
        for what, rows, names in (("inputs", self.inputs, self.input_names),
                                  ("outputs", self.outputs, self.output_names)):
            if np.ndim(rows) != 2 or np.shape(rows)[1] != n_r or np.shape(rows)[0] != len(names):
                raise ValueError(f"ModalModel: {what} is {np.shape(rows)}, expected ({len(names)}, {n_r})")

    @property
    def n_modes(self) -> int:
        return len(self.frequencies)


def modal_model(model: FEModel, inputs, outputs, f_max: float) -> ModalModel:
    """All normal modes of ``model`` below ``f_max``, kept at the DOFs ``inputs`` and ``outputs``.

    Parameters
    ----------
    model : the full (unreduced) model; ``K`` must be positive definite (the structure grounded,
        e.g. on its pads), ``M`` positive definite.
    inputs, outputs : DOF indices (into ``model.dofs``) of the forces and of the responses.
    f_max : cut-off (Hz); every mode below it is found. Infinite only for small models
        (at most ``reduction._DENSE_LIMIT`` DOFs), which are then solved completely.

    Returns
    -------
    ModalModel
        Frequencies and mode-shape rows, named by ``model.dofs.labels``.

    Notes
    -----
    The eigenpairs ``K phi = omega^2 M phi`` come from the spectrum-slicing shift-invert Lanczos
    solver of the Craig-Bampton reduction (:func:`datagen.fe.reduction._fixed_interface_modes`,
    Ericsson & Ruhe 1980), here on the whole model: windows of eigenvalues around successive
    shifts, merged by a Rayleigh-Ritz step, their count checked by Sylvester's inertia of
    ``K - omega_max^2 M``, so that no mode below ``f_max`` (a multiple one included) is missed.
    Only the requested rows of the eigenvectors are kept.
    """
    K, M = sp.csc_array(model.K), sp.csc_array(model.M)
    inputs = np.atleast_1d(np.asarray(inputs, dtype=np.int64))
    outputs = np.atleast_1d(np.asarray(outputs, dtype=np.int64))
    if not np.isfinite(f_max) and model.n_dofs > reduction._DENSE_LIMIT:
        raise ValueError(f"modal_model: a finite f_max is needed for a model of {model.n_dofs} DOFs")
    lu = reduction._factorize(K, "K is singular; ground the model (springs, supports) to find its modes")
    omega2, Phi = reduction._fixed_interface_modes(K, M, lu, None, f_max)
    rows_in, rows_out = Phi[inputs], Phi[outputs]
    del Phi
    residual = None  # every mode kept: nothing left out
    if len(omega2) < model.n_dofs:
        unit = np.zeros((model.n_dofs, len(inputs)))
        unit[inputs, np.arange(len(inputs))] = 1.0
        residual = lu.solve(unit)[outputs] - (rows_out / omega2) @ rows_in.T  # [K^-1]_oi minus the kept modes
        del unit
    del lu
    return ModalModel(np.sqrt(np.maximum(omega2, 0.0)) / (2 * np.pi), rows_in, rows_out,
                      model.dofs.labels(inputs), model.dofs.labels(outputs), residual)


def _modal_damping(mm: ModalModel, damping_ratio) -> np.ndarray:
    zeta = np.broadcast_to(np.asarray(damping_ratio, dtype=float), (mm.n_modes,))
    if np.any(zeta < 0):
        raise ValueError("damping ratios must be non-negative")
    return zeta


def _modal_factor(omega: np.ndarray, omega_r: np.ndarray, zeta: np.ndarray) -> np.ndarray:
    """``-omega^2 / (omega_r^2 - omega^2 + 2 i zeta_r omega_r omega)``, shape (n_f, n_r)."""
    w = omega[:, None]
    return -(w**2) / (omega_r**2 - w**2 + 2j * (zeta * omega_r) * w)


def accelerance(mm: ModalModel, damping_ratio, f: np.ndarray) -> np.ndarray:
    """Accelerance matrix (acceleration over force, (m/s^2)/N) by modal superposition.

    Parameters
    ----------
    mm : the modal model.
    damping_ratio : modal damping ratio ``zeta_r``, a scalar or one per mode.
    f : (n_f,) frequencies (Hz).

    Returns
    -------
    ndarray, complex, shape (n_f, n_out, n_in)

        H_oi(omega) = sum_r phi_o,r phi_i,r (-omega^2) / (omega_r^2 - omega^2 + 2 i zeta_r omega_r omega),

    ``omega = 2 pi f``, for the convention ``x(t) = Re(X e^{i omega t})``; ``H(0) = 0`` and
    ``H -> sum_r phi_o,r phi_i,r`` as ``omega -> inf`` (the mass line: ``[M^{-1}]_oi`` with all
    the modes, since ``Phi Phi^T = M^{-1}``).
    It equals ``-omega^2 [(K - omega^2 M + i omega C)^{-1}]_oi`` of the full model with the modal
    damping ``C = M Phi diag(2 zeta_r omega_r) Phi^T M`` when all the modes are kept (Ewins 2000,
    §2.6).
    """
    zeta = _modal_damping(mm, damping_ratio)
    omega = 2 * np.pi * np.atleast_1d(np.asarray(f, dtype=float))
    omega_r = 2 * np.pi * np.asarray(mm.frequencies, dtype=float)
    n_out, n_in = mm.outputs.shape[0], mm.inputs.shape[0]
    H = np.zeros((len(omega), n_out, n_in), dtype=complex)
    step = max(1, _CHUNK // max(1, mm.n_modes * max(n_out, 1)))
    for s in range(0, len(omega), step):
        G = _modal_factor(omega[s:s + step], omega_r, zeta)
        H[s:s + step] = (G[:, None, :] * mm.outputs[None]) @ mm.inputs.T
    if mm.residual is not None:
        H -= omega[:, None, None] ** 2 * mm.residual
    return H


def padding(mm: ModalModel, damping_ratio, fs: float, max_padding: int = _MAX_PADDING) -> int:
    """Zero padding (samples) for :func:`force_response`: ``ln(1e8)`` times the slowest modal
    decay time ``max_r 1 / (zeta_r omega_r)``, at most ``max_padding``."""
    zeta = _modal_damping(mm, damping_ratio)
    if mm.n_modes == 0:
        return 0
    rate = zeta * 2 * np.pi * np.asarray(mm.frequencies, dtype=float)
    if not np.all(rate > 0):
        raise ValueError("force_response: every mode needs damping (zeta_r f_r > 0) for its response to decay")
    return int(min(max_padding, np.ceil(_DECAY * fs / rate.min())))


def force_response(mm: ModalModel, damping_ratio, forces: np.ndarray, fs: float,
                   max_padding: int = _MAX_PADDING) -> np.ndarray:
    """Accelerations at the outputs driven by forces at the inputs, by FFT convolution.

    Parameters
    ----------
    mm : the modal model.
    damping_ratio : modal damping ratio ``zeta_r > 0``, a scalar or one per mode.
    forces : (n, n_in) forces (N) at the input DOFs, sampled at ``fs``; (n,) when ``n_in = 1``.
    fs : sampling rate (Hz).
    max_padding : the most zero padding (samples) used; see Notes.

    Returns
    -------
    ndarray, shape (n, n_out)
        Accelerations (m/s^2), on the time grid of ``forces``.

    Notes
    -----
    The accelerations are the linear convolutions

        a_o[k] = sum_i sum_j h_oi[j] (F_i - mean(F_i))[k - j],

    of each force with the discrete impulse response ``h_oi`` of the accelerance ``H_oi``
    (:func:`accelerance`), computed as the product of real FFTs of length
    ``N >= n + padding`` (``scipy.fft.next_fast_len``) with ``H(2 pi m fs / N)``. The zero
    padding, ``ln(1e8) max_r 1 / (zeta_r omega_r)`` (:func:`padding`), lets every modal impulse
    response decay to 1e-8 before the product wraps around, so that the convolution is linear,
    not circular (Oppenheim & Schafer 2010, §8.7); with it capped by ``max_padding`` the
    wrap-around residual ``exp(-padding zeta_r omega_r / fs)`` is warned about above 1e-4.

    ``h`` is the band-limited impulse response (the inverse DTFT of ``H`` on ``|omega| < pi fs``):
    the forces are taken as band-limited signals and their samples give the samples of the
    exact continuous-time response. This includes the direct term of the accelerance
    (``H -> sum_r phi_o phi_i``: a force accelerates the mass at once, a Dirac in the
    continuous-time impulse response) and the modes above ``fs / 2``, which cannot ring at
    this sampling rate but still respond quasi-statically to the force in the band; no mode of
    the modal model is dropped, and those beyond it enter through the residual flexibility.

    The mean of each force is removed first: the accelerance vanishes at ``omega = 0``, so a
    constant force gives no steady acceleration, and the structure is taken to be in static
    equilibrium under the mean force before the record starts (no start-up step transient).

    Memory: the spectra of the ``n_in`` forces and of the ``n_out`` responses (``N / 2 + 1``
    complex values each); the cost is ``O(N n_modes (n_in + n_out))``, in a compiled loop over the bins.
    """
    forces = np.asarray(forces, dtype=float)
    n_in, n_out = mm.inputs.shape[0], mm.outputs.shape[0]
    if forces.ndim == 1 and n_in == 1:
        forces = forces[:, None]
    if forces.ndim != 2 or forces.shape[1] != n_in:
        raise ValueError(f"force_response: forces are {forces.shape}, expected (n, {n_in})")
    n = forces.shape[0]
    if n == 0 or mm.n_modes == 0:
        return np.zeros((n, n_out))
    zeta = _modal_damping(mm, damping_ratio)
    pad = padding(mm, zeta, fs, max_padding)
    rate = (zeta * 2 * np.pi * np.asarray(mm.frequencies, dtype=float)).min()
    if (residual := np.exp(-pad * rate / fs)) > 1e-4:
        warnings.warn(f"force_response: zero padding capped at {pad} samples; the slowest mode's impulse "
                      f"response has decayed to {residual:.2g} only, and wraps around (raise max_padding)",
                      RuntimeWarning, stacklevel=2)
    N = scipy.fft.next_fast_len(n + pad, real=True)
    n_bins = N // 2 + 1
    F = np.empty((n_bins, n_in), dtype=complex)
    for i in range(n_in):  # one padded force at a time
        F[:, i] = scipy.fft.rfft(forces[:, i] - forces[:, i].mean(), N)
    omega = 2 * np.pi * fs * np.arange(n_bins) / N
    omega_r = 2 * np.pi * np.asarray(mm.frequencies, dtype=float)
    Y = _spectral_response(F, np.ascontiguousarray(mm.inputs, dtype=float),
                           np.ascontiguousarray(mm.outputs, dtype=float), omega, omega_r, zeta)
    if mm.residual is not None:
        Y -= (omega[:, None] ** 2) * (F @ mm.residual.T)
    del F
    out = np.empty((n, n_out))
    for o in range(n_out):
        out[:, o] = scipy.fft.irfft(Y[:, o], N)[:n]
    return out


@numba.njit(cache=True, fastmath={"contract", "reassoc", "arcp", "nsz"})
def _spectral_response(F, inputs, outputs, omega, omega_r, zeta):
    """``Y_o(w) = sum_r phi_o,r (-w^2 / (w_r^2 - w^2 + 2 i zeta_r w_r w)) sum_i phi_i,r F_i(w)`` bin by
    bin, without the (bins x modes) temporaries of the array form."""
    n_bins, n_in = F.shape
    n_r, n_out = omega_r.shape[0], outputs.shape[0]
    Y = np.zeros((n_bins, n_out), dtype=np.complex128)
    for k in range(n_bins):
        w = omega[k]
        w2 = w * w
        for r in range(n_r):
            q = 0j
            for i in range(n_in):
                q += inputs[i, r] * F[k, i]
            q *= -w2 / complex(omega_r[r] ** 2 - w2, 2.0 * zeta[r] * omega_r[r] * w)
            for o in range(n_out):
                Y[k, o] += outputs[o, r] * q
    return Y


def write_modal_model(path, mm: ModalModel) -> None:
    """Write ``mm`` to an ``.npz`` file (atomically: a temporary file renamed)."""
    arrays = {"frequencies": np.asarray(mm.frequencies, dtype=float), "inputs": np.asarray(mm.inputs, dtype=float),
              "outputs": np.asarray(mm.outputs, dtype=float), "input_names": np.array(mm.input_names, dtype=str),
              "output_names": np.array(mm.output_names, dtype=str)}
    if mm.residual is not None:
        arrays["residual"] = np.asarray(mm.residual, dtype=float)
    _atomic(Path(path), lambda f: np.savez(f, **arrays))


def read_modal_model(path) -> ModalModel:
    """The modal model of :func:`write_modal_model`."""
    with np.load(path, allow_pickle=False) as z:
        n_r = len(z["frequencies"])
        return ModalModel(z["frequencies"], z["inputs"].reshape(-1, n_r), z["outputs"].reshape(-1, n_r),
                          tuple(str(s) for s in z["input_names"]), tuple(str(s) for s in z["output_names"]),
                          z["residual"] if "residual" in z.files else None)
