r"""Gear diagnostics: time-synchronous averaging and the classical gear condition indicators.

Conventions (the recommendations of the project's indicator notes, section 9)
------------------------------------------------------------------------------
* Everything downstream of :func:`tsa` works in the order domain on exactly one revolution of the
  gear's shaft: bin :math:`k` of the :math:`N`-point DFT :math:`X_k` of the average is shaft order
  :math:`k`, so every shaft and mesh harmonic sits on a bin and removing a component means zeroing
  its bin (an ideal, zero-phase, leakage-free filter; never a causal IIR filter on one revolution).
* The decompositions and indicators take the same arguments: ``tsa``, a one-revolution average of
  :math:`N` points; ``n_teeth``, the number of teeth :math:`Z` of the gear (its mesh order);
  ``n_harmonics`` :math:`H` and ``n_sidebands`` :math:`S`. The defaults are MATLAB's: :math:`H = 2`
  for the shaft order and for each mesh order, :math:`S = 1` for the difference signal. Regular =
  shaft orders :math:`1..H` and mesh orders :math:`hZ`, :math:`h = 1..H`; residual = TSA minus its
  mean minus the regular signal; difference = residual without the orders :math:`hZ \pm s`,
  :math:`s = 1..S`. An order at or above Nyquist (:math:`N/2`) is refused.
* Moments are population moments (divide by :math:`N`) with the mean removed per record; FM4 is
  the Pearson kurtosis of the difference signal (Gaussian 3, sinusoid 1.5).
* NA4 and NB4 are stateful accumulators over a chronological run of records; the running average
  of the variances includes the current record.

The examples take one revolution (256 points) of a 32-tooth gear's mesh tone, ``mesh``, and the
same with a tooth impact, ``impact``.

References
----------
Decker, H.J., Handschuh, R.F., Zakrajsek, J.J. (1994). An enhancement to the NA4 gear vibration
diagnostic parameter. NASA TM-106553.
Dempsey, P.J., Zakrajsek, J.J. (2001). Minimizing load effects on NA4 gear vibration diagnostic
parameter. NASA TM-2001-210671.
Lebold, M., McClintic, K., Campbell, R., Byington, C., Maynard, K. (2000). Review of vibration
analysis methods for gearbox diagnostics and prognostics. Proc. 54th MFPT Meeting, 623-634.
Martin, H.R. (1989). Statistical moment analysis as a means of surface damage detection. Proc. 7th
International Modal Analysis Conference, Las Vegas, 1016-1021.
McFadden, P.D. (1987). A revised model for the extraction of periodic waveforms by time domain
averaging. Mech. Syst. Signal Process. 1(1), 83-95.
Stewart, R.M. (1977). Some useful data analysis techniques for gearbox diagnostics. Univ. of
Southampton, Report MHM/R/10/77.
Swansson, N.S. (1980). Application of vibration signal analysis techniques to signal monitoring.
Conference on Friction and Wear in Engineering, Barton, Australia.
Vecer, P., Kreidl, M., Smid, R. (2005). Condition indicators for gearbox condition monitoring
systems. Acta Polytechnica 45(6).
Zakrajsek, J.J., Townsend, D.P., Decker, H.J. (1993). An analysis of gear fault detection methods as
applied to pitting fatigue failure data. NASA TM-105950.
Zakrajsek, J.J., Handschuh, R.F., Decker, H.J. (1994). Application of fault detection techniques to
spiral bevel gear fatigue data. NASA TM-106467.
"""
from __future__ import annotations

from typing import NamedTuple

import numpy as np
from scipy.interpolate import CubicSpline

from .stats import kurtosis, rms

__all__ = [
    "TSA",
    "tacho_edges",
    "tsa",
    "regular",
    "residual",
    "difference",
    "fm0",
    "fm4",
    "m6a",
    "m8a",
    "er",
    "NA4",
    "NB4",
    "RunKurtosis",
]

class TSA(NamedTuple):
    """Result of :func:`tsa`."""

    signal: np.ndarray
    """The average over one revolution, ``samples_per_rev`` points at uniform shaft angle
    (sample ``n`` at angle ``n / samples_per_rev`` revolutions after the first tacho edge)."""
    n_revs: int
    """Number of revolutions averaged."""
    speed_hz: float
    """Mean speed of the analysed shaft over the averaged revolutions (Hz)."""
    edges: np.ndarray
    """Times (s) of the tacho rising edges found in the record."""


