r"""Realism statistics: how a recording looks to a vibration analyst, for comparing simulated and
measured datasets class by class.

Per recording (:func:`recording_statistics`): RMS, crest factor and Pearson kurtosis (from
:mod:`datagen.diagnostics.stats`), the shares of the power below :math:`\min(20\,\mathrm{kHz}, f_s/2)`
in the bands 0-1, 1-5, 5-10 and 10-20 kHz (:func:`band_shares`), the spectral flatness of the Welch
PSD (:func:`spectral_flatness`), the kurtosis in the demodulation band (where bearing impacts ring:
3 for Gaussian vibration, above it for impacts) and the prominence of the squared-envelope lines at BPFO, BPFI and
2 BSF (:func:`line_prominence`) and the depth of the envelope's modulation at the shaft rate
(:func:`shaft_modulation`: an inner-race fault meets the load zone once a revolution). Per class (:func:`class_summary`): min, median and max of each
statistic over the recordings, and the RMS relative to the healthy class's median RMS. Between two
datasets (:func:`compare`): both ranges and whether the simulated median lies inside the measured
range.
"""
from __future__ import annotations

from typing import NamedTuple

import numpy as np
import pandas as pd
from scipy.signal import welch

from ..sim.scenario import FAULT_TYPES
from .bearing import _amplitude_spectrum, band_amplitude, bandpass, bearing_frequencies, envelope
from .stats import crest_factor, kurtosis, rms

__all__ = ["BANDS_HZ", "LINES", "Line", "BearingGeometry", "welch_psd", "band_shares", "spectral_flatness",
           "envelope_band", "line_prominence", "shaft_modulation", "machine_geometry", "fault_lines", "recording_statistics", "class_keys",
           "class_pairs", "class_summary", "compare"]

BANDS_HZ = ((0.0, 1e3), (1e3, 5e3), (5e3, 10e3), (10e3, 20e3))
TOP_HZ = 20e3  # upper limit of the analysed band (and of the demodulation band)
ENVELOPE_LOW_HZ = 2e3  # lower edge of the demodulation band
ENVELOPE_HIGH_FRACTION = 0.45  # upper edge of the demodulation band, fraction of fs (filter margin)
SEGMENT = 4096  # Welch segment length, samples (shorter records: the record length)
LINE_TOLERANCE = 0.02  # relative half-width of the window of a line (bearing slip)
FLOOR_SPAN = (0.5, 1.5)  # floor window around a line, multiples of its frequency
LINES = ("bpfo", "bpfi", "two_bsf")
ALIASES = {"normal": "healthy", "inner_race": "bearing_inner_race", "outer_race": "bearing_outer_race",
           "ball": "bearing_ball"}
RMS_RATIO = "rms_re_healthy"


class Line(NamedTuple):
    """Result of :func:`line_prominence`."""

    frequency: float
    """Frequency of the largest bin within the tolerance of the target (Hz)."""
    peak: float
    """Amplitude of that bin."""
    floor: float
    """Median amplitude over the floor window, the line's window excluded."""
    prominence: float
    """``peak / floor``."""


class BearingGeometry(NamedTuple):
    """A bearing, for :func:`fault_lines`: the arguments of :func:`bearing_frequencies` but the speed."""

    n_balls: int
    ball_d: float
    """Ball diameter (any length unit, the same as ``pitch_d``)."""
    pitch_d: float
    contact_angle_deg: float = 0.0
    shaft_ratio: float = 1.0
    """Speed of the bearing's shaft over the ``speed_hz`` of the recordings."""


def welch_psd(x, fs):
    r"""Welch PSD of the realism statistics: Hann segments of 4096 samples (the record if shorter), half overlap.

    Parameters
    ----------
    x : array_like
        Signal, 1-D.
    fs : float
        Sampling rate, Hz.

    Returns
    -------
    freqs : ndarray
        Frequencies, Hz.
    psd : ndarray
        One-sided PSD, unit of `x` squared per Hz.

    Notes
    -----
    ``scipy.signal.welch`` with its defaults (mean removed per segment) and ``nperseg`` =
    :math:`\min(4096, N)`: at 48 kHz a resolution of 11.7 Hz, enough to place the power in kHz
    bands, with many averages for a stable flatness.

    Examples
    --------
    >>> import numpy as np
    >>> f, p = welch_psd(np.random.default_rng(0).normal(size=48000), 48000.0)
    >>> f.size, round(float(np.mean(p) * 24000.0), 1)  # the variance, 1
    (2049, 1.0)
    """
    return welch(x, fs, nperseg=min(SEGMENT, len(x)))


