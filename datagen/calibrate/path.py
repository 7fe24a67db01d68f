r"""The transfer path from measured PSDs: the fixed structural modes that turn the PSD of the
simulated structure into the measured one, fitted together with each recording's broadband background.

The model of the PSD of recording :math:`i` (what :class:`datagen.sim.sensors.PathFilter` with fixed
modes and the measurement chain make of the structure's motion):

.. math:: P_i(f) = G(f)\,\bigl(s_i S_i(f) + D_i(f)\bigr) + B_i(f), \qquad
          G(f) = \Bigl|1 + \sum_k p_k R_k(f)\Bigr|^2, \quad
          R_k = \frac{-r_k^2}{1 - r_k^2 + 2 i \zeta_k r_k}, \; r_k = f / f_k

:math:`S_i` is the PSD of the machine simulated healthy at the recording's speed with no path or
housing modes and no sensor noise, excited by its random sources only (background force, race surfaces),
:math:`s_i` the scale of their power, :math:`D_i` what its periodic sources (unbalance,
misalignment, motor) add to it, as the simulator makes it (not scaled), :math:`B_i` the coloured
background and sensor floor (:func:`~datagen.calibrate.background.background_psd`). The modes
:math:`(f_k, \zeta_k, p_k)` are shared by every recording (one machine), the rest is per recording.
"""
from __future__ import annotations

from typing import NamedTuple

import numpy as np
from scipy.optimize import least_squares
from scipy.signal import find_peaks, peak_widths
from threadpoolctl import threadpool_limits

from ..machines.schema import PathMode
from .background import Background, background_psd
from .spectrum import SMOOTH_BINS, scatter_db, smooth

MAX_MODES = 12
MAX_TRIES = 3  # peaks whose mode does not help before the greedy search stops
MIN_PROMINENCE_DB = 3.0  # a residual peak this prominent gets a mode
POINT_SPACING = 0.003  # fit points at least this fraction of their frequency apart (and one bin)
ZETA = (0.003, 0.3)
PARTICIPATION = (1e-4, 10.0)  # one mode raises the accelerance above it by at most 20 log10(11) = 21 dB
EXPONENT = (0.0, 4.0)
LOSS_SCALE_DB = 1.0  # residuals beyond it weigh less (soft L1): a left-over line does not pull the fit
TOLERANCE = 1e-6  # relative change of the cost and of the parameters at which a fit stops
MAX_EVALUATIONS = 100  # a mode that finds no place to sit (it only wanders) is given up
BACKGROUND_PENALTY = 30.0  # weight of the background's excess over the measured PSD (it only adds to it)
BACKGROUND_SLACK = 3.0  # an excess within this many times the measured PSD's scatter costs nothing
_PER_RECORDING = 4  # ln s, ln L, a, ln sigma


def path_gain(f, modes):
    r"""Power gain :math:`G(f) = |1 + \sum_k p_k R_k(f)|^2` of a path's fixed modes.

    Parameters
    ----------
    f : array_like
        Frequencies, Hz.
    modes : sequence of PathMode
        Frequency :math:`f_k`, damping ratio :math:`\zeta_k`, participation :math:`p_k`.

    Returns
    -------
    ndarray
        :math:`G` at each frequency: 1 well below every mode, :math:`1 + p^2/(4\zeta^2)` at an
        isolated mode, :math:`(1 + \sum p_k)^2` above them all.

    Notes
    -----
    :math:`R_k` is the motion of a base-excited oscillator relative to its base per unit of base
    acceleration, as :class:`~datagen.sim.sensors.PathFilter` adds it (continuous time; the
    simulator's biquads match it below and at each mode: within 0.4 % of its peak for a mode at a tenth
    of the internal rate, 3 % at 0.225 of it; :func:`datagen.sim.sensors._biquad`).

    Examples
    --------
    >>> g = path_gain([10.0, 1000.0, 1e6], [PathMode(1000.0, 0.05, 0.5)])
    >>> [round(float(v), 2) for v in g]
    [1.0, 26.0, 2.25]
    """
    f = np.asarray(f, dtype=float)
    h = np.ones(f.shape, dtype=complex)
    for m in modes:
        r = f / m.frequency
        h += m.participation * -r**2 / (1 - r**2 + 2j * m.damping_ratio * r)
    return np.abs(h) ** 2