def tacho_edges(tacho, fs):
    r"""Times of the rising edges of a once-per-revolution pulse train.

    Parameters
    ----------
    tacho : array_like
        Pulse train, 1-D (two levels; datagen's is 0 between pulses and 1 during them).
    fs : float
        Sampling rate, Hz; sample :math:`n` is at :math:`t_n = n / f_s`.

    Returns
    -------
    ndarray
        Edge times (s), increasing.

    Notes
    -----
    The train is normalised to :math:`[0, 1]` by its minimum and maximum. An edge is a crossing of
    0.5 from below, between samples :math:`n-1` and :math:`n`; its time is

    .. math:: t_e = t_{n-1} + \frac{1.5 - x_{n-1} - x_n}{f_s}

    This is exact for a step averaged over each sample interval (as
    :func:`datagen.sim.sensors.tacho_pulses` writes it): such an edge is a ramp one sample wide
    centred on :math:`t_e`, touching at most one sample strictly between the two levels, and
    :math:`\sum (1 - x)` over the low-to-high transition equals :math:`(t_e - t_{n-1}) f_s + 1/2`.
    For a pulse sampled without averaging it locates the edge to within half a sample.

    Examples
    --------
    >>> tacho_edges([0, 0, 1, 1, 0, 0, 1], fs=1000.0)
    array([0.0015, 0.0055])
    """
    x = np.asarray(tacho, dtype=float)
    lo, hi = x.min(initial=0.0), x.max(initial=0.0)
    if not hi > lo:
        return np.zeros(0)
    x = (x - lo) / (hi - lo)
    n = np.flatnonzero((x[:-1] < 0.5) & (x[1:] >= 0.5)) + 1
    return (n - 1 + 1.5 - x[n - 1] - x[n]) / fs


