"""Rolling-element bearing diagnostics: kinematic frequencies and envelope analysis.

Conventions
-----------
* Frequencies in Hz (or in orders, if the shaft speed is given in orders).
* ``bsf`` is the ball *spin* frequency; ``two_bsf`` (= 2 BSF) is the rate at
  which a ball spall strikes the races, quoted as "rolling element" frequency
  in some tables (CWRU). Faults on a ball are usually seen at ``two_bsf``,
  modulated at ``ftf``.
* The envelope spectrum is band-pass (zero-phase Butterworth) -> analytic
  signal -> squared envelope (plain envelope optional) -> mean removed ->
  optional window -> single-sided amplitude spectrum with coherent-gain
  scaling, so that a tone of amplitude A in the envelope reads A.
"""
from __future__ import annotations

from typing import NamedTuple

import numpy as np
from scipy.signal import butter, get_window, hilbert, sosfiltfilt

__all__ = [
    "BearingFrequencies",
    "Sidebands",
    "bearing_frequencies",
    "bandpass",
    "envelope",
    "envelope_spectrum",
    "band_amplitude",
    "fault_band_amplitudes",
    "dominant_line",
    "sideband_ratio",
]


class BearingFrequencies(NamedTuple):
    """Bearing characteristic frequencies, in the unit of the shaft speed."""

    ftf: float
    """Fundamental train (cage) frequency."""
    bpfo: float
    """Ball pass frequency, outer race."""
    bpfi: float
    """Ball pass frequency, inner race."""
    bsf: float
    """Ball spin frequency."""
    two_bsf: float
    """Twice the ball spin frequency (ball defect striking both races)."""


class Sidebands(NamedTuple):
    """Sideband measurement returned by :func:`sideband_ratio`."""

    carrier: float
    """Frequency of the carrier line actually found (Hz)."""
    lower: float
    """Amplitude at ``carrier - order*fm`` divided by ``floor``."""
    upper: float
    """Amplitude at ``carrier + order*fm`` divided by ``floor``."""
    floor: float
    """Local noise floor: median of the spectrum around the carrier."""


def bearing_frequencies(n_balls, ball_d, pitch_d, contact_angle_deg, shaft_hz):
    r"""Kinematic characteristic frequencies of a rolling-element bearing.

    Parameters
    ----------
    n_balls : int
        Number of rolling elements, :math:`n`.
    ball_d : float
        Ball (roller) diameter, :math:`d`. Any length unit, same as `pitch_d`.
    pitch_d : float
        Pitch diameter, :math:`D` (use the catalogue value, not
        (bore + OD)/2).
    contact_angle_deg : float
        Contact angle :math:`\varphi`, degrees.
    shaft_hz : float
        Speed of the inner race relative to the (stationary) outer race,
        :math:`f_r`, in Hz (or orders).

    Returns
    -------
    BearingFrequencies
        ``ftf, bpfo, bpfi, bsf, two_bsf`` in the unit of `shaft_hz`,
        unrounded.

    Notes
    -----
    With :math:`r = (d/D)\cos\varphi`:

    .. math::

        \mathrm{FTF} = \frac{f_r}{2}(1-r),\quad
        \mathrm{BPFO} = \frac{n f_r}{2}(1-r),\quad
        \mathrm{BPFI} = \frac{n f_r}{2}(1+r),\quad
        \mathrm{BSF} = \frac{D}{2d} f_r (1-r^2)

    These assume pure rolling; real frequencies deviate by about 1-2 %
    through slip, so search spectra with a relative tolerance.

    References
    ----------
    .. [1] Randall, R.B., Antoni, J., "Rolling element bearing diagnostics -
           A tutorial", Mech. Syst. Signal Process. 25(2), 485-520, 2011.

    Examples
    --------
    >>> bf = bearing_frequencies(12, 7.12, 38.5, 0.0, 10.0)
    >>> round(bf.bpfo, 4), round(bf.bpfi, 4)
    (48.9039, 71.0961)
    """
    if n_balls < 1:
        raise ValueError("n_balls must be >= 1")
    if not 0 < ball_d < pitch_d:
        raise ValueError("need 0 < ball_d < pitch_d")
    r = ball_d / pitch_d * np.cos(np.deg2rad(contact_angle_deg))
    ftf = 0.5 * shaft_hz * (1.0 - r)
    bsf = pitch_d / (2.0 * ball_d) * shaft_hz * (1.0 - r * r)
    return BearingFrequencies(
        ftf=float(ftf),
        bpfo=float(n_balls * ftf),
        bpfi=float(0.5 * n_balls * shaft_hz * (1.0 + r)),
        bsf=float(bsf),
        two_bsf=float(2.0 * bsf),
    )