def _top(fs):
    return min(TOP_HZ, fs / 2)


def band_shares(x, fs, bands=BANDS_HZ):
    r"""Shares of the power below :math:`\min(20\,\mathrm{kHz}, f_s/2)` in frequency bands.

    Parameters
    ----------
    x : array_like
        Signal, 1-D, at least 16 samples.
    fs : float
        Sampling rate, Hz.
    bands : sequence of (float, float), optional
        Band edges ``(f_lo, f_hi)`` in Hz (default 0-1, 1-5, 5-10 and 10-20 kHz), cut at
        :math:`\min(20\,\mathrm{kHz}, f_s/2)`.

    Returns
    -------
    ndarray
        One share per band, in [0, 1]; NaN for a band that starts at or above the limit.

    Notes
    -----
    With :math:`P(f_k)` the Welch PSD (Hann segments of 4096 samples, or the record if shorter) and
    :math:`F = \min(20\,\mathrm{kHz}, f_s/2)`,

    .. math:: s_b = \frac{\sum_{f_{lo} \le f_k < \min(f_{hi}, F)} P(f_k)}{\sum_{f_k \le F} P(f_k)}

    (the last band includes :math:`F`), so bands that tile :math:`[0, F]` sum to 1. Shares, unlike
    levels, compare recordings whatever their calibration; the limit keeps datasets sampled at
    different rates comparable.

    Examples
    --------
    >>> import numpy as np
    >>> t = np.arange(48000) / 48000.0
    >>> band_shares(np.sin(2 * np.pi * 3e3 * t), 48000.0).round(3)
    array([0., 1., 0., 0.])
    """
    x = np.asarray(x, dtype=float)
    if x.ndim != 1 or x.size < 16:
        raise ValueError("x must be a 1-D signal of at least 16 samples")
    f, p = welch_psd(x, fs)
    top = _top(fs)
    total = p[f <= top].sum()
    if not total > 0:
        raise ValueError("the signal has no power below min(20 kHz, fs/2)")
    out = []
    for lo, hi in bands:
        hi = min(hi, top)
        inside = (f >= lo) & ((f < hi) | ((f == top) & (hi == top)))
        out.append(p[inside].sum() / total if lo < top else np.nan)
    return np.array(out)


def spectral_flatness(x, fs, band=None):
    r"""Spectral flatness (Wiener entropy) of the Welch PSD in a band.

    Parameters
    ----------
    x : array_like
        Signal, 1-D, at least 16 samples.
    fs : float
        Sampling rate, Hz.
    band : (float, float) or None, optional
        Band in Hz; default :math:`(0, \min(20\,\mathrm{kHz}, f_s/2)]` (the DC bin excluded).

    Returns
    -------
    float
        Flatness in [0, 1]: near 1 for white noise, near 0 for a tone.

    Notes
    -----
    .. math:: \mathrm{SF} = \frac{\exp\left(\frac1K\sum_k \ln P(f_k)\right)}{\frac1K\sum_k P(f_k)}

    over the :math:`K` Welch bins of the band: the geometric over the arithmetic mean. It tells a
    broadband, noise-like spectrum from one made of lines and resonances, independently of the
    level. Zero bins are floored at the smallest positive double.

    Examples
    --------
    >>> import numpy as np
    >>> noise = np.random.default_rng(0).normal(size=2**16)
    >>> round(spectral_flatness(noise, 48000.0), 2)
    0.98
    """
    x = np.asarray(x, dtype=float)
    if x.ndim != 1 or x.size < 16:
        raise ValueError("x must be a 1-D signal of at least 16 samples")
    lo, hi = band if band is not None else (0.0, _top(fs))
    f, p = welch_psd(x, fs)
    p = p[(f > lo) & (f <= hi)]
    if p.size < 2:
        raise ValueError(f"fewer than two Welch bins in the band {lo:g}-{hi:g} Hz")
    p = np.maximum(p, np.finfo(float).tiny)
    return float(np.exp(np.mean(np.log(p))) / np.mean(p))


