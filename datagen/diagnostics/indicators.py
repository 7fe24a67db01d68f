r"""Per-recording condition indicators, for the indicator columns of a dataset and for its report.

:func:`recording_indicators` turns one recording (primary accelerometer and once-per-revolution
tacho) into a flat ``dict[str, float]``:

======================  ==================================================================================
``rms``                 RMS of the raw signal (unit of the signal)
``kurtosis``            Pearson kurtosis of the raw signal (Gaussian 3)
``crest_factor``        peak / RMS of the raw signal
``tsa_rms``             RMS of the time-synchronous average (TSA) of the tacho shaft
``tsa_kurtosis``        kurtosis of the TSA
``tsa_crest_factor``    crest factor of the TSA
``fm0``                 FM0 of the TSA (:func:`~datagen.diagnostics.gear.fm0`)
``fm4``, ``m6a``,       normalised 4th, 6th, 8th moments of the difference signal
``m8a``
``er``                  energy ratio RMS(difference) / RMS(regular)
``na4``, ``nb4``        NA4 and NB4 of the record alone (a run of one record: kurtosis of the residual and
                        of the mesh-band envelope)
``residual_var``,       variances of the residual and of the mesh-band envelope: with ``na4`` and ``nb4``
``envelope_var``        they give NA4 and NB4 over a run (:func:`run_indicators`)
``ses_bpfo``,           squared-envelope spectrum amplitude at BPFO, BPFI and 2 BSF of the bearing under
``ses_bpfi``,           the sensor (largest line within 2 % of each frequency), in the band picked by the
``ses_two_bsf``         fast kurtogram; unit of the signal squared
``sk_max``              maximum of the fast kurtogram (spectral kurtosis, -2 convention)
``sk_fc_hz``,           centre frequency and bandwidth of that band (Hz)
``sk_bandwidth_hz``
======================  ==================================================================================

Gear indicators use the MATLAB decomposition defaults (2 harmonics, 1 sideband) on the gear of
the tacho shaft; NB4's band keeps the mesh order :math:`\pm\lfloor (Z-1)/2 \rfloor` orders (the whole
modulation up to half-way to the neighbouring harmonics). Gear keys are present only when the tacho
shaft carries a gear, bearing keys only when a bearing is under the sensor.
"""
from __future__ import annotations

from typing import NamedTuple

import numpy as np

from .bearing import band_amplitude, bearing_frequencies, envelope_spectrum
from .gear import NA4, NB4, RunKurtosis, er, fm0, fm4, m6a, m8a, tacho_edges, tsa
from .kurtogram import fast_kurtogram
from .stats import crest_factor, kurtosis, rms

__all__ = ["MachineInfo", "recording_indicators", "indicator_names", "run_indicators", "demodulation_band",
           "RUN_INDICATORS"]

RAW = ("rms", "kurtosis", "crest_factor")
GEAR = ("tsa_rms", "tsa_kurtosis", "tsa_crest_factor", "fm0", "fm4", "m6a", "m8a", "er", "na4", "nb4",
        "residual_var", "envelope_var")
BEARING = ("ses_bpfo", "ses_bpfi", "ses_two_bsf", "sk_max", "sk_fc_hz", "sk_bandwidth_hz")
RUN_INDICATORS = ("na4_run", "nb4_run")
KURTOGRAM_LEVELS = 6
FAULT_TOLERANCE = 0.02  # relative half-width of the search band at each bearing frequency (slip)