def bandpass(signal, fs, band, order=4):
    r"""Zero-phase Butterworth band-pass filter.

    Parameters
    ----------
    signal : array_like
        Real signal, 1-D.
    fs : float
        Sampling rate, Hz.
    band : (float, float)
        Pass band edges ``(f_lo, f_hi)`` in Hz, ``0 < f_lo < f_hi < fs/2``.
    order : int, optional
        Order of the Butterworth prototype (default 4; the band-pass has
        ``2*order`` poles).

    Returns
    -------
    ndarray
        Filtered signal, same length as `signal`.

    Notes
    -----
    The filter is designed in second-order sections and applied forward and
    backward (``scipy.signal.sosfiltfilt``), so the phase is zero and the
    magnitude response is :math:`|H(f)|^2`, with -6 dB at the band edges.

    Examples
    --------
    >>> fs = 20_000.0
    >>> t = np.arange(20_000) / fs
    >>> x = (1 + np.cos(2 * np.pi * 100 * t)) * np.sin(2 * np.pi * 3000 * t)  # 3 kHz modulated at 100 Hz
    >>> round(float(np.std(bandpass(x, fs, (2500, 3500)))), 3)
    0.866
    """
    f_lo, f_hi = band
    if not 0 < f_lo < f_hi < fs / 2:
        raise ValueError("band must satisfy 0 < f_lo < f_hi < fs/2")
    sos = butter(order, (f_lo, f_hi), btype="bandpass", fs=fs, output="sos")
    return sosfiltfilt(sos, np.asarray(signal, dtype=float))


def envelope(signal, fs, band=None, squared=True, order=4):
    r"""Hilbert (squared) envelope, optionally after a band-pass.

    Parameters
    ----------
    signal : array_like
        Real signal, 1-D.
    fs : float
        Sampling rate, Hz.
    band : (float, float) or None, optional
        Band-pass edges in Hz (see :func:`bandpass`); None uses the full band.
    squared : bool, optional
        Return :math:`|z|^2` (default, recommended by Randall) instead of
        :math:`|z|`.
    order : int, optional
        Butterworth prototype order of the band-pass (default 4).

    Returns
    -------
    ndarray
        Envelope (unit of `signal`) or squared envelope (unit squared), mean
        not removed.

    Notes
    -----
    The analytic signal is :math:`z = b + j\mathcal{H}\{b\}`, with :math:`b`
    the band-passed signal, computed by the FFT method
    (``scipy.signal.hilbert``). For
    :math:`b = (1 + m\cos 2\pi f_m t)\cos 2\pi f_c t` the envelope is
    :math:`1 + m\cos 2\pi f_m t` and the squared envelope
    :math:`1 + m^2/2 + 2m\cos 2\pi f_m t + (m^2/2)\cos 4\pi f_m t`.

    References
    ----------
    .. [1] Randall, R.B., Antoni, J., "Rolling element bearing diagnostics -
           A tutorial", Mech. Syst. Signal Process. 25(2), 485-520, 2011.

    Examples
    --------
    >>> fs = 20_000.0
    >>> t = np.arange(20_000) / fs
    >>> x = (1 + np.cos(2 * np.pi * 100 * t)) * np.sin(2 * np.pi * 3000 * t)  # 3 kHz modulated at 100 Hz
    >>> e = envelope(x, fs, (2500, 3500), squared=False)[5000:15000]
    >>> round(float(e.max()), 2), round(float(e.min()), 2)
    (2.0, 0.0)
    """
    x = np.asarray(signal, dtype=float)
    if band is not None:
        x = bandpass(x, fs, band, order=order)
    z = hilbert(x)
    mag2 = z.real**2 + z.imag**2
    return mag2 if squared else np.sqrt(mag2)