class Spectra(NamedTuple):
    """One recording's input to :func:`fit_path`, on the same Welch bins."""

    f: np.ndarray
    """Bin frequencies, Hz."""
    measured: np.ndarray
    """Measured PSD, (m/s^2)^2/Hz."""
    structure: np.ndarray
    """PSD of the simulated structure without path or housing modes or sensor noise, its random sources only."""
    fs: float
    periodic: np.ndarray | None = None
    """What its periodic sources add (None: nothing)."""


class PathFit(NamedTuple):
    """Result of :func:`fit_path`."""

    modes: tuple
    """The fitted :class:`~datagen.machines.schema.PathMode` s, by frequency."""
    scales: np.ndarray
    """:math:`s_i` per recording."""
    backgrounds: tuple
    """:class:`~datagen.calibrate.background.Background` per recording."""
    residual_db: float
    """rms of the fit's residual over every fit point and recording, dB."""


def model_psd(spectra, modes, scale, background):
    r""":math:`G(f)\,(s S(f) + D(f)) + B(f)` on the bins of ``spectra`` (see the module)."""
    structure = scale * spectra.structure + (0.0 if spectra.periodic is None else spectra.periodic)
    return path_gain(spectra.f, modes) * structure + background_psd(spectra.f, spectra.fs, background)


def fit_path(spectra, band, max_modes=MAX_MODES, min_prominence_db=MIN_PROMINENCE_DB, start=None):
    r"""Fit shared path modes and a background per recording to measured PSDs, in dB.

    Parameters
    ----------
    spectra : sequence of Spectra
        One per recording, on the same bins.
    band : (float, float)
        Fitted band, Hz: above the lowest lines' clutter, below the anti-alias filters' edge.
    max_modes : int, optional
        Most modes added (default 12).
    min_prominence_db : float, optional
        A peak of the mean residual at least this prominent gets a mode (default 3 dB).
    start : PathFit or None, optional
        Refine this fit (its modes and, for one recording, its scale and background) instead of
        adding modes greedily.

    Returns
    -------
    PathFit

    Notes
    -----
    Data and model are compared as :math:`10\log_{10}` of their running medians over
    :data:`~datagen.calibrate.spectrum.SMOOTH_BINS` bins (the same operator on both, so a narrow
    mode is not biased wide), at points :data:`POINT_SPACING` of their frequency apart. First the
    backgrounds and scales alone are fitted; then, greedily, the most prominent peak of the mean
    residual becomes a mode, initialised from its frequency, its 3 dB width
    (:math:`\zeta = \Delta f / 2 f`) and its height :math:`h` (:math:`p = 2\zeta\sqrt{10^{h/10} - 1}`,
    the peak of :math:`G`), and everything is refitted (``scipy.optimize.least_squares``, soft-L1
    loss, log parameters within bounds); a mode that does not lower the rms residual by 1 % is
    dropped and its peak not tried again; until no peak stands out, ``max_modes`` is reached or
    :data:`MAX_TRIES` peaks failed. The background adds to the structure, so it may nowhere exceed
    the measured PSD: its excess beyond :data:`BACKGROUND_SLACK` times the estimate's scatter
    (:func:`~datagen.calibrate.spectrum.scatter_db`: 2.6 dB for 13 Welch segments, 1.3 dB for 47)
    is a residual too (weight :data:`BACKGROUND_PENALTY`); without it a flat floor covering a
    structure with deep valleys is a local minimum that no mode can leave. A slack of the
    scatter's size, not a fixed one, leaves the true background free: at 3 s a fixed 1.5 dB held
    the coloured level 0.9 dB low.
    """
    spectra = list(spectra)
    if not spectra:
        raise ValueError("spectra: at least one recording is needed")
    f = spectra[0].f
    lo, hi = band
    if not 0 < lo < hi <= f[-1]:
        raise ValueError(f"band: must satisfy 0 < {lo:g} < {hi:g} <= {f[-1]:g} Hz")
    points = _points(f, lo, hi)
    span = slice(max(points[0] - SMOOTH_BINS, 0), min(points[-1] + SMOOTH_BINS + 1, len(f)))  # the medians' reach
    idx = points - span.start
    data = np.array([10 * np.log10(smooth(s.measured[span])[idx]) for s in spectra])
    slack = np.array([BACKGROUND_SLACK * scatter_db(s.measured[span], idx) for s in spectra])
    problem = _Problem(spectra, span, idx, data, slack, (lo, hi))
    with threadpool_limits(limits=1, user_api="blas"):  # small SVDs: threads only contend (10x slower on 2 cores)
        return _greedy(problem, max_modes, min_prominence_db, start)