class MachineInfo(NamedTuple):
    """What the indicators need to know about the machine, in the units of :func:`bearing_frequencies`."""

    n_teeth: int | None
    """Teeth of the gear on the tacho shaft (None: no gear indicators)."""
    n_balls: int | None = None
    """Rolling elements per row of the bearing under the sensor (None: no bearing indicators)."""
    ball_d: float = 0.0
    """Ball diameter (any length unit, the same as ``pitch_d``)."""
    pitch_d: float = 0.0
    """Pitch diameter."""
    contact_angle_deg: float = 0.0
    """Contact angle, degrees."""
    bearing_ratio: float = 1.0
    """Speed of the bearing's shaft over the speed of the tacho shaft."""

    @classmethod
    def from_machine(cls, machine, sensor=None):
        """From a :class:`datagen.machines.schema.Machine`: the first gear on its tacho shaft and the
        bearing whose node carries `sensor` (default the machine's first sensor)."""
        from ..sim.lpm import line_ratios

        gear = next((g for g in machine.gears.values() if g.shaft == machine.tacho_shaft), None)
        sensor = sensor if sensor is not None else next(iter(machine.sensors), None)
        node = machine.sensors[sensor].node.split(".")[0] if sensor is not None else ""
        bearing = machine.bearings.get(node)
        if bearing is None:
            return cls(gear.n_teeth if gear else None)
        ratios = line_ratios(machine)
        return cls(gear.n_teeth if gear else None, bearing.n_balls, bearing.ball_diameter, bearing.pitch_diameter,
                   float(np.degrees(bearing.contact_angle)), ratios[bearing.shaft] / ratios[machine.tacho_shaft])


def indicator_names(info: MachineInfo) -> tuple[str, ...]:
    """The keys :func:`recording_indicators` returns for a machine, in order.

    Examples
    --------
    >>> indicator_names(MachineInfo(n_teeth=32))[:6]
    ('rms', 'kurtosis', 'crest_factor', 'tsa_rms', 'tsa_kurtosis', 'tsa_crest_factor')
    """
    return RAW + (GEAR if info.n_teeth else ()) + (BEARING if info.n_balls else ())


def recording_indicators(accel, fs, tacho, machine_info: MachineInfo) -> dict[str, float]:
    r"""Gear and bearing condition indicators of one recording.

    Parameters
    ----------
    accel : array_like
        Acceleration of the primary sensor, 1-D.
    fs : float
        Sampling rate, Hz.
    tacho : array_like
        Once-per-revolution pulse train of the tacho shaft, same length as `accel`.
    machine_info : MachineInfo
        Gear and bearing geometry (:meth:`MachineInfo.from_machine`).

    Returns
    -------
    dict[str, float]
        ``indicator_names(machine_info)`` -> value; see the module documentation for each key.

    Notes
    -----
    Gear indicators are computed on the TSA of every complete revolution of the tacho shaft
    (:func:`~datagen.diagnostics.gear.tsa`, default points per revolution). The bearing
    frequencies use the mean tacho speed times ``bearing_ratio``. The demodulation band of the
    squared-envelope spectrum is the band of maximum spectral kurtosis found by the fast kurtogram
    (6 levels, fewer for short records), clipped inside :math:`(0, f_s/2)`.

    Examples
    --------
    >>> fs = 20_000.0
    >>> t = np.arange(20_000) / fs
    >>> tacho = (t * 10 % 1 < 0.01).astype(float)  # a 10 Hz shaft
    >>> mesh = np.cos(2 * np.pi * 320 * t) + 0.01 * np.random.default_rng(0).normal(size=t.size)  # its 32 teeth
    >>> values = recording_indicators(mesh, fs, tacho, MachineInfo(n_teeth=32))
    >>> round(values["fm0"], 2), round(values["fm4"], 1)  # a mesh tone; Gaussian noise once it is removed
    (2.01, 3.0)
    """
    x = np.asarray(accel, dtype=float)
    info = machine_info
    out = {"rms": float(rms(x)), "kurtosis": float(kurtosis(x)), "crest_factor": float(crest_factor(x))}
    if info.n_teeth:
        out |= _gear_indicators(tsa(x, fs, tacho).signal, info.n_teeth)
    if info.n_balls:
        edges = tacho_edges(tacho, fs)
        if edges.size < 2:
            raise ValueError("the tacho holds fewer than two edges: the shaft speed is unknown")
        shaft_hz = (edges.size - 1) / (edges[-1] - edges[0]) * info.bearing_ratio
        out |= _bearing_indicators(x, fs, shaft_hz, info)
    return out