def envelope_spectrum(signal, fs, band=None, squared=True, order=4, window=None):
    r"""Single-sided amplitude spectrum of the (squared) envelope.

    Parameters
    ----------
    signal : array_like
        Real signal, 1-D, length N.
    fs : float
        Sampling rate, Hz.
    band : (float, float) or None, optional
        Band-pass edges in Hz applied before demodulation (zero-phase
        Butterworth, see :func:`bandpass`); None demodulates the full band.
    squared : bool, optional
        Squared envelope spectrum (SES, default) or envelope spectrum (ES).
    order : int, optional
        Butterworth prototype order of the band-pass (default 4).
    window : str, tuple or None, optional
        Window applied to the mean-removed envelope, any specification
        accepted by ``scipy.signal.get_window`` (e.g. ``"hann"``); None
        (default) is rectangular.

    Returns
    -------
    freqs : ndarray
        Frequencies :math:`k f_s/N`, :math:`k = 0..\lfloor N/2\rfloor`, Hz.
    amplitude : ndarray
        Amplitude spectrum, in the unit of the (squared) envelope.

    Notes
    -----
    With :math:`e` the envelope of :func:`envelope` minus its mean, :math:`w`
    the window and :math:`E_k = \sum_n w_n e_n e^{-2\pi jkn/N}`,

    .. math:: A_k = c_k \frac{|E_k|}{\sum_n w_n},\qquad
              c_k = \begin{cases}1 & k = 0 \text{ or } k = N/2\\
                                 2 & \text{otherwise}\end{cases}

    so a tone :math:`A\cos(2\pi f t)` in the envelope, on a bin, reads
    :math:`A` whatever the window (coherent-gain scaling; with a rectangular
    window this is the usual :math:`2|E_k|/N`). Lines between bins read
    lower (scalloping). The DC bin is about 0 because the mean is removed.
    For an AM tone :math:`(1 + m\cos 2\pi f_m t)\cos 2\pi f_c t` whose
    sidebands lie in the pass band, the ES shows :math:`m` at :math:`f_m`,
    the SES :math:`2m` at :math:`f_m` and :math:`m^2/2` at :math:`2f_m`.

    References
    ----------
    .. [1] Randall, R.B., Antoni, J., "Rolling element bearing diagnostics -
           A tutorial", Mech. Syst. Signal Process. 25(2), 485-520, 2011.
    .. [2] Randall, R.B., "Modern envelope analysis for bearing diagnostics",
           COMADEM 2015.

    Examples
    --------
    >>> fs = 20_000.0
    >>> t = np.arange(20_000) / fs
    >>> x = (1 + np.cos(2 * np.pi * 100 * t)) * np.sin(2 * np.pi * 3000 * t)  # 3 kHz modulated at 100 Hz
    >>> freqs, amplitude = envelope_spectrum(x, fs, (2500, 3500))
    >>> dominant_line(freqs, amplitude, 50, 150)
    100.0
    """
    return _amplitude_spectrum(envelope(signal, fs, band=band, squared=squared, order=order), fs, window)