def _greedy(problem, max_modes, min_prominence_db, start):
    if start is not None:
        return problem.solve(list(start.modes), _start_rows(start, problem.spectra))
    fit = problem.solve([], problem.initial_rows())
    tried = []  # peaks whose mode did not lower the residual by 1 %: not tried again
    while len(fit.modes) < max_modes and len(tried) < MAX_TRIES:
        mode = problem.next_mode(fit, min_prominence_db, tried)
        if mode is None:
            break
        refit = problem.solve([*fit.modes, mode], problem.rows_of(fit))
        if refit.residual_db < 0.99 * fit.residual_db:
            fit = refit
        else:
            tried.append(mode.frequency)
    return fit


def _points(f, lo, hi):
    """Bin indices within [lo, hi], at least POINT_SPACING * f apart."""
    out, k = [], int(np.searchsorted(f, lo))
    df = f[1] - f[0]
    while k < len(f) and f[k] <= hi:
        out.append(k)
        k += max(1, int(POINT_SPACING * f[k] / df))
    return np.array(out)


def _start_rows(start, spectra):
    return [(s, b) for s, b in zip(start.scales, start.backgrounds)][:len(spectra)]


class _Problem:
    """The least-squares problem of :func:`fit_path`: parameters ``[ln s, ln L, a, ln sigma] x N``, then
    ``[ln f, ln zeta, ln p] x K``."""

    def __init__(self, spectra, span, idx, data, slack, band):
        self.spectra, self.span, self.idx, self.data, self.slack, self.band = spectra, span, idx, data, slack, band
        self.f = spectra[0].f[span]

    def model_db(self, rows, modes):
        """The modelled PSDs and their backgrounds alone at the fit points, dB (each ``(N, points)``)."""
        g = path_gain(self.f, modes)
        out, background = np.empty_like(self.data), np.empty_like(self.data)
        for i, (s, (scale, b)) in enumerate(zip(self.spectra, rows)):
            bg = background_psd(self.f, s.fs, b)
            structure = scale * s.structure[self.span] + (0.0 if s.periodic is None else s.periodic[self.span])
            out[i] = 10 * np.log10(np.maximum(smooth(g * structure + bg)[self.idx], 1e-300))
            background[i] = 10 * np.log10(np.maximum(bg[self.idx], 1e-300))
        return out, background

    def initial_rows(self):
        rows = []
        for s, d in zip(self.spectra, self.data):
            meas = 10 ** (d / 10)
            struct = smooth(s.structure[self.span])[self.idx]
            scale = float(np.median(meas / np.maximum(struct, 1e-300)))
            f = self.f[self.idx]
            level = float(np.sqrt(np.trapezoid(meas, f)) / 3)
            floor = float(np.sqrt(np.min(meas) * s.fs / 2) / 3)
            rows.append((scale / 2, Background(level, 1.0, floor)))
        return rows

    def rows_of(self, fit):
        return list(zip(fit.scales, fit.backgrounds))

    def pack(self, rows, modes):
        x = [v for s, b in rows for v in (np.log(s), np.log(b.level), b.exponent, np.log(b.floor))]
        x += [v for m in modes for v in (np.log(m.frequency), np.log(m.damping_ratio), np.log(m.participation))]
        return np.array(x, dtype=float)

    def unpack(self, x):
        n = len(self.spectra)
        rows = [(float(np.exp(x[4 * i])), Background(float(np.exp(x[4 * i + 1])), float(x[4 * i + 2]),
                                                     float(np.exp(x[4 * i + 3])))) for i in range(n)]
        m = x[_PER_RECORDING * n:].reshape(-1, 3)
        modes = tuple(sorted((PathMode(float(np.exp(a)), float(np.exp(b)), float(np.exp(c))) for a, b, c in m),
                             key=lambda mode: mode.frequency))
        return rows, modes

    def bounds(self, n_modes):
        lo, hi = self.band
        big = 50.0
        low = [-big, -big, EXPONENT[0], -big] * len(self.spectra)
        high = [big, big, EXPONENT[1], big] * len(self.spectra)
        low += [np.log(lo), np.log(ZETA[0]), np.log(PARTICIPATION[0])] * n_modes
        high += [np.log(hi), np.log(ZETA[1]), np.log(PARTICIPATION[1])] * n_modes
        return np.array(low), np.array(high)

    def jacobian(self, residual, x, high):
        """Forward differences, the recordings' own parameters perturbed all at once (a residual depends
        on its recording's four and on the modes): 5 + 3K evaluations instead of 1 + 4N + 3K."""
        n = len(self.data)
        r0 = residual(x)
        m = len(r0) // n  # residuals per recording
        h = np.sqrt(np.finfo(float).eps) * np.maximum(1.0, np.abs(x))
        h = np.where(x + h > high, -h, h)
        jac = np.zeros((n * m, len(x)))
        rows = np.arange(n * m)
        for j in range(_PER_RECORDING):
            cols = _PER_RECORDING * np.arange(n) + j
            step = np.zeros_like(x)
            step[cols] = h[cols]
            jac[rows, np.repeat(cols, m)] = (residual(x + step) - r0) / np.repeat(h[cols], m)
        for col in range(_PER_RECORDING * n, len(x)):
            step = np.zeros_like(x)
            step[col] = h[col]
            jac[:, col] = (residual(x + step) - r0) / h[col]
        return jac

    def solve(self, modes, rows):
        x0 = self.pack(rows, modes)
        low, high = self.bounds(len(modes))
        x0 = np.clip(x0, low + 1e-9, high - 1e-9)

        def residual(x):  # per recording: the misfit, then the background's excess over the measurement
            model, background = self.model_db(*self.unpack(x))
            excess = np.maximum(background - self.data - self.slack[:, None], 0.0)
            return np.hstack([model - self.data, BACKGROUND_PENALTY * excess]).ravel()

        sol = least_squares(residual, x0, jac=lambda x: self.jacobian(residual, x, high), bounds=(low, high),
                            loss="soft_l1", f_scale=LOSS_SCALE_DB, x_scale="jac", ftol=TOLERANCE, xtol=TOLERANCE,
                            max_nfev=MAX_EVALUATIONS)
        rows, modes = self.unpack(sol.x)
        rms = float(np.sqrt(np.mean((self.model_db(rows, modes)[0] - self.data) ** 2)))
        return PathFit(modes, np.array([s for s, _ in rows]), tuple(b for _, b in rows), rms)

    def next_mode(self, fit, min_prominence_db, tried=()):
        """A mode at the most prominent peak of the mean residual (measured over model) away from the
        modes and from the peaks ``tried``, or None."""
        excess = np.mean(self.data - self.model_db(self.rows_of(fit), fit.modes)[0], axis=0)
        peaks, props = find_peaks(excess, prominence=min_prominence_db, width=1)
        taken = [m.frequency for m in fit.modes] + list(tried)
        f = self.f[self.idx]
        for j in np.argsort(props["prominences"])[::-1]:
            k = peaks[j]
            if any(abs(f[k] / t - 1) < 0.01 for t in taken):
                continue
            prominence = props["prominences"][j]
            _, _, left, right = peak_widths(excess, [k], rel_height=min(1.0, 3.0 / prominence))
            width = np.interp(right[0], np.arange(len(f)), f) - np.interp(left[0], np.arange(len(f)), f)
            zeta = float(np.clip(width / (2 * f[k]), *ZETA))
            height = max(float(excess[k]), 1.0)
            p = float(np.clip(2 * zeta * np.sqrt(10 ** (height / 10) - 1), *PARTICIPATION))
            return PathMode(float(f[k]), zeta, p)
        return None