def _gear_indicators(avg, z):
    na4_m2, na4_m4 = NA4(z).moments(avg)
    nb4_m2, nb4_m4 = NB4(z, (z - 1) // 2).moments(avg)
    return {"tsa_rms": float(rms(avg)), "tsa_kurtosis": float(kurtosis(avg)), "tsa_crest_factor": float(crest_factor(avg)),
            "fm0": fm0(avg, z), "fm4": fm4(avg, z), "m6a": m6a(avg, z), "m8a": m8a(avg, z), "er": er(avg, z),
            "na4": na4_m4 / na4_m2**2, "nb4": nb4_m4 / nb4_m2**2, "residual_var": na4_m2, "envelope_var": nb4_m2}


def demodulation_band(fc, bandwidth, fs):
    """The band-pass ``(f_lo, f_hi)`` (Hz) of a kurtogram band of centre `fc` and width `bandwidth`,
    kept 0.1 % of `fs` inside ``(0, fs/2)`` so that it is a valid band-pass.

    Examples
    --------
    >>> demodulation_band(3000.0, 1000.0, fs=12000.0)
    (2500.0, 3500.0)
    >>> demodulation_band(500.0, 2000.0, fs=12000.0)  # clipped at 0.1 % of fs above 0 Hz
    (12.0, 1500.0)
    """
    edge = 1e-3 * fs
    return max(fc - bandwidth / 2, edge), min(fc + bandwidth / 2, fs / 2 - edge)


def _bearing_indicators(x, fs, shaft_hz, info):
    nlevel = int(min(KURTOGRAM_LEVELS, np.floor(np.log2(x.size) - 7)))
    kg = fast_kurtogram(x, fs, nlevel=nlevel)
    freqs, ses = envelope_spectrum(x, fs, demodulation_band(kg.fc, kg.bandwidth, fs))
    bf = bearing_frequencies(info.n_balls, info.ball_d, info.pitch_d, info.contact_angle_deg, shaft_hz)
    return {"ses_bpfo": band_amplitude(freqs, ses, bf.bpfo, FAULT_TOLERANCE),
            "ses_bpfi": band_amplitude(freqs, ses, bf.bpfi, FAULT_TOLERANCE),
            "ses_two_bsf": band_amplitude(freqs, ses, bf.two_bsf, FAULT_TOLERANCE),
            "sk_max": float(np.max(kg.kurtosis)), "sk_fc_hz": kg.fc, "sk_bandwidth_hz": kg.bandwidth}


def run_indicators(table, baseline=None):
    r"""NA4 and NB4 over the degradation runs of a table of indicator rows.

    Parameters
    ----------
    table : pandas.DataFrame
        Rows with the columns ``run_id``, ``step``, ``na4``, ``nb4``, ``residual_var`` and
        ``envelope_var`` (as a dataset built with ``indicators: true`` stores them). Rows whose
        ``run_id`` is ``"none"`` belong to no run.
    baseline : int or None, optional
        As for :class:`~datagen.diagnostics.gear.NA4`: None averages every record of the run so
        far, an integer freezes the denominator after that many records.

    Returns
    -------
    pandas.DataFrame
        A copy of `table` with ``na4_run`` and ``nb4_run``: the indicators of each record given
        the records of its run up to it, in ``step`` order (NaN outside runs).

    Notes
    -----
    A record's moments are :math:`m_2` (``residual_var``) and :math:`m_4 = \mathrm{NA4}_1\,m_2^2`,
    so the accumulators of :class:`~datagen.diagnostics.gear.RunKurtosis` (shared by
    :class:`~datagen.diagnostics.gear.NA4` and :class:`~datagen.diagnostics.gear.NB4`) runs on the
    stored columns exactly as on the TSAs.

    Examples
    --------
    >>> import pandas as pd
    >>> table = pd.DataFrame({"run_id": ["run-0000"] * 3, "step": [0, 1, 2], "na4": [3.0, 3.0, 9.0],
    ...                       "nb4": [3.0, 3.0, 3.0], "residual_var": [1.0, 1.0, 2.0], "envelope_var": [1.0] * 3})
    >>> run_indicators(table)["na4_run"].tolist()
    [3.0, 3.0, 20.25]
    """
    out = table.copy()
    for name in RUN_INDICATORS:
        out[name] = np.nan
    runs = out[out["run_id"] != "none"].sort_values(["run_id", "step"])
    for _, run in runs.groupby("run_id", sort=False):
        for col, single, var in (("na4_run", "na4", "residual_var"), ("nb4_run", "nb4", "envelope_var")):
            acc = RunKurtosis(baseline)
            out.loc[run.index, col] = [acc.update_moments(m2, k * m2 * m2) for k, m2 in zip(run[single], run[var])]
    return out
