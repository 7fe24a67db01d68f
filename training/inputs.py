"""Model inputs computed from a window: the representation a classifier reads (``--input``).

- ``raw``: the window itself, ``(channels, window)``.
- ``envelope``: the squared-envelope spectrum of each channel (Randall and Antoni 2011), bins 1 to
  ``window/2`` (:func:`envelope_input`); the demodulation band is fixed (``band``, Hz) or, by default,
  chosen per window and channel by the fast kurtogram (:func:`kurtogram_band`). A fault's repetition
  rate (``bpfo``, ``bpfi``...) is a line of this spectrum whatever resonance carries the impacts, which
  is why it transfers between machines better than the waveform.
- ``order``: the amplitude spectrum of a window resampled at equal shaft angles
  (:func:`order_spectrum`; ``order_domain`` of :mod:`training.data` does the resampling from the tacho):
  bin ``k`` is order ``k * samples_per_rev / window`` whatever the speed.
- ``logspec``: the log-power spectrogram, ``(channels, nperseg/2 + 1, frames)`` (:func:`log_spectrogram`),
  read by the 2-D ``speccnn``.

With ``order_domain``, the rate handed to these functions is the samples per revolution, so frequencies
(and ``band``) are orders. Every function is pure (the input is not modified) and deterministic.
"""
from __future__ import annotations

import numpy as np

from datagen.diagnostics.bearing import envelope_spectrum
from datagen.diagnostics.kurtogram import fast_kurtogram

INPUTS = ("raw", "envelope", "order", "logspec")
KURTOGRAM_LEVELS = 4  # the deepest level the shortest useful window (2048 samples) allows: log2(2048) - 7
BAND_MARGIN = 0.01  # band edges kept this fraction of fs/2 inside (0, fs/2), for the Butterworth design
SPECTRUM_INPUTS = ("envelope", "order")


def kurtogram_band(x: np.ndarray, fs: float) -> tuple[float, float] | None:
    r"""The demodulation band of maximum spectral kurtosis of ``x`` (fast kurtogram, Antoni 2007).

    Parameters
    ----------
    x : ndarray
        Real signal, 1-D, at least 256 samples.
    fs : float
        Sampling rate (Hz, or samples per revolution).

    Returns
    -------
    (float, float) or None
        ``(fc - B/2, fc + B/2)`` of the kurtogram's best band (centre ``fc``, bandwidth ``B``) at
        ``min(4, log2(N) - 7)`` levels, edges clipped to :math:`[0.01, 0.99]\,f_s/2`; None when the
        best band is the whole band (level 0: no band-pass).

    Notes
    -----
    Impacts that excite a resonance raise the kurtosis of the subbands around it, while stationary
    noise leaves it near 0; demodulating that band gives the clearest fault lines (Antoni and Randall
    2006). The 4-level cap keeps the cost of a window to about a millisecond.

    Examples
    --------
    >>> fs, rng = 20_000.0, np.random.default_rng(0)
    >>> ring = np.exp(-np.arange(100) / 10) * np.sin(2 * np.pi * 6000 * np.arange(100) / fs)
    >>> x = rng.normal(0, 0.1, 4096) + np.convolve(np.arange(4096) % 500 == 0, ring)[:4096]
    >>> lo, hi = kurtogram_band(x, fs)
    >>> bool(lo < 6000 < hi)
    True
    """
    x = np.asarray(x, dtype=float)
    if x.size < 256:
        raise ValueError(f"envelope: the kurtogram needs windows of at least 256 samples, not {x.size}")
    kg = fast_kurtogram(x, fs, nlevel=min(KURTOGRAM_LEVELS, int(np.log2(x.size)) - 7))
    if kg.level == 0:
        return None
    edge = BAND_MARGIN * fs / 2
    return max(kg.fc - kg.bandwidth / 2, edge), min(kg.fc + kg.bandwidth / 2, fs / 2 - edge)