def envelope_band(fs):
    r"""Demodulation band of :func:`recording_statistics`: 2 kHz to :math:`\min(20\,\mathrm{kHz}, 0.45 f_s)`.

    Parameters
    ----------
    fs : float
        Sampling rate, Hz; above 2 kHz / 0.45 = 4.44 kHz.

    Returns
    -------
    (float, float)
        Band edges, Hz.

    Notes
    -----
    Bearing impacts excite the structural resonances above a few kHz, where the gear mesh and
    shaft harmonics are weak; the 0.45 :math:`f_s` edge leaves the Butterworth band-pass room below
    Nyquist.

    Examples
    --------
    >>> envelope_band(12000.0)
    (2000.0, 5400.0)
    """
    hi = min(TOP_HZ, ENVELOPE_HIGH_FRACTION * fs)
    if not hi > ENVELOPE_LOW_HZ:
        limit = ENVELOPE_LOW_HZ / ENVELOPE_HIGH_FRACTION
        raise ValueError(f"fs = {fs:g} Hz: the envelope band needs fs > {limit:g} Hz")
    return ENVELOPE_LOW_HZ, float(hi)


def line_prominence(freqs, spectrum, f0, rel_tol=LINE_TOLERANCE):
    r"""Prominence of a spectral line over the local floor.

    Parameters
    ----------
    freqs : ndarray
        Uniform frequency axis, Hz, reaching at least :math:`1.5 f_0`.
    spectrum : ndarray
        Amplitude spectrum on `freqs` (e.g. a squared-envelope spectrum).
    f0 : float
        Target frequency, Hz, > 0 (e.g. BPFO).
    rel_tol : float, optional
        Relative half-width of the line's window (default 0.02, the order of bearing slip).

    Returns
    -------
    Line
        ``frequency``, ``peak``, ``floor`` and ``prominence = peak / floor``.

    Notes
    -----
    .. math:: \mathrm{prominence} = \frac{\max\{A(f) : |f - f_0| \le \epsilon f_0\}}
              {\operatorname{median}\{A(f) : 0.5 f_0 \le f \le 1.5 f_0,\ |f - f_0| > \epsilon f_0\}}

    with :math:`\epsilon` = `rel_tol` (the peak window is at least half a bin, as in
    :func:`~datagen.diagnostics.bearing.band_amplitude`).
    The ratio does not depend on the signal's level, so a simulated and a measured line compare;
    the floor window stops short of the second harmonic. Noise alone gives 1 to 3.

    Examples
    --------
    >>> import numpy as np
    >>> f = np.arange(0.0, 400.0, 0.5)
    >>> a = np.ones_like(f); a[f == 100.0] = 30.0
    >>> line_prominence(f, a, 100.0).prominence
    30.0
    """
    freqs, spectrum = np.asarray(freqs, dtype=float), np.asarray(spectrum, dtype=float)
    if not 0 < FLOOR_SPAN[1] * f0 <= freqs[-1]:
        raise ValueError(f"f0 = {f0:g} Hz: need 0 < 1.5 f0 <= {freqs[-1]:g} Hz (the top of the spectrum)")
    half = max(rel_tol * f0, 0.5 * (freqs[1] - freqs[0]))
    near = np.abs(freqs - f0) <= half
    k = np.flatnonzero(near)[np.argmax(spectrum[near])]
    around = (freqs >= FLOOR_SPAN[0] * f0) & (freqs <= FLOOR_SPAN[1] * f0) & ~near
    if not around.any():
        raise ValueError(f"no bin in the floor window of {f0:g} Hz")
    floor = float(np.median(spectrum[around]))
    if not floor > 0:
        raise ValueError(f"the floor around {f0:g} Hz is zero: the prominence is undefined")
    return Line(float(freqs[k]), float(spectrum[k]), floor, float(spectrum[k]) / floor)