def tsa(signal, fs, tacho, n_revs=None, samples_per_rev=None, ratio=1.0):
    r"""Time-synchronous average by angular resampling between once-per-revolution tacho pulses.

    Parameters
    ----------
    signal : array_like
        Vibration signal, 1-D, sampled at `fs` on the same clock as `tacho`.
    fs : float
        Sampling rate, Hz.
    tacho : array_like
        Once-per-revolution pulse train of the tacho shaft, same length as `signal` (see
        :func:`tacho_edges`).
    n_revs : int or None, optional
        Number of revolutions of the analysed shaft to average, from the first edge; default all
        complete revolutions.
    samples_per_rev : int or None, optional
        Points per revolution :math:`N_s`; default the number of samples in the shortest
        revolution, :math:`\mathrm{round}(f_s \min_k \Delta t_k)` (as MATLAB ``tsa``). Take at least
        2.56 times the highest order of interest.
    ratio : float, optional
        Turns of the analysed shaft per turn of the tacho shaft (default 1: the gear sits on the
        tacho shaft). For a gear on another shaft give the exact gear ratio, e.g.
        ``z_tacho_gear / z_other_gear``.

    Returns
    -------
    TSA
        ``signal`` (one revolution, order domain), ``n_revs``, ``speed_hz`` and ``edges``.

    Notes
    -----
    With the tacho edges :math:`t_k` at tacho-shaft angles :math:`\varphi = k` revolutions, the
    time :math:`t(\varphi)` is a cubic spline through the points :math:`(k, t_k)` (a smooth
    phase, exact for a constant speed and second order in the speed change within a revolution).
    Revolution :math:`m` of the analysed shaft is resampled at the angles
    :math:`\psi = m + n / N_s`, i.e. at :math:`t(\psi / \rho)` with :math:`\rho` = `ratio`, by
    cubic-spline interpolation of the signal, and the average is

    .. math:: \bar{x}[n] = \frac{1}{R}\sum_{m=0}^{R-1} x\!\left(t\!\left(\frac{m + n/N_s}{\rho}\right)\right),
              \qquad n = 0..N_s-1

    Without angular resampling a small speed variation destroys the high orders (a 2 % wobble
    leaves 17 % of order 20 in a fixed-length average); with it, orders are recovered to within
    a fraction of a percent. Averaging :math:`R` revolutions divides the power of
    non-synchronous noise by about :math:`R`.

    McFadden (1987); Lebold et al. (2000).

    Examples
    --------
    A 10 Hz shaft with a once-per-revolution pulse, and its order 32 recorded at 10 kHz:

    >>> fs = 10_000.0
    >>> t = np.arange(10_000) / fs
    >>> tacho = (t * 10 % 1 < 0.01).astype(float)
    >>> avg = tsa(np.sin(2 * np.pi * 320 * t), fs, tacho)
    >>> avg.n_revs, avg.speed_hz, avg.signal.size
    (8, 10.0, 1000)
    """
    x = np.asarray(signal, dtype=float)
    if x.ndim != 1 or np.shape(tacho) != x.shape:
        raise ValueError("signal and tacho must be 1-D arrays of the same length")
    if not ratio > 0:
        raise ValueError("ratio must be > 0")
    edges = tacho_edges(tacho, fs)
    available = int(np.floor(ratio * (edges.size - 1) + 1e-9)) if edges.size >= 2 else 0
    if available < 1:
        raise ValueError(f"the tacho holds {edges.size} edge(s): no complete revolution to average")
    if n_revs is None:
        n_revs = available
    elif not 1 <= n_revs <= available:
        raise ValueError(f"n_revs must be in 1..{available} (complete revolutions in the record)")
    time_at = CubicSpline(np.arange(edges.size), edges)  # linear for two edges, quadratic for three
    starts = time_at(np.arange(n_revs + 1) / ratio)
    if samples_per_rev is None:
        samples_per_rev = round(np.min(np.diff(starts)) * fs)
    if samples_per_rev < 4:
        raise ValueError("samples_per_rev must be >= 4")
    angles = np.arange(n_revs)[:, None] + np.arange(samples_per_rev)[None, :] / samples_per_rev
    times = time_at(angles.ravel() / ratio)
    values = CubicSpline(np.arange(x.size) / fs, x)(times).reshape(n_revs, samples_per_rev)
    return TSA(values.mean(axis=0), n_revs, float(n_revs / (starts[-1] - starts[0])), edges)


# ------------------------------------------------------------------------------ decomposition


def _spectrum(tsa_signal, n_teeth, n_harmonics, n_sidebands):
    """rfft of a one-revolution TSA, checking that the orders asked for lie below Nyquist."""
    x = np.asarray(tsa_signal, dtype=float)
    if x.ndim != 1:
        raise ValueError("tsa must be a 1-D one-revolution average")
    if n_teeth < 1 or n_harmonics < 1 or n_sidebands < 0:
        raise ValueError("need n_teeth >= 1, n_harmonics >= 1, n_sidebands >= 0")
    top = n_harmonics * n_teeth + n_sidebands
    if top >= x.size // 2:
        raise ValueError(f"order {top} is not below the Nyquist order {x.size // 2} of a {x.size}-point "
                         f"revolution; resample the TSA with more points per revolution")
    return np.fft.rfft(x)


def _keep(spectrum, orders, n):
    """The real signal made of the given orders only."""
    mask = np.zeros(spectrum.size)
    mask[list(orders)] = 1.0
    return np.fft.irfft(spectrum * mask, n)


def _regular_orders(n_teeth, n_harmonics, n_sidebands):
    shaft = range(1, n_harmonics + 1)
    mesh = (h * n_teeth + s for h in range(1, n_harmonics + 1) for s in range(-n_sidebands, n_sidebands + 1))
    return {*shaft, *mesh}


