r"""Spectral kurtosis and the fast kurtogram (Antoni).

Convention: the kurtosis of a complex subband :math:`z` is
:math:`\langle|z|^4\rangle / \langle|z|^2\rangle^2 - 2`, so that stationary
Gaussian noise gives 0, a stationary sinusoid -1 and repetitive transients
large positive values. The real full-band signal at level 0 of the kurtogram
uses -3 instead. The STFT estimator subtracts 2 on every bin, so for Gaussian
noise its DC and Nyquist bins (real coefficients) tend to +1.
Inputs are never modified.
"""
from __future__ import annotations

from typing import NamedTuple

import numpy as np
from scipy.signal import firwin, lfilter, stft

__all__ = ["Kurtogram", "spectral_kurtosis", "fast_kurtogram"]


def spectral_kurtosis(signal, fs, nperseg=256, noverlap=None, window="hann"):
    r"""STFT-based spectral kurtosis estimator (Antoni 2006).

    Parameters
    ----------
    signal : array_like
        Real signal, 1-D.
    fs : float
        Sampling rate, Hz.
    nperseg : int, optional
        STFT window length in samples (default 256). The frequency
        resolution is ``fs / nperseg``; it should be finer than the
        bandwidth of the resonance but the window shorter than the spacing
        between transients.
    noverlap : int or None, optional
        Overlap in samples; default ``3 * nperseg // 4`` (75 %).
    window : str or tuple, optional
        STFT window (default ``"hann"``).

    Returns
    -------
    freqs : ndarray
        Bin frequencies, Hz.
    sk : ndarray
        Spectral kurtosis per bin (dimensionless).

    Notes
    -----
    .. math::

        \widehat{\mathrm{SK}}(f) =
        \frac{\langle |X_w(kP, f)|^4\rangle_k}{\langle |X_w(kP, f)|^2\rangle_k^2} - 2

    averaged over frames :math:`k` of hop :math:`P`; only complete frames
    are used (no zero padding, no boundary extension), which would bias the
    estimate. Reference values: stationary Gaussian noise 0 on interior
    bins (+1 at DC and Nyquist, where the coefficients are real), a
    stationary sinusoid on a bin -1, repetitive transients large positive.
    Additive stationary noise with noise-to-signal ratio :math:`\rho(f)`
    divides the SK by :math:`(1+\rho(f))^2`.

    References
    ----------
    .. [1] Antoni, J., "The spectral kurtosis: a useful tool for
           characterising non-stationary signals", Mech. Syst. Signal
           Process. 20, 282-307, 2006.
    .. [2] Antoni, J., Randall, R.B., "The spectral kurtosis: application to
           the vibratory surveillance and diagnostics of rotating machines",
           Mech. Syst. Signal Process. 20, 308-331, 2006.

    Examples
    --------
    >>> fs, rng = 20_000.0, np.random.default_rng(0)
    >>> ring = np.exp(-np.arange(100) / 10) * np.sin(2 * np.pi * 6000 * np.arange(100) / fs)  # a 6 kHz resonance
    >>> x = rng.normal(0, 0.1, 20_000) + np.convolve(np.arange(20_000) % 1000 == 0, ring)[:20_000]  # struck at 20 Hz
    >>> freqs, sk = spectral_kurtosis(x, fs)
    >>> float(freqs[np.argmax(sk)])
    5937.5
    """
    if noverlap is None:
        noverlap = 3 * nperseg // 4
    freqs, _, z = stft(
        np.asarray(signal, dtype=float),
        fs=fs,
        window=window,
        nperseg=nperseg,
        noverlap=noverlap,
        detrend=False,
        return_onesided=True,
        boundary=None,
        padded=False,
    )
    p = z.real**2 + z.imag**2
    return freqs, np.mean(p**2, axis=1) / np.mean(p, axis=1) ** 2 - 2.0


class Kurtogram(NamedTuple):
    """Result of :func:`fast_kurtogram`."""

    kurtosis: np.ndarray
    """Map, shape ``(2*nlevel, 3*2**nlevel)``: row i is level ``levels[i]``,
    each band's value repeated over the columns it covers."""
    levels: np.ndarray
    """Levels ``0, 1, 1+log2(3)-1, 2, ..., nlevel``; bandwidth ``fs*2**-(level+1)``."""
    freqs: np.ndarray
    """Centre frequency (Hz) of each column of the map."""
    fc: float
    """Centre frequency (Hz) of the band of maximum kurtosis."""
    bandwidth: float
    """Bandwidth (Hz) of that band."""
    level: float
    """Level of that band."""


# Antoni's quasi-analytic generating filters (Fast_Kurtogram.m): a 17-tap
# Hamming low-pass shifted to fs/8 covers [0, fs/4]; g is its quadrature
# mirror covering [fs/4, fs/2]; h1, h2, h3 (25 taps) cover the thirds of
# [0, fs/2].
_H = firwin(17, 0.4) * np.exp(2j * np.pi * np.arange(17) * 0.125)
_G = _H[(-1 - np.arange(16)) % 16] * (-1.0) ** (1 + np.arange(16))
_H1 = firwin(25, 0.4 * 2 / 3) * np.exp(2j * np.pi * np.arange(25) / 12)
_H_TERNARY = (_H1, _H1 * np.exp(2j * np.pi * np.arange(25) / 6), _H1 * np.exp(2j * np.pi * np.arange(25) / 3))
# Leading subband samples discarded before the kurtosis (filter transients,
# accumulated down the tree), as in the reference code.
_TRANSIENT = _H.size - 1