def shaft_modulation(x, fs, shaft_hz, band=None, rel_tol=LINE_TOLERANCE):
    r"""Depth of the squared envelope's modulation at the shaft rate.

    Parameters
    ----------
    x : array_like
        Signal, 1-D, at least two shaft periods long.
    fs : float
        Sampling rate, Hz.
    shaft_hz : float
        Shaft rate, Hz, > 0 and below the top of the envelope spectrum.
    band : (float, float) or None, optional
        Demodulation band, Hz (default :func:`envelope_band`).
    rel_tol : float, optional
        Relative half-width of the window searched for the line (default 0.02).

    Returns
    -------
    float
        :math:`A(f_r) / \overline{e^2}`: the largest squared-envelope spectrum amplitude within
        :math:`\pm\epsilon f_r` of the shaft rate over the mean squared envelope.

    Notes
    -----
    For :math:`(1 + m\cos 2\pi f_r t)\cos 2\pi f_c t` the squared envelope is
    :math:`1 + m^2/2 + 2m\cos 2\pi f_r t + \dots`, so the depth is :math:`2m / (1 + m^2/2)`: 0 for
    a steady signal, 1.33 for full modulation (:math:`m = 1`). Strikes of an inner-race defect
    stand out once a revolution, as the defect passes the load zone; how many of the strikes of a
    revolution it holds depends on the zone's width, so the depth tells a narrow zone (one strike a
    revolution, deep) from a wide one. Outer-race strikes and healthy vibration are steady.
    The line's window is at least half a bin wide.

    Examples
    --------
    >>> import numpy as np
    >>> fs = 20_000.0
    >>> t = np.arange(40_000) / fs
    >>> x = (1 + 0.5 * np.cos(2 * np.pi * 25.0 * t)) * np.sin(2 * np.pi * 4000.0 * t)
    >>> round(shaft_modulation(x, fs, 25.0), 3)  # 2 * 0.5 / (1 + 0.5**2 / 2)
    0.889
    """
    env = envelope(np.asarray(x, dtype=float), fs, envelope_band(fs) if band is None else band)
    return _modulation(env, *_amplitude_spectrum(env, fs), shaft_hz, rel_tol)


def _modulation(env, freqs, ses, shaft_hz, rel_tol=LINE_TOLERANCE):
    """:func:`shaft_modulation` of the squared envelope ``env`` and its spectrum ``(freqs, ses)``."""
    if not 0 < shaft_hz * (1 + rel_tol) < freqs[-1] or shaft_hz < 2 * freqs[1]:
        raise ValueError(f"shaft_hz = {shaft_hz:g} Hz: need a positive rate with two periods in the "
                         f"{1 / freqs[1]:g} s record, below fs/2")
    mean = float(np.mean(env))
    if not mean > 0:
        raise ValueError("the envelope is zero in the demodulation band: the modulation depth is undefined")
    return band_amplitude(freqs, ses, shaft_hz, rel_tol) / mean


def machine_geometry(machine, sensor=None):
    """The bearing under a sensor of a machine, else its first bearing (None without bearings).

    Parameters
    ----------
    machine : datagen.machines.schema.Machine
        E.g. ``machine_from_dict(json.loads(row["params"])["machine"])`` for a simulated recording.
    sensor : str or None, optional
        Sensor name; default the machine's first sensor. Its bearing is the one named by the prefix
        of its node (``output_de.resonator`` -> ``output_de``).

    Returns
    -------
    BearingGeometry or None
        With ``shaft_ratio`` the speed of the bearing's shaft over the motor shaft's (``speed_hz``).

    Examples
    --------
    >>> from datagen.machines.load import load_machine
    >>> machine_geometry(load_machine("bearing_rig")).n_balls
    9
    """
    from ..sim.lpm import line_ratios

    sensor = sensor if sensor is not None else next(iter(machine.sensors), None)
    node = machine.sensors[sensor].node.split(".")[0] if sensor in machine.sensors else ""
    bearing = machine.bearings.get(node) or next(iter(machine.bearings.values()), None)
    if bearing is None:
        return None
    return BearingGeometry(bearing.n_balls, bearing.ball_diameter, bearing.pitch_diameter,
                           float(np.degrees(bearing.contact_angle)), line_ratios(machine)[bearing.shaft])