def regular(tsa, n_teeth, n_harmonics=2, n_sidebands=0):
    r"""Regular meshing signal of a one-revolution TSA.

    The shaft orders :math:`1..H` and the mesh orders :math:`hZ \pm s`, :math:`s = 0..S`, kept by bin
    zeroing: :math:`y = \mathcal{F}^{-1}\{X_k\,[k \in \mathcal{O}]\}` (Stewart 1977; Lebold et al.
    2000; Vecer et al. 2005).

    Parameters
    ----------
    tsa, n_teeth, n_harmonics, n_sidebands
        :math:`N`-point TSA, :math:`Z`, :math:`H`, :math:`S` (module docstring); here :math:`S`
        defaults to 0, as MATLAB ``tsaregular``.

    Returns
    -------
    ndarray
        :math:`y`, :math:`N` points, zero mean.

    Examples
    --------
    >>> mesh = np.cos(2 * np.pi * 32 * np.arange(256) / 256)
    >>> impact = mesh + (np.arange(256) == 96)
    >>> round(float(np.abs(regular(impact, 32) - mesh).max()), 4)  # the impact's share of orders 1, 2, 32, 64
    0.0313
    """
    x = np.asarray(tsa, dtype=float)
    return _keep(_spectrum(x, n_teeth, n_harmonics, n_sidebands), _regular_orders(n_teeth, n_harmonics, n_sidebands),
                 x.size)


def residual(tsa, n_teeth, n_harmonics=2):
    r"""Residual signal: the TSA without its mean and its :func:`regular` signal (no sidebands).

    :math:`r = \bar{x} - \langle\bar{x}\rangle - y`, as MATLAB ``tsaresidual``; higher shaft orders and
    all sidebands remain. It is the :func:`difference` signal with ``n_sidebands=0`` (some authors
    also remove the first sidebands and call the result residual). Used by NA4.

    Parameters
    ----------
    tsa, n_teeth, n_harmonics
        :math:`N`-point TSA, :math:`Z`, :math:`H` (module docstring).

    Returns
    -------
    ndarray
        :math:`r`, :math:`N` points.

    Examples
    --------
    >>> mesh = np.cos(2 * np.pi * 32 * np.arange(256) / 256)
    >>> float(np.abs(residual(mesh, 32)).max()) < 1e-12
    True
    """
    return difference(tsa, n_teeth, n_harmonics, n_sidebands=0)


def difference(tsa, n_teeth, n_harmonics=2, n_sidebands=1):
    r"""Difference signal: the residual without the sidebands :math:`hZ \pm s`, :math:`s = 1..S`.

    .. math:: d = \mathcal{F}^{-1}\{X_k\,[k \notin \{0\} \cup \{1..H\} \cup
              \{hZ + s : h = 1..H,\ |s| \le S\}]\}

    A localised tooth fault (crack, spall) shows as a short transient in :math:`d` once the regular
    meshing pattern and its modulation sidebands are gone. Used by FM4, M6A, M8A, ER.

    Parameters
    ----------
    tsa, n_teeth, n_harmonics, n_sidebands
        :math:`N`-point TSA, :math:`Z`, :math:`H`, :math:`S` (module docstring; MATLAB's defaults).

    Returns
    -------
    ndarray
        :math:`d`, :math:`N` points, zero mean.

    Examples
    --------
    >>> mesh = np.cos(2 * np.pi * 32 * np.arange(256) / 256)
    >>> impact = mesh + (np.arange(256) == 96)
    >>> int(np.argmax(difference(impact, 32)))
    96
    """
    x = np.asarray(tsa, dtype=float)
    spec = _spectrum(x, n_teeth, n_harmonics, n_sidebands)
    spec[0] = 0.0
    spec[list(_regular_orders(n_teeth, n_harmonics, n_sidebands))] = 0.0
    return np.fft.irfft(spec, x.size)


# ------------------------------------------------------------------------------ indicators


def _moment_ratio(z, k):
    """:math:`m_k / m_2^{k/2}` with population central moments."""
    dev = z - z.mean()
    m2 = np.mean(dev**2)
    return float(np.mean(dev**k) / m2 ** (k / 2))


def _central_moments(z):
    dev = z - z.mean()
    sq = dev**2
    return float(sq.mean()), float(np.mean(sq**2))