def _subband_kurtosis(z):
    """Kurtosis of a subband: -2 convention if complex, -3 if real; 0 if null."""
    z = z - z.mean()
    p = z.real**2 + z.imag**2 if np.iscomplexobj(z) else z * z
    e = p.mean()
    if e == 0.0:
        return 0.0
    return float(np.mean(p * p) / e**2 - (2.0 if np.iscomplexobj(z) else 3.0))


def _split2(x):
    """Two-band split (Antoni's DBFB): low and high halves, each decimated by 2.

    Both outputs again occupy [0, fs'/2] of their own rate fs' = fs/2 (the
    high band is shifted by (-1)^n), so the split can be iterated, and the
    low band precedes the high band in frequency.
    """
    a = lfilter(_H, 1.0, x)[1::2]
    d = lfilter(_G, 1.0, x)[1::2]
    d = d * (-1.0) ** (1 + np.arange(d.size))
    return a, d


def _split3(x):
    """Three-band split (Antoni's TBFB): thirds of [0, fs/2], decimated by 3."""
    return [lfilter(h, 1.0, x)[2::3] for h in _H_TERNARY]


def fast_kurtogram(signal, fs, nlevel=6):
    r"""Fast kurtogram: kurtosis of a 1/3-binary tree of subbands (Antoni 2007).

    Parameters
    ----------
    signal : array_like
        Real signal, 1-D, length N (not modified).
    fs : float
        Sampling rate, Hz.
    nlevel : int, optional
        Number of binary levels (default 6); must satisfy
        ``nlevel <= log2(N) - 7``.

    Returns
    -------
    Kurtogram
        ``kurtosis`` map, ``levels``, column ``freqs`` and the best band
        ``fc``, ``bandwidth``, ``level`` (Hz, Hz, level), to be used as the
        band-pass of the envelope analysis: ``(fc - bandwidth/2,
        fc + bandwidth/2)``.

    Notes
    -----
    The mean-removed signal is split recursively by Antoni's quasi-analytic
    FIR filter bank: each binary level :math:`k = 1..K` halves the bands of
    level :math:`k-1` (decimation by 2); each binary level
    :math:`k = 0..K-2` is also split into thirds, giving the levels
    :math:`k + \log_2 3`. Level :math:`l` has bandwidth
    :math:`\Delta f = f_s 2^{-(l+1)}` and bands
    :math:`[i\Delta f, (i+1)\Delta f]`. The value of each band is the
    kurtosis of its complex subband :math:`c`,

    .. math:: K = \frac{\langle |c|^4\rangle}{\langle |c|^2\rangle^2} - 2,

    after dropping the first 16 samples (filter transients); level 0 is the
    real signal itself and uses -3. This reproduces the filters, tree and
    band layout of Antoni's reference code (``Fast_Kurtogram.m``, option
    ``'kurt2'``) to rounding, except that negative values are kept rather
    than clipped to 0 and that the high branch of each two-band split also
    drops 16 samples (the reference drops 15 there). Stationary Gaussian
    noise gives about 0 everywhere, repetitive transients a maximum in the
    band of the resonance they excite. The best band is the first maximum
    of the map, lower levels first.

    References
    ----------
    .. [1] Antoni, J., "Fast computation of the kurtogram for the detection
           of transient faults", Mech. Syst. Signal Process. 21(1), 108-124,
           2007.

    Examples
    --------
    >>> fs, rng = 20_000.0, np.random.default_rng(0)
    >>> ring = np.exp(-np.arange(100) / 10) * np.sin(2 * np.pi * 6000 * np.arange(100) / fs)  # a 6 kHz resonance
    >>> x = rng.normal(0, 0.1, 20_000) + np.convolve(np.arange(20_000) % 1000 == 0, ring)[:20_000]  # struck at 20 Hz
    >>> kg = fast_kurtogram(x, fs, nlevel=4)
    >>> round(kg.fc), round(kg.bandwidth)
    (5833, 1667)
    """
    x = np.asarray(signal, dtype=float)
    if x.ndim != 1:
        raise ValueError("signal must be 1-D")
    if nlevel < 1 or nlevel > np.log2(x.size) - 7:
        raise ValueError(f"nlevel must be in [1, log2(N) - 7] = [1, {np.log2(x.size) - 7:.2f}]")
    x = x - x.mean()

    rows = [[_subband_kurtosis(x)]]
    levels = [0.0]
    nodes = [x]
    for k in range(nlevel):
        thirds = [b for node in nodes for b in _split3(node)] if k <= nlevel - 2 else None
        nodes = [b for node in nodes for b in _split2(node)]
        rows.append([_subband_kurtosis(b[_TRANSIENT:]) for b in nodes])
        levels.append(k + 1.0)
        if thirds is not None:
            rows.append([_subband_kurtosis(b[_TRANSIENT:]) for b in thirds])
            levels.append(k + np.log2(3.0))

    n_col = 3 * 2**nlevel
    kmap = np.array([np.repeat(r, n_col // len(r)) for r in rows])
    row, col = np.unravel_index(np.argmax(kmap), kmap.shape)
    level = levels[row]
    bandwidth = fs * 2.0 ** -(level + 1.0)
    band = col // (n_col // len(rows[row]))
    return Kurtogram(
        kurtosis=kmap,
        levels=np.array(levels),
        freqs=(np.arange(n_col) + 0.5) * fs / (2.0 * n_col),
        fc=float((band + 0.5) * bandwidth),
        bandwidth=float(bandwidth),
        level=float(level),
    )
