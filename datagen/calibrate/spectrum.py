r"""The spectra calibration compares: Welch PSDs fine enough to resolve a structural mode's
half-power band, smoothed across a few bins so that narrowband lines drop out, and residuals per band."""
from __future__ import annotations

import numpy as np
from scipy.ndimage import median_filter
from scipy.signal import welch

RESOLUTION_HZ = 2.5  # target Welch bin width
MIN_SEGMENTS = 8  # a shorter record gets shorter segments (coarser bins)
SMOOTH_BINS = 7  # running median: a line (3 Hann bins) drops out, a mode 8 bins wide keeps its peak


def segment_length(fs, n_samples, resolution_hz=RESOLUTION_HZ):
    r"""Welch segment length for bins of about ``resolution_hz`` (a power of two), at most
    ``n_samples / 8 * 2`` so that at least 8 half-overlapping segments average, and at most the record.

    Examples
    --------
    >>> segment_length(20_000.0, 200_000), segment_length(20_000.0, 20_000), segment_length(48_000.0, 480_000)
    (8192, 4096, 16384)
    """
    n = 2 ** int(round(np.log2(fs / resolution_hz)))
    return int(min(n, 2 ** int(np.log2(n_samples / MIN_SEGMENTS * 2)), n_samples))


def psd(x, fs, nperseg=None):
    r"""Welch PSD with bins of about :data:`RESOLUTION_HZ`.

    Parameters
    ----------
    x : array_like
        Signal, 1-D, at least 256 samples.
    fs : float
        Sampling rate, Hz.
    nperseg : int or None, optional
        Segment length; default :func:`segment_length` of the record (give the same to compare
        records of different lengths on the same bins).

    Returns
    -------
    f, p : ndarray
        Frequencies (Hz) and one-sided PSD (unit of `x` squared per Hz).

    Notes
    -----
    Hann segments, half overlap; the estimate's standard deviation is about :math:`4.3/\sqrt{K}` dB
    for :math:`K` segments. A mode of damping ratio :math:`\zeta` at :math:`f_n` has a half-power
    band :math:`2\zeta f_n` wide, 8 bins of 2.5 Hz for 1 % at 1 kHz.

    Examples
    --------
    >>> f, p = psd(np.random.default_rng(0).normal(size=200_000), 20_000.0)
    >>> float(f[1]), round(float(np.mean(p) * 10_000.0), 2)  # 2.44 Hz bins; the variance, 1
    (2.44140625, 1.0)
    """
    x = np.asarray(x, dtype=float)
    if x.ndim != 1 or len(x) < 256:
        raise ValueError(f"x: a 1-D record of at least 256 samples is needed, got shape {x.shape}")
    return welch(x, fs, nperseg=nperseg or segment_length(fs, len(x)))


def smooth(p, bins=SMOOTH_BINS):
    r"""Running median of a PSD over ``bins`` bins (odd), ends held: narrowband lines removed.

    Examples
    --------
    >>> smooth(np.array([1.0, 1.0, 9.0, 1.0, 1.0, 1.0, 1.0]), 3).tolist()
    [1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0]
    """
    return median_filter(np.asarray(p, dtype=float), size=bins, mode="nearest")


def scatter_db(p, points):
    r"""The scatter of a PSD estimate about its running median at the bins ``points``, dB: 1.4826 x the
    median absolute deviation of :math:`10 \log_{10}(p / \mathrm{smooth}(p))` (a robust standard
    deviation: the lines and the modes barely move it): somewhat less than the :math:`4.3/\sqrt{K}` dB
    of a Welch estimate of :math:`K` segments (the running median follows the scatter a little).

    Examples
    --------
    >>> f, p = psd(np.random.default_rng(0).normal(size=200_000), 20_000.0)  # 47 segments
    >>> round(scatter_db(p, np.arange(10, 4000)), 2)
    0.44
    """
    d = 10 * np.log10(np.asarray(p, dtype=float) / smooth(p))[points]
    return float(1.4826 * np.median(np.abs(d - np.median(d))))


def band_residuals(f, measured, modelled, edges):
    r"""Mean of :math:`10 \log_{10}(P_{meas} / P_{model})` over the bins of each band, dB.

    Parameters
    ----------
    f : array_like
        Frequencies of the bins, Hz.
    measured, modelled : array_like
        PSDs on those bins (positive).
    edges : array_like
        Band edges, Hz, increasing; band :math:`j` is :math:`[e_j, e_{j+1})`.

    Returns
    -------
    ndarray
        One residual per band (NaN for a band without bins); positive where the measurement is above.

    Examples
    --------
    >>> f = np.arange(10.0)
    >>> band_residuals(f, np.full(10, 10.0), np.ones(10), [0, 5, 10, 20]).tolist()
    [10.0, 10.0, nan]
    """
    f = np.asarray(f, dtype=float)
    d = 10 * np.log10(np.asarray(measured, dtype=float) / np.asarray(modelled, dtype=float))
    out = []
    for lo, hi in zip(edges[:-1], edges[1:]):
        inside = (f >= lo) & (f < hi)
        out.append(float(np.mean(d[inside])) if inside.any() else float("nan"))
    return np.array(out)