def fm0(tsa, n_teeth, n_harmonics=2):
    r"""FM0: peak-to-peak of the TSA over the sum of the mesh harmonic amplitudes (Stewart 1977).

    .. math:: \mathrm{FM0} = \frac{\max\bar{x} - \min\bar{x}}{\sum_{h=1}^{H} P_h},
              \qquad P_h = \frac{2\,|X_{hZ}|}{N}

    :math:`P_h` is the single-sided peak amplitude of mesh order :math:`hZ` (no DC term). A single
    mesh tone gives 2; :math:`\cos 2\pi Z\theta + \tfrac12\cos 4\pi Z\theta` gives 1.5. FM0 rises
    when the peak-to-peak grows without the mesh tones (a localised fault) and falls when the mesh
    tones grow (heavy wear).

    Parameters
    ----------
    tsa, n_teeth, n_harmonics
        :math:`N`-point TSA, :math:`Z`, :math:`H` (module docstring).

    Returns
    -------
    float

    Examples
    --------
    >>> mesh = np.cos(2 * np.pi * 32 * np.arange(256) / 256)
    >>> impact = mesh + (np.arange(256) == 96)
    >>> round(fm0(mesh, 32), 6), round(fm0(impact, 32), 2)
    (2.0, 2.95)
    """
    x = np.asarray(tsa, dtype=float)
    spec = _spectrum(x, n_teeth, n_harmonics, 0)
    mesh = 2.0 * np.abs(spec[[h * n_teeth for h in range(1, n_harmonics + 1)]]).sum() / x.size
    return float(np.ptp(x) / mesh)


def fm4(tsa, n_teeth, n_harmonics=2, n_sidebands=1):
    r"""FM4: normalised kurtosis of the :func:`difference` signal (Stewart 1977).

    3 for a Gaussian difference signal, 1.5 for a sinusoid, large for an isolated transient.

    .. math:: \mathrm{FM4} = \frac{N\sum_{i=1}^N (d_i - \bar d)^4}{\left[\sum_{i=1}^N (d_i - \bar d)^2\right]^2}

    Parameters
    ----------
    tsa, n_teeth, n_harmonics, n_sidebands
        :math:`N`-point TSA, :math:`Z`, :math:`H`, :math:`S` (module docstring).

    Returns
    -------
    float

    Examples
    --------
    >>> mesh = np.cos(2 * np.pi * 32 * np.arange(256) / 256)
    >>> impact = mesh + (np.arange(256) == 96)
    >>> round(fm4(impact, 32))
    223
    """
    return float(kurtosis(difference(tsa, n_teeth, n_harmonics, n_sidebands)))


def m6a(tsa, n_teeth, n_harmonics=2, n_sidebands=1):
    r"""M6A: normalised sixth moment of the :func:`difference` signal (Martin 1989).

    15 for Gaussian, 2.5 for a sinusoid; more sensitive than FM4 to a few large peaks.

    .. math:: \mathrm{M6A} = \frac{N^2\sum (d_i - \bar d)^6}{\left[\sum (d_i - \bar d)^2\right]^3}

    Parameters
    ----------
    tsa, n_teeth, n_harmonics, n_sidebands
        :math:`N`-point TSA, :math:`Z`, :math:`H`, :math:`S` (module docstring).

    Returns
    -------
    float

    Examples
    --------
    >>> mesh = np.cos(2 * np.pi * 32 * np.arange(256) / 256)
    >>> impact = mesh + (np.arange(256) == 96)
    >>> m6a(impact, 32) > fm4(impact, 32) ** 2
    True
    """
    return _moment_ratio(difference(tsa, n_teeth, n_harmonics, n_sidebands), 6)


def m8a(tsa, n_teeth, n_harmonics=2, n_sidebands=1):
    r"""M8A: normalised eighth moment of the :func:`difference` signal (Martin 1989).

    105 for Gaussian, 4.375 for a sinusoid.

    .. math:: \mathrm{M8A} = \frac{N^3\sum (d_i - \bar d)^8}{\left[\sum (d_i - \bar d)^2\right]^4}

    The power of the denominator is :math:`N^3` (some public code uses :math:`N^2`, which divides
    M8A by :math:`N`).

    Parameters
    ----------
    tsa, n_teeth, n_harmonics, n_sidebands
        :math:`N`-point TSA, :math:`Z`, :math:`H`, :math:`S` (module docstring).

    Returns
    -------
    float

    Examples
    --------
    >>> mesh = np.cos(2 * np.pi * 32 * np.arange(256) / 256)
    >>> impact = mesh + (np.arange(256) == 96)
    >>> m8a(impact, 32) > m6a(impact, 32) > fm4(impact, 32)
    True
    """
    return _moment_ratio(difference(tsa, n_teeth, n_harmonics, n_sidebands), 8)