def fault_lines(geometry, speed_hz):
    r"""BPFO, BPFI and 2 BSF of a bearing at a shaft speed.

    Parameters
    ----------
    geometry : BearingGeometry
        The bearing and the ratio of its shaft speed to `speed_hz`.
    speed_hz : float
        Speed of the recording (the ``speed_hz`` column), Hz.

    Returns
    -------
    dict[str, float]
        ``{"bpfo": ..., "bpfi": ..., "two_bsf": ...}``, Hz.

    Notes
    -----
    :func:`~datagen.diagnostics.bearing.bearing_frequencies` at
    :math:`f_r` = `speed_hz` :math:`\times` ``shaft_ratio``.

    Examples
    --------
    >>> lines = fault_lines(BearingGeometry(9, 7.94, 39.04), 29.95)
    >>> round(lines["bpfo"], 1), round(lines["bpfi"], 1)
    (107.4, 162.2)
    """
    g = geometry
    bf = bearing_frequencies(g.n_balls, g.ball_d, g.pitch_d, g.contact_angle_deg, speed_hz * g.shaft_ratio)
    return {name: getattr(bf, name) for name in LINES}


def recording_statistics(x, fs, lines=None, shaft_hz=None):
    r"""Realism statistics of one recording.

    Parameters
    ----------
    x : array_like
        Acceleration, 1-D, at least 16 samples.
    fs : float
        Sampling rate, Hz (above 4.44 kHz when `lines` are given, see :func:`envelope_band`).
    lines : dict[str, float] or None, optional
        Characteristic frequencies by name, Hz (e.g. :func:`fault_lines`); None: no line
        statistics.
    shaft_hz : float or None, optional
        Rate of the bearing's shaft, Hz; None: no ``modulation_shaft``.

    Returns
    -------
    dict[str, float]
        ``rms``, ``crest_factor``, ``kurtosis``, ``band_<lo>-<hi>kHz`` per band of
        :data:`BANDS_HZ` (:func:`band_shares`), ``flatness`` (:func:`spectral_flatness`),
        ``kurtosis_high`` (of `x` band-passed to :func:`envelope_band`, when ``fs`` allows it) and
        ``prominence_<name>`` per line (:func:`line_prominence` on the squared-envelope spectrum
        in :func:`envelope_band`) and ``modulation_shaft`` (:func:`shaft_modulation`).

    Notes
    -----
    RMS (mean not removed), crest factor (peak / RMS) and Pearson kurtosis (Gaussian 3) are those
    of :mod:`datagen.diagnostics.stats`.

    Examples
    --------
    >>> import numpy as np
    >>> t = np.arange(48000) / 48000.0
    >>> s = recording_statistics(np.sin(2 * np.pi * 50.0 * t), 48000.0)
    >>> round(s["crest_factor"], 3), round(s["kurtosis"], 3), round(s["band_0-1kHz"], 3)
    (1.414, 1.5, 1.0)
    """
    x = np.asarray(x, dtype=float)
    out = {"rms": float(rms(x)), "crest_factor": float(crest_factor(x)), "kurtosis": float(kurtosis(x))}
    shares = band_shares(x, fs).tolist()
    out |= {f"band_{lo / 1e3:g}-{hi / 1e3:g}kHz": share for (lo, hi), share in zip(BANDS_HZ, shares)}
    out["flatness"] = spectral_flatness(x, fs)
    if fs > ENVELOPE_LOW_HZ / ENVELOPE_HIGH_FRACTION and len(x) > 64:  # room for the band-pass's edges
        out["kurtosis_high"] = float(kurtosis(bandpass(x, fs, envelope_band(fs))))
    if lines or shaft_hz:  # one squared envelope for the lines and the modulation
        env = envelope(x, fs, envelope_band(fs))
        freqs, ses = _amplitude_spectrum(env, fs)
        out |= {f"prominence_{name}": line_prominence(freqs, ses, f0).prominence for name, f0 in (lines or {}).items()}
        if shaft_hz:
            out["modulation_shaft"] = _modulation(env, freqs, ses, shaft_hz)
    return out


def class_keys(label_name, fault_type):
    """Fault types a class stands for: its name and its ``fault_type`` read through the common short names
    (``normal``, ``inner_race``, ``outer_race``, ``ball``), kept if they are fault types of the simulator.

    Examples
    --------
    >>> sorted(class_keys("outer_race", "unknown"))
    ['bearing_outer_race']
    """
    names = (str(label_name).lower(), str(fault_type).lower())
    return {ALIASES.get(n, n) for n in names} & set(FAULT_TYPES)