def _amplitude_spectrum(env, fs, window=None):
    """Frequencies and coherent-gain single-sided amplitude spectrum of ``env`` minus its mean (the
    normalisation of :func:`envelope_spectrum`), for callers that also need the envelope itself."""
    n = env.size
    w = np.ones(n) if window is None else get_window(window, n)
    spec = np.abs(np.fft.rfft((env - env.mean()) * w)) / w.sum()
    spec[1 : (n + 1) // 2] *= 2.0
    return np.fft.rfftfreq(n, d=1.0 / fs), spec


def _bin_width(freqs):
    return float(freqs[1] - freqs[0])


def _max_in(freqs, spectrum, f_lo, f_hi):
    """Index of the maximum of `spectrum` over ``f_lo <= freqs <= f_hi``."""
    idx = np.flatnonzero((freqs >= f_lo) & (freqs <= f_hi))
    if idx.size == 0:
        raise ValueError(f"no spectral line between {f_lo} and {f_hi} Hz")
    return idx[np.argmax(spectrum[idx])]


def band_amplitude(freqs, spectrum, f0, rel_tol=0.02):
    r"""Largest spectral amplitude within a relative tolerance of `f0`.

    Parameters
    ----------
    freqs : ndarray
        Uniformly spaced frequency axis, Hz.
    spectrum : ndarray
        Amplitude spectrum on `freqs`.
    f0 : float
        Target frequency, Hz (e.g. a bearing fault frequency).
    rel_tol : float, optional
        Relative half-width of the search band (default 0.02, the order of
        bearing slip).

    Returns
    -------
    float
        :math:`\max\{A(f) : |f - f_0| \le \max(\epsilon f_0, \Delta f/2)\}`,
        with :math:`\epsilon` = `rel_tol` and :math:`\Delta f` the bin width;
        the floor of half a bin guarantees that the nearest bin is searched.

    Examples
    --------
    >>> freqs = np.arange(0.0, 500.0, 0.5)
    >>> float(band_amplitude(freqs, np.exp(-((freqs - 100.0) / 2.0) ** 2), 101.0))  # within 2 % of 101 Hz
    1.0
    """
    half = max(rel_tol * f0, 0.5 * _bin_width(freqs))
    return float(spectrum[_max_in(freqs, spectrum, f0 - half, f0 + half)])


def fault_band_amplitudes(freqs, spectrum, f0, n_harmonics=3, rel_tol=0.02):
    r"""Amplitudes at the first harmonics of a fault frequency.

    Parameters
    ----------
    freqs, spectrum : ndarray
        Frequency axis (Hz) and amplitude spectrum.
    f0 : float
        Fundamental fault frequency, Hz.
    n_harmonics : int, optional
        Number of harmonics :math:`h = 1..H` (default 3).
    rel_tol : float, optional
        Relative half-width of each search band, applied to :math:`h f_0`
        (slip scales with the harmonic number). Default 0.02.

    Returns
    -------
    ndarray, shape (n_harmonics,)
        ``band_amplitude(freqs, spectrum, h*f0, rel_tol)`` for h = 1..H.

    Examples
    --------
    >>> freqs = np.arange(0.0, 500.0, 0.5)
    >>> lines = np.exp(-((freqs - 100.0) / 2.0) ** 2) + 0.5 * np.exp(-((freqs - 200.0) / 2.0) ** 2)
    >>> fault_band_amplitudes(freqs, lines, 100.0, n_harmonics=2).round(3)
    array([1. , 0.5])
    """
    return np.array(
        [band_amplitude(freqs, spectrum, h * f0, rel_tol) for h in range(1, n_harmonics + 1)]
    )


def dominant_line(freqs, spectrum, f_lo, f_hi):
    """Frequency of the largest spectral line in ``[f_lo, f_hi]``.

    Parameters
    ----------
    freqs, spectrum : ndarray
        Frequency axis (Hz) and amplitude spectrum.
    f_lo, f_hi : float
        Search range, Hz, inclusive.

    Returns
    -------
    float
        Frequency (Hz) of the maximum, quantised to the bin grid.

    Examples
    --------
    >>> freqs = np.arange(0.0, 500.0, 0.5)
    >>> dominant_line(freqs, np.exp(-((freqs - 123.5) / 3.0) ** 2) + np.exp(-((freqs - 300.0) / 3.0) ** 2), 50, 150)
    123.5
    """
    return float(freqs[_max_in(freqs, spectrum, f_lo, f_hi)])


def sideband_ratio(freqs, spectrum, f0, fm, order=1, rel_tol=0.02, floor_halfwidth=None):
    r"""Sidebands at carrier :math:`\pm` `order` :math:`\cdot f_m`, relative to the local floor.

    Used to check that inner-race lines carry shaft-rate sidebands and ball
    lines cage-rate (FTF) sidebands.

    Parameters
    ----------
    freqs, spectrum : ndarray
        Uniform frequency axis (Hz) and amplitude spectrum (e.g. an SES).
    f0 : float
        Nominal carrier frequency, Hz (e.g. BPFI or 2 BSF).
    fm : float
        Modulation frequency, Hz (shaft rate or FTF).
    order : int, optional
        Sideband order :math:`s` (default 1).
    rel_tol : float, optional
        The carrier is the largest line within
        :math:`f_0 \pm \min(\epsilon f_0, f_m/2)`, at least half a bin
        (default :math:`\epsilon` = 0.02), so slip is tracked without
        catching a sideband.
    floor_halfwidth : float or None, optional
        Half-width (Hz) of the noise-floor window around the carrier;
        default :math:`4 s f_m`.

    Returns
    -------
    Sidebands
        ``carrier`` (Hz, found), ``lower`` and ``upper`` ratios and ``floor``.

    Notes
    -----
    With :math:`f_c` the carrier found and :math:`\Delta f` the bin width,

    .. math::

        A_\pm = \max\{A(f) : |f - (f_c \pm s f_m)| \le \max(f_m/4, \Delta f/2)\},
        \qquad
        \text{ratio}_\pm = A_\pm / \operatorname{median}\{A(f) : |f - f_c| \le W\}

    The median is robust to the few lines inside the floor window. A ratio
    near 1-3 means no sideband above the noise; a clear sideband gives
    ratios well above that.

    Examples
    --------
    >>> fs, rng = 20_000.0, np.random.default_rng(0)
    >>> t = np.arange(20_000) / fs
    >>> y = (1 + 0.5 * np.cos(2 * np.pi * 10 * t)) * np.sin(2 * np.pi * 100 * t) + 0.01 * rng.normal(size=t.size)
    >>> freqs, amplitude = np.fft.rfftfreq(y.size, 1 / fs), 2 * np.abs(np.fft.rfft(y)) / y.size
    >>> sb = sideband_ratio(freqs, amplitude, 100.0, 10.0)
    >>> sb.carrier, sb.lower > 10, sb.upper > 10
    (100.0, True, True)
    """
    df = _bin_width(freqs)
    half_c = max(min(rel_tol * f0, 0.5 * fm), 0.5 * df)
    fc = dominant_line(freqs, spectrum, f0 - half_c, f0 + half_c)
    half_s = max(0.25 * fm, 0.5 * df)
    lower = spectrum[_max_in(freqs, spectrum, fc - order * fm - half_s, fc - order * fm + half_s)]
    upper = spectrum[_max_in(freqs, spectrum, fc + order * fm - half_s, fc + order * fm + half_s)]
    width = 4.0 * order * fm if floor_halfwidth is None else floor_halfwidth
    floor = float(np.median(spectrum[(freqs >= fc - width) & (freqs <= fc + width)]))
    if floor <= 0.0:
        raise ValueError("local noise floor is zero; ratios are undefined")
    return Sidebands(carrier=fc, lower=float(lower / floor), upper=float(upper / floor), floor=floor)