def er(tsa, n_teeth, n_harmonics=2, n_sidebands=1):
    r"""Energy ratio of the :func:`difference` and the :func:`regular` signal (Swansson 1980).

    :math:`\mathrm{ER} = \mathrm{RMS}(d) / \mathrm{RMS}(y)`, :math:`y` without sidebands. ER rises
    for heavy, distributed wear, when energy moves from the regular meshing pattern into the rest
    of the signal.

    Parameters
    ----------
    tsa, n_teeth, n_harmonics, n_sidebands
        :math:`N`-point TSA, :math:`Z`, :math:`H`, :math:`S` (module docstring).

    Returns
    -------
    float

    Examples
    --------
    >>> mesh = np.cos(2 * np.pi * 32 * np.arange(256) / 256)
    >>> impact = mesh + (np.arange(256) == 96)
    >>> round(er(impact, 32), 3)
    0.085
    """
    return float(rms(difference(tsa, n_teeth, n_harmonics, n_sidebands)) / rms(regular(tsa, n_teeth, n_harmonics)))


class RunKurtosis:
    r"""Kurtosis of a record normalised by the run-averaged variance: the accumulator of NA4 and NB4.

    Parameters
    ----------
    baseline : int or None, optional
        None (default): the denominator averages every record of the run so far. An integer
        :math:`B`: it averages the first :math:`B` records and is then frozen (normalisation by a
        healthy baseline, as NA4*).

    Notes
    -----
    Fed in chronological order with the population central moments :math:`m_2, m_4` of each
    record's signal, record :math:`M` gives

    .. math:: K_M = \frac{m_{4,M}}{\left[\frac{1}{M'}\sum_{j=1}^{M'} m_{2,j}\right]^2},
              \qquad M' = M \text{ (running) or } \min(M, B) \text{ (baseline)}

    The first record gives its own kurtosis. :meth:`reset` starts a new run.

    Examples
    --------
    >>> run = RunKurtosis()
    >>> run.update_moments(1.0, 3.0), run.update_moments(3.0, 27.0)  # 27 / ((1 + 3) / 2) ** 2
    (3.0, 6.75)
    """

    def __init__(self, baseline=None):
        if baseline is not None and baseline < 1:
            raise ValueError("baseline must be None or >= 1 records")
        self.baseline = baseline
        self.reset()

    def reset(self):
        """Forget the run (a new run, or a change of load regime): the next record is record 1."""
        self.count = 0
        self._variance_sum = 0.0

    def update_moments(self, m2, m4):
        """Add the next record, given by its moments ``m2, m4``, and return the current value."""
        if self.baseline is None or self.count < self.baseline:
            self._variance_sum += m2
            self.count += 1
        return float(m4 / (self._variance_sum / self.count) ** 2)


class _TsaRunKurtosis(RunKurtosis):
    """A :class:`RunKurtosis` of a signal derived from each record's TSA."""

    def moments(self, tsa):
        """``(m2, m4)``: population central moments of the record's signal."""
        return _central_moments(self._signal(np.asarray(tsa, dtype=float)))

    def update(self, tsa):
        """Add the next record of the run (chronological order) and return the current value."""
        return self.update_moments(*self.moments(tsa))

    def _signal(self, tsa):
        """The signal whose moments the subclass accumulates (residual for NA4, envelope for NB4)."""
        raise TypeError(f"{type(self).__name__} is abstract: use NA4 or NB4")