def envelope_input(x: np.ndarray, fs: float, band: tuple[float, float] | None = None) -> np.ndarray:
    r"""Squared-envelope spectrum of a window, bins 1 to ``N/2`` (``N // 2`` values, ``k fs / N``).

    Parameters
    ----------
    x : ndarray
        Real window, 1-D, length N.
    fs : float
        Sampling rate (Hz, or samples per revolution in the order domain).
    band : (float, float) or None
        Demodulation band ``(lo, hi)``, ``0 < lo < hi < fs/2``; None chooses it by
        :func:`kurtogram_band`.

    Returns
    -------
    ndarray
        :math:`A_k = c_k |E_k| / N` of the mean-removed squared envelope :math:`e = |b + j\mathcal{H}b|^2`
        of the band-passed window :math:`b` (``datagen.diagnostics.bearing.envelope_spectrum``), float32.
        For :math:`(1 + m\cos 2\pi f_m t)\cos 2\pi f_c t` with the sidebands in the band, the line at
        :math:`f_m` reads :math:`2m`.

    Examples
    --------
    >>> fs = 20_000.0
    >>> t = np.arange(4096) / fs
    >>> x = (1 + 0.5 * np.cos(2 * np.pi * fs / 128 * t)) * np.sin(2 * np.pi * 3000 * t)
    >>> a = envelope_input(x, fs, (2000, 4000))
    >>> int(np.argmax(a)) + 1, round(float(a.max()), 2)  # bin 32 = fs / 128
    (32, 1.0)
    """
    if band is None:
        band = kurtogram_band(x, fs)
    _, amplitude = envelope_spectrum(x, fs, band=band)
    return amplitude[1:len(x) // 2 + 1].astype(np.float32)


def order_spectrum(x: np.ndarray) -> np.ndarray:
    r"""Amplitude spectrum of a window sampled at equal shaft angles, bins 1 to ``N/2``.

    Parameters
    ----------
    x : ndarray
        Real window, 1-D, length N, sampled at ``R`` samples per revolution (``order_domain``).

    Returns
    -------
    ndarray
        :math:`A_k = 2 |X_k| / \sum_n w_n` of the mean-removed, Hann-windowed window (coherent-gain
        scaling: an order on a bin reads its amplitude), :math:`k = 1..N/2`, float32. Bin ``k`` is
        order :math:`k R / N`: a component locked to the shaft angle stays in its bin at any speed.

    Examples
    --------
    >>> rev = np.arange(256) / 64  # 4 revolutions at 64 samples per revolution
    >>> a = order_spectrum(0.7 * np.sin(2 * np.pi * 3 * rev))
    >>> int(np.argmax(a)) + 1, round(float(a.max()), 3)  # order 3 = bin 3 * 256 / 64
    (12, 0.7)
    """
    x = np.asarray(x, dtype=float)
    w = np.hanning(x.size + 1)[:-1]  # periodic Hann: an order on a bin leaks into its two neighbours only
    spectrum = 2 * np.abs(np.fft.rfft((x - x.mean()) * w)) / w.sum()
    return spectrum[1:x.size // 2 + 1].astype(np.float32)


def log_spectrogram(x: np.ndarray, nperseg: int = 128) -> np.ndarray:
    r"""Log-power spectrogram of a window: Hann frames of ``nperseg`` samples, hop ``nperseg/2``.

    Parameters
    ----------
    x : ndarray
        Real window, 1-D, length N >= ``nperseg``.
    nperseg : int
        Frame length in samples (even).

    Returns
    -------
    ndarray
        :math:`\log_{10}(P_{k,m} + 10^{-10}\bar P)`, shape ``(nperseg/2 + 1, 1 + (N - nperseg) // (nperseg/2))``
        (frequency, time), float32, with :math:`P_{k,m} = |\sum_n w_n x_{mH+n} e^{-2\pi jkn/L}|^2` and
        :math:`\bar P` its mean. The floor relative to :math:`\bar P` makes a gain a constant offset
        (:math:`2\log_{10} a`), which per-window standardisation removes; only complete frames are used.

    Examples
    --------
    >>> x = np.sin(2 * np.pi * 16 * np.arange(1024) / 128)  # 16 cycles per frame of 128
    >>> s = log_spectrogram(x)
    >>> s.shape, int(np.argmax(s[:, 0]))
    ((65, 15), 16)
    """
    x = np.asarray(x, dtype=float)
    hop = nperseg // 2
    if nperseg < 2 or nperseg % 2 or x.size < nperseg:
        raise ValueError(f"logspec: nperseg must be even, at least 2 and at most the window ({x.size}), not {nperseg}")
    frames = np.lib.stride_tricks.sliding_window_view(x, nperseg)[::hop]
    power = np.abs(np.fft.rfft(frames * np.hanning(nperseg + 1)[:-1], axis=1)) ** 2
    return np.log10(power + 1e-10 * max(power.mean(), np.finfo(float).tiny)).T.astype(np.float32)


def input_shape(kind: str, window: int, nperseg: int = 128) -> tuple[int, ...]:
    """The shape of one channel of input ``kind`` computed from a window of ``window`` samples."""
    if kind == "logspec":
        return nperseg // 2 + 1, 1 + (window - nperseg) // (nperseg // 2)
    return (window // 2,) if kind in SPECTRUM_INPUTS else (window,)


def model_input(x: np.ndarray, kind: str, rate: float, band=None, nperseg: int = 128) -> np.ndarray:
    """Input ``kind`` of a window ``x`` of shape ``(channels, window)`` sampled at ``rate`` (Hz, or samples
    per revolution), one transform per channel: ``(channels, *input_shape(kind, window))``, float32."""
    if kind == "raw":
        return x
    if kind == "envelope":
        return np.stack([envelope_input(c, rate, band) for c in x])
    if kind == "order":
        return np.stack([order_spectrum(c) for c in x])
    if kind == "logspec":
        return np.stack([log_spectrogram(c, nperseg) for c in x])
    raise ValueError(f"input: one of {', '.join(INPUTS)}, not {kind!r}")