def class_pairs(simulated, measured):
    """Classes of two datasets that correspond: the same ``label_name`` or a fault type in common
    (:func:`class_keys`).

    Parameters
    ----------
    simulated, measured : dict[str, str]
        ``label_name -> fault_type`` of each dataset, in the order of the output.

    Returns
    -------
    list of (str, str)
        ``(simulated class, measured class)`` pairs.

    Examples
    --------
    >>> class_pairs({"healthy": "healthy", "or_2mm": "bearing_outer_race"},
    ...             {"normal": "unknown", "outer_race": "unknown"})
    [('healthy', 'normal'), ('or_2mm', 'outer_race')]
    """
    return [(s, m) for s, s_type in simulated.items() for m, m_type in measured.items()
            if s == m or class_keys(s, s_type) & class_keys(m, m_type)]


def class_summary(stats, healthy=None):
    r"""Min, median and max of each statistic per class.

    Parameters
    ----------
    stats : pandas.DataFrame
        One row per recording: a ``label_name`` column and numeric statistic columns (e.g. the
        dicts of :func:`recording_statistics`), with ``rms`` if `healthy` is given.
    healthy : str or None, optional
        The healthy class (a ``label_name`` of `stats`); None: no RMS ratio.

    Returns
    -------
    pandas.DataFrame
        Index ``(label_name, statistic)`` in the order of first appearance, columns ``min``,
        ``median``, ``max`` (NaN recordings ignored). With `healthy`, the statistic
        ``rms_re_healthy`` is each recording's RMS over the healthy class's median RMS, so its
        median is the ratio of the medians.

    Notes
    -----
    Absolute levels depend on the sensor's calibration and mounting, the shape statistics and
    the RMS ratio do not: they are what a simulated and a measured class can be compared on.

    Examples
    --------
    >>> import pandas as pd
    >>> t = pd.DataFrame({"label_name": ["h", "h", "f"], "rms": [1.0, 3.0, 4.0]})
    >>> float(class_summary(t, healthy="h").loc[("f", "rms_re_healthy"), "median"])
    2.0
    """
    if "label_name" not in stats:
        raise ValueError("stats needs a label_name column")
    stats = stats.copy()
    if healthy is not None:
        if not (stats["label_name"] == healthy).any():
            raise ValueError(f"no recording of the healthy class {healthy!r}")
        stats[RMS_RATIO] = stats["rms"] / stats.loc[stats["label_name"] == healthy, "rms"].median()
    long = stats.melt(id_vars="label_name", var_name="statistic").astype({"value": float})
    out = long.groupby(["label_name", "statistic"])["value"].agg(["min", "median", "max"])
    order = pd.MultiIndex.from_product([stats["label_name"].unique(), stats.columns.drop("label_name")],
                                       names=["label_name", "statistic"])
    return out.reindex(order)


def compare(simulated, measured, pairs):
    """Simulated and measured ranges side by side, and whether the simulated median is inside the measured range.

    Parameters
    ----------
    simulated, measured : pandas.DataFrame
        Summaries of :func:`class_summary`.
    pairs : list of (str, str)
        ``(simulated class, measured class)`` to compare (:func:`class_pairs`), at least one.

    Returns
    -------
    pandas.DataFrame
        One row per pair and statistic of both summaries: ``simulated``, ``measured``,
        ``statistic``, ``sim_min``, ``sim_median``, ``sim_max``, ``meas_min``, ``meas_median``,
        ``meas_max`` and ``inside`` (bool: ``meas_min <= sim_median <= meas_max``; False when
        either is NaN).

    Examples
    --------
    >>> import pandas as pd
    >>> sim = pd.DataFrame({"min": [1.0], "median": [2.0], "max": [3.0]},
    ...                    index=pd.MultiIndex.from_tuples([("h", "rms")], names=["label_name", "statistic"]))
    >>> meas = sim * 10
    >>> bool(compare(sim, meas, [("h", "h")])["inside"].iloc[0])
    False
    """
    if not pairs:
        raise ValueError("no class in common")
    rows = []
    for s, m in pairs:
        a, b = simulated.loc[s], measured.loc[m]
        for stat in [k for k in a.index if k in b.index]:
            rows.append({"simulated": s, "measured": m, "statistic": stat,
                         **{f"sim_{k}": a.loc[stat, k] for k in ("min", "median", "max")},
                         **{f"meas_{k}": b.loc[stat, k] for k in ("min", "median", "max")},
                         "inside": bool(b.loc[stat, "min"] <= a.loc[stat, "median"] <= b.loc[stat, "max"])})
    return pd.DataFrame(rows)