class NA4(_TsaRunKurtosis):
    r"""NA4: kurtosis of the current residual over the run-averaged residual variance.

    Parameters
    ----------
    n_teeth : int
        Number of teeth :math:`Z` of the monitored gear.
    n_harmonics : int, optional
        Decomposition of :func:`residual` (default 2).
    baseline : int or None, optional
        None (default): the classical NA4, whose denominator averages every record of the run so
        far. An integer :math:`B`: the denominator averages the first :math:`B` records and is then
        frozen (NA4*-like: normalised by the healthy baseline).

    Notes
    -----
    Feed the records of one run in chronological order with :meth:`update` (a TSA) or
    :meth:`update_moments`; :meth:`reset` starts a new run (for example at a load change, as
    Dempsey & Zakrajsek 2001 segregate the average per load regime). With :math:`r_j` the residual
    of record :math:`j` and :math:`m_k` population central moments, record :math:`M` gives

    .. math:: \mathrm{NA4}_M = \frac{m_4(r_M)}{\left[\frac{1}{M}\sum_{j=1}^{M} m_2(r_j)\right]^2}
              = \frac{N\sum_i (r_{iM} - \bar r_M)^4}
                     {\left\{\frac1M\sum_{j=1}^M\left[\sum_i (r_{ij} - \bar r_j)^2\right]\right\}^2}

    The average includes the current record, so the first record gives the residual's kurtosis.
    As damage grows, the numerator grows faster than the averaged variance, so NA4 keeps trending
    after the onset of damage instead of re-normalising itself like a plain kurtosis.

    Zakrajsek et al. (1993); Decker et al. (1994); Lebold et al. (2000).

    Examples
    --------
    Two healthy records, then two with a tooth impact: NA4 jumps and stays up.

    >>> mesh = np.cos(2 * np.pi * 32 * np.arange(256) / 256)
    >>> impact = mesh + (np.arange(256) == 96)
    >>> run, rng = NA4(n_teeth=32), np.random.default_rng(0)
    >>> records = [mesh + rng.normal(0, 0.1, 256) + (k >= 2) * (np.arange(256) == 96) for k in range(4)]
    >>> [round(run.update(record), 1) for record in records]
    [2.9, 3.9, 21.5, 33.6]
    """

    def __init__(self, n_teeth, n_harmonics=2, baseline=None):
        self.n_teeth, self.n_harmonics = n_teeth, n_harmonics
        super().__init__(baseline)

    def _signal(self, tsa):
        return residual(tsa, self.n_teeth, self.n_harmonics)


class NB4(_TsaRunKurtosis):
    r"""NB4: NA4 applied to the envelope of the TSA band-passed around the mesh order.

    Parameters
    ----------
    n_teeth : int
        Number of teeth :math:`Z`.
    n_sidebands : int
        :math:`S_{nb}`: the band keeps the orders :math:`Z - S_{nb} .. Z + S_{nb}` (the band
        :math:`Z \pm (S_{nb} + \tfrac12)` orders); required, as the literature leaves it open.
    baseline : int or None, optional
        As for :class:`NA4`.

    Notes
    -----
    With :math:`b` the TSA reduced to the orders of the band (bin zeroing) and
    :math:`s = |b + j\mathcal{H}\{b\}|` its Hilbert envelope (one-sided spectrum, doubled),

    .. math:: \mathrm{NB4}_M = \frac{m_4(s_M)}{\left[\frac{1}{M}\sum_{j=1}^{M} m_2(s_j)\right]^2}

    A localised tooth fault modulates the mesh; the envelope carries that modulation while the
    steady mesh tone only sets its mean, which the central moments remove.

    Zakrajsek, Handschuh & Decker (1994); Lebold et al. (2000).

    Examples
    --------
    >>> run = NB4(n_teeth=32, n_sidebands=3)
    >>> mesh = np.cos(2 * np.pi * 32 * np.arange(256) / 256)
    >>> noise = np.random.default_rng(0).normal(0, 0.1, 256)
    >>> round(run.update(mesh + noise), 1)  # the first record: its envelope's kurtosis
    2.5
    """

    def __init__(self, n_teeth, n_sidebands, baseline=None):
        self.n_teeth, self.n_sidebands = n_teeth, n_sidebands
        super().__init__(baseline)

    def _signal(self, tsa):
        spec = _spectrum(tsa, self.n_teeth, 1, self.n_sidebands)
        band = np.zeros(tsa.size, dtype=complex)
        orders = np.arange(self.n_teeth - self.n_sidebands, self.n_teeth + self.n_sidebands + 1)
        band[orders] = 2.0 * spec[orders]
        return np.abs(np.fft.ifft(band))
