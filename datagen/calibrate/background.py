r"""The measured background in closed form: the coloured noise and the sensor's white floor the
simulator adds (:func:`datagen.sim.sensors.coloured_noise`, :func:`~datagen.sim.sensors.acquire`),
and the amplitudes of narrowband lines (line frequency, shaft orders)."""
from __future__ import annotations

from typing import NamedTuple

import numpy as np
from scipy.signal import get_window

from ..sim.sensors import COLOURED_F_MIN

LINE_FLOOR_SPAN = 0.2  # the floor of a line: the median spectrum within +-20 % of its frequency


class Background(NamedTuple):
    """The broadband background of a recording."""

    level: float
    """rms of the coloured noise, m/s^2."""
    exponent: float
    """Its PSD falls as ``1 / f^exponent``."""
    floor: float
    """rms of the sensor's white noise floor, m/s^2."""


def background_psd(f, fs, background, f_min=COLOURED_F_MIN):
    r"""One-sided PSD of the coloured noise and the white floor of ``background``.

    Parameters
    ----------
    f : array_like
        Frequencies, Hz, in :math:`[0, f_s/2]`.
    fs : float
        Sampling rate, Hz.
    background : Background
        Coloured level :math:`L`, exponent :math:`a`, floor :math:`\sigma`.
    f_min : float, optional
        Below it the coloured PSD is flat (as :func:`~datagen.sim.sensors.coloured_noise`).

    Returns
    -------
    ndarray
        :math:`S(f) = L^2 w(f) / \int_0^{f_s/2} w\,df + 2\sigma^2/f_s`, (m/s^2)^2/Hz, with
        :math:`w = \max(f, f_{min})^{-a}`.

    Notes
    -----
    The coloured noise is shaped in the frequency domain by :math:`w^{1/2}` and scaled to variance
    :math:`L^2`, so its PSD is :math:`w` normalised by its integral,
    :math:`f_{min}^{1-a} + (F^{1-a} - f_{min}^{1-a}) / (1 - a)` with :math:`F = f_s/2`
    (:math:`1 + \ln(F / f_{min})` at :math:`a = 1`); white noise of variance :math:`\sigma^2`
    spreads evenly over :math:`[0, f_s/2]`.

    Examples
    --------
    >>> fs = 1000.0
    >>> f = np.linspace(0, 500, 100001)
    >>> s = background_psd(f, fs, Background(2.0, 1.0, 1.0))
    >>> round(float(np.trapezoid(s, f)), 3)  # L^2 + sigma^2
    5.0
    """
    f = np.asarray(f, dtype=float)
    level, a, floor = background
    top = fs / 2
    near_one = abs(1.0 - a) < 1e-9
    tail = np.log(top / f_min) if near_one else (top ** (1 - a) - f_min ** (1 - a)) / (1 - a)
    norm = f_min ** (1 - a) + tail
    return level**2 * np.maximum(f, f_min) ** (-a) / norm + 2 * floor**2 / fs


class Lines(NamedTuple):
    """Result of :func:`line_amplitudes`."""

    frequency: np.ndarray
    """Frequency of the largest bin near each target, Hz."""
    amplitude: np.ndarray
    """Its peak amplitude, unit of the signal."""
    prominence: np.ndarray
    """``amplitude`` over the median of the spectrum within +-20 % of the target."""


def line_amplitudes(x, fs, targets, rel_tol=0.005):
    r"""Peak amplitudes of sinusoids near target frequencies, from a flat-top windowed spectrum.

    Parameters
    ----------
    x : array_like
        Signal, 1-D.
    fs : float
        Sampling rate, Hz.
    targets : array_like
        Frequencies to look at, Hz (> 0, below :math:`f_s/2`).
    rel_tol : float, optional
        A line is searched within :math:`\pm` ``rel_tol`` of its target, at least two bins.

    Returns
    -------
    Lines
        Frequency, amplitude and prominence per target.

    Notes
    -----
    The amplitude of :math:`A \sin(2\pi f t)` is :math:`2|X_k| / \sum_n w_n` at its bin :math:`k`;
    the flat-top window's scalloping loss is below 0.01 dB, so a line between two bins reads its
    amplitude too (Heinzel et al. 2002). The prominence tells a line from the broadband floor.

    Examples
    --------
    >>> fs = 1000.0
    >>> t = np.arange(20000) / fs
    >>> x = 0.3 * np.sin(2 * np.pi * 50.03 * t) + 0.01 * np.random.default_rng(0).normal(size=t.size)
    >>> lines = line_amplitudes(x, fs, [50.0])
    >>> round(float(lines.amplitude[0]), 3), bool(lines.prominence[0] > 100)
    (0.3, True)
    """
    x = np.asarray(x, dtype=float)
    targets = np.atleast_1d(np.asarray(targets, dtype=float))
    if np.any(targets <= 0) or np.any(targets >= fs / 2):
        raise ValueError(f"targets: must lie in (0, {fs / 2:g}) Hz, got {targets.min():g}-{targets.max():g}")
    w = get_window("flattop", len(x), fftbins=False)
    spec = 2 * np.abs(np.fft.rfft((x - x.mean()) * w)) / w.sum()
    df = fs / len(x)
    out = np.empty((3, len(targets)))
    for j, f0 in enumerate(targets):
        half = max(2, int(np.ceil(rel_tol * f0 / df)))
        k0 = int(round(f0 / df))
        lo, hi = max(k0 - half, 1), min(k0 + half + 1, len(spec))
        k = lo + int(np.argmax(spec[lo:hi]))
        span = spec[max(int(f0 * (1 - LINE_FLOOR_SPAN) / df), 1):int(f0 * (1 + LINE_FLOOR_SPAN) / df) + 1]
        out[:, j] = k * df, spec[k], spec[k] / max(float(np.median(span)), 1e-300)
    return Lines(*out)
