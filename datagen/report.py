"""``datagen report DIR``: what a user looks at before training on a dataset.

:func:`write_report` reads up to ``max_per_class`` recordings of each class (the first in sample
order; whole degradation runs for a progression) and writes into ``out_dir``:

* ``psd.png``: Welch PSD (dB) of each fault class against the healthy class, as the PSD comparisons
  of Deshpande et al. (Figures 9-10 of the first seed paper);
* ``envelope.png``: mean squared-envelope spectrum of each class, demodulated in the band the fast
  kurtogram picks per recording, with markers at the shaft, FTF, BPFO, BPFI, 2 BSF and mesh
  frequencies;
* ``gear_indicators.png``: FM4, NA4, FM0, M6A and M8A against the step of each degradation run
  (NA4 computed in chronological order per run), or against the class, as Figures 5-9 of the second
  seed paper (Campbell et al.);
* ``bearing_indicators.png``: the squared-envelope amplitudes at BPFO, BPFI and 2 BSF and the
  kurtogram maximum per class;
* ``index.md``: the figures and tables of the numbers behind them (band PSD rises in dB, medians of
  the indicators per class or step, and the realism statistics of each class, as ``datagen realism``
  compares them with measured data: :mod:`datagen.diagnostics.realism`).

Indicators come from the dataset's columns when it was built with ``indicators: true``, else they
are computed from the stored signals (:func:`datagen.diagnostics.indicators.recording_indicators`).
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pyarrow.compute as pc
from matplotlib.figure import Figure
from scipy.signal import welch

from .dataset.storage import open_dataset
from .diagnostics import envelope_spectrum
from .diagnostics.indicators import (
    MachineInfo,
    demodulation_band,
    indicator_names,
    recording_indicators,
    run_indicators,
)
from .diagnostics.realism import class_keys, class_summary, fault_lines, machine_geometry, recording_statistics
from .machines.load import machine_from_dict
from .plot import marker_frequencies
from .progress import progress as bar_of

PSD_BANDS_HZ = ((0.0, 2e3), (2e3, 10e3), (10e3, np.inf))  # low, mid, high frequency regions of the tables
PSD_SEGMENT = 4096  # Welch segment length (samples)
GEAR_PLOTS = ("fm4", "na4", "fm0", "m6a", "m8a")
BEARING_PLOTS = ("ses_bpfo", "ses_bpfi", "ses_two_bsf", "sk_max")
TITLES = {"fm4": "FM4", "na4": "NA4", "fm0": "FM0", "m6a": "M6A", "m8a": "M8A", "ses_bpfo": "SES at BPFO",
          "ses_bpfi": "SES at BPFI", "ses_two_bsf": "SES at 2·BSF", "sk_max": "kurtogram maximum"}
DPI = 90
_SCALARS = ["sample_id", "index", "label", "label_name", "fault_type", "speed_hz", "run_id", "step", "fs_hz"]
_ALL_INDICATORS = set(indicator_names(MachineInfo(n_teeth=1, n_balls=1)))


def write_report(dataset, out_dir=None, max_per_class: int = 20, progress: bool = True) -> Path:
    """Write the figures and ``index.md`` of a dataset; returns the path of ``index.md``.

    ``dataset`` is a dataset folder or URL (see :func:`datagen.open_dataset`); ``out_dir`` defaults
    to ``<dataset>/report`` for a local folder (a URL needs an explicit ``out_dir``); ``progress``: a
    bar per pass over the recordings read."""
    if out_dir is None:
        if "://" in str(dataset):
            raise ValueError(f"{dataset}: give an output folder for the report of a remote dataset")
        out_dir = Path(dataset) / "report"
    ds = open_dataset(dataset)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    frame, signals, machine_params = _read(ds, max_per_class)
    sensor = ds.sensors[0]
    info = MachineInfo.from_machine(machine_from_dict(machine_params), sensor) if machine_params else MachineInfo(None)
    frame = _with_indicators(frame, signals, info, progress)
    runs = bool((frame["run_id"] != "none").any())
    reference = _reference_class(frame)
    name = ds.info.get("name", Path(str(dataset)).name)
    lines = [f"# Report: {name}", "", ds.info.get("manifest", {}).get("description", ""), "",
             f"{len(frame)} recordings read ({frame['label_name'].nunique()} classes, at most {max_per_class} "
             f"per class) of {ds.num_rows()}; sensor `{sensor}`, {frame['fs_hz'].iloc[0]:g} Hz, "
             f"{len(signals[frame['sample_id'].iloc[0]][0]) / frame['fs_hz'].iloc[0]:g} s each.", ""]
    lines += _psd_section(frame, signals, reference, out)
    geometry = machine_geometry(machine_from_dict(machine_params), sensor) if machine_params else None
    lines += _statistics_section(frame, signals, geometry, progress)
    if info.n_balls:
        lines += _envelope_section(frame, signals, machine_params, sensor, out)
    if info.n_teeth:
        lines += _indicator_section(run_indicators(frame) if runs else frame, GEAR_PLOTS, runs,
                                    "gear_indicators.png", "Gear indicators", out)
    if info.n_balls:
        lines += _indicator_section(frame, BEARING_PLOTS, False, "bearing_indicators.png", "Bearing indicators", out)
    index = out / "index.md"
    index.write_text("\n".join(lines) + "\n")
    return index


def _read(ds, max_per_class):
    """Scalar columns of the chosen rows, their (accel, tacho) by sample id, and one row's machine (None
    for recordings that were not simulated)."""
    names = ds.schema.names
    stored = [c for c in names if c not in _SCALARS and c in _ALL_INDICATORS]
    frame = ds.to_table(columns=_SCALARS + stored).to_pandas().sort_values("index")
    frame = frame.groupby("label", sort=True).head(max_per_class).sort_values("index").reset_index(drop=True)
    table = ds.to_table(columns=["sample_id", "accel", "tacho"],
                        filter=pc.field("sample_id").isin(frame["sample_id"].tolist()))
    signals = {sid: (np.asarray(a, dtype=np.float32), np.asarray(t, dtype=np.float32)) for sid, a, t in
               zip(table["sample_id"].to_pylist(), table["accel"].to_numpy(zero_copy_only=False),
                   table["tacho"].to_numpy(zero_copy_only=False))}
    params = json.loads(ds.row(frame["sample_id"].iloc[0])["params"])
    return frame, signals, params.get("machine")


def _with_indicators(frame, signals, info, progress: bool):
    """The frame with every indicator of ``info``: stored columns, or computed from the signals."""
    names = indicator_names(info)
    if all(n in frame for n in names):
        return frame
    with bar_of(zip(frame["sample_id"], frame["fs_hz"]), total=len(frame), desc="indicators", enabled=progress) as bar:
        rows = [recording_indicators(signals[sid][0], fs, signals[sid][1], info) for sid, fs in bar]
    return frame.drop(columns=[n for n in names if n in frame]).join(pd.DataFrame(rows, index=frame.index))


def _reference_class(frame):
    healthy = frame.loc[frame["fault_type"] == "healthy", "label"]
    return int(healthy.iloc[0]) if len(healthy) else int(frame["label"].min())


def _classes(frame):
    return frame.drop_duplicates("label").sort_values("label")[["label", "label_name"]].itertuples(index=False)


def _psd_section(frame, signals, reference, out):
    fs = float(frame["fs_hz"].iloc[0])
    segment = min(PSD_SEGMENT, *(len(a) for a, _ in signals.values()))
    psd = {}
    for label, _ in _classes(frame):
        ids = frame.loc[frame["label"] == label, "sample_id"]
        f = np.fft.rfftfreq(segment, 1.0 / fs)
        psd[label] = np.mean([welch(signals[s][0], fs, nperseg=segment)[1] for s in ids], axis=0)
    names = dict(_classes(frame))
    others = [c for c in psd if c != reference]
    ncol = 2 if len(others) > 3 else 1
    nrow = max(1, -(-len(others) // ncol))
    fig = Figure(figsize=(10, 2.4 * nrow + 0.6), layout="constrained")
    axes = np.atleast_1d(fig.subplots(nrow, ncol, squeeze=False).ravel())
    db = {c: 10 * np.log10(np.maximum(p, 1e-30)) for c, p in psd.items()}
    for ax, c in zip(axes, others):
        ax.plot(f / 1e3, db[c], lw=0.6, color="tab:red", label=names[c])
        ax.plot(f / 1e3, db[reference], lw=0.5, color="black", alpha=0.7, label=names[reference])
        ax.set(xlim=(0, fs / 2e3), ylabel="PSD (dB re 1 (m/s²)²/Hz)", title=f"{names[c]} vs {names[reference]}")
        ax.legend(loc="upper right", fontsize=8)
    for ax in axes[len(others):]:
        ax.set_visible(False)
    for ax in axes[-ncol:]:
        ax.set_xlabel("frequency (kHz)")
    fig.savefig(out / "psd.png", dpi=DPI)
    heads = [f"{lo / 1e3:g}-{hi / 1e3:g} kHz" if np.isfinite(hi) else f"> {lo / 1e3:g} kHz" for lo, hi in PSD_BANDS_HZ]
    lines = ["## Power spectral density", "", "![PSD of each class against the reference](psd.png)", "",
             f"Rise of each class over `{names[reference]}` in dB (Welch, {segment}-sample Hann segments, mean "
             "over the recordings read), as the ratio of the band powers and as the median over the band of the "
             "difference of the dB curves (the median follows the level between the strong lines):", "",
             "| class | " + " | ".join(f"{h} power | {h} median" for h in heads) + " |",
             "|---|" + "---:|" * 2 * len(heads)]
    for c in others:
        cells = []
        for lo, hi in PSD_BANDS_HZ:
            band = (f >= lo) & (f < hi)
            cells += [10 * np.log10(psd[c][band].mean() / psd[reference][band].mean()),
                      np.median(db[c][band] - db[reference][band])]
        lines.append(f"| {names[c]} | " + " | ".join(f"{r:+.1f}" for r in cells) + " |")
    return lines + [""]


def _statistics(frame, signals, geometry, progress: bool = False):
    """Realism statistics of each recording of ``frame`` (a row per recording, with ``label_name``), the
    envelope lines and the shaft-rate modulation at each row's ``speed_hz`` when the bearing ``geometry`` is known."""
    with bar_of(frame.itertuples(), total=len(frame), desc="statistics", enabled=progress) as bar:
        rows = [recording_statistics(signals[r.sample_id][0], r.fs_hz,
                                     *((fault_lines(geometry, r.speed_hz), r.speed_hz * geometry.shaft_ratio)
                                       if geometry else ())) for r in bar]
    return pd.DataFrame(rows, index=frame.index).assign(label_name=frame["label_name"])


def healthy_class(frame):
    """The ``label_name`` of the first class of ``frame`` that is healthy (:func:`class_keys`), or None."""
    return next((n for n, t in zip(frame["label_name"], frame["fault_type"]) if "healthy" in class_keys(n, t)), None)


def _statistics_section(frame, signals, geometry, progress: bool):
    summary = class_summary(_statistics(frame, signals, geometry, progress), healthy_class(frame))
    lines = ["## Signal statistics", "",
             "Min / median / max over the recordings read of each class (`datagen realism` compares them with "
             "measured recordings): band shares of the Welch power below min(20 kHz, fs/2), spectral flatness, "
             "squared-envelope line prominence (peak within 2 % over the median of 0.5-1.5 times the frequency, "
             "2 kHz to min(20 kHz, 0.45 fs) band), the squared envelope's modulation depth at the shaft rate (line "
             "over mean), RMS over the healthy class's median RMS.", "",
             "| class | statistic | min | median | max |", "|---|---|---:|---:|---:|"]
    for (name, stat), row in summary.iterrows():
        lines.append(f"| {name} | {stat} | {row['min']:.4g} | {row['median']:.4g} | {row['max']:.4g} |")
    return lines + [""]


def _envelope_section(frame, signals, machine_params, sensor, out):
    fs = float(frame["fs_hz"].iloc[0])
    classes = list(_classes(frame))
    fig = Figure(figsize=(10, 1.9 * len(classes) + 0.6), layout="constrained")
    axes = np.atleast_1d(fig.subplots(len(classes), 1, squeeze=False).ravel())
    for ax, (label, name) in zip(axes, classes):
        rows = frame[frame["label"] == label]
        spectra = [envelope_spectrum(signals[r.sample_id][0], fs, demodulation_band(r.sk_fc_hz, r.sk_bandwidth_hz, fs))
                   for r in rows.itertuples()]
        markers = marker_frequencies(machine_params, sensor, float(rows["speed_hz"].mean()))
        top = 1.15 * max(markers.values())
        freqs = spectra[0][0]
        keep = freqs <= top
        ax.plot(freqs[keep], np.mean([s for _, s in spectra], axis=0)[keep], lw=0.7)
        for i, (text, freq) in enumerate(sorted(markers.items(), key=lambda item: item[1])):
            ax.axvline(freq, color="tab:orange", ls="--", lw=0.7)
            ax.annotate(text, (freq, 0.97 - 0.12 * (i % 2)), xycoords=("data", "axes fraction"), va="top", fontsize=7)
        ax.set(xlim=(0, top), ylabel="(m/s²)²", title=f"{name}: mean squared-envelope spectrum")
    axes[-1].set_xlabel("frequency (Hz)")
    fig.savefig(out / "envelope.png", dpi=DPI)
    return ["## Envelope spectra", "", "![Squared-envelope spectra with the characteristic frequencies](envelope.png)",
            "", "Each recording is demodulated in the band of maximum spectral kurtosis (fast kurtogram); the "
            "table of bearing indicators below gives the line amplitudes.", ""]


def _indicator_section(frame, names, runs, filename, title, out):
    x_name = "step" if runs else "label"
    column = {n: ("na4_run" if runs and n == "na4" else n) for n in names}
    fig = Figure(figsize=(10, 1.6 * len(names) + 0.8), layout="constrained")
    axes = fig.subplots(len(names), 1, sharex=True)
    for ax, n in zip(axes, names):
        values = frame[column[n]]
        if runs:
            for _, run in frame.sort_values("step").groupby("run_id"):
                ax.plot(run["step"], run[column[n]], color="0.7", lw=0.7, marker=".")
        else:
            jitter = np.random.default_rng(0).uniform(-0.15, 0.15, len(frame))
            ax.plot(frame["label"] + jitter, values, ".", color="0.6", ms=4)
        med = frame.groupby(x_name)[column[n]].median()
        ax.plot(med.index, med.values, "o-" if runs else "D", color="tab:red", lw=1.5, ms=4, label="median")
        if values.min() > 0 and values.max() / values.min() > 30:
            ax.set_yscale("log")
        ax.set_ylabel(TITLES[n] + (" (run)" if column[n] != n else ""))
    classes = dict(_classes(frame))
    ticks = sorted(frame[x_name].unique())
    step_class = frame.drop_duplicates(x_name).set_index(x_name)["label_name"]
    axes[-1].set_xticks(ticks, [f"{t}\n{step_class[t]}" if runs else classes[t] for t in ticks])
    axes[-1].set_xlabel("step of the degradation run" if runs else "class")
    axes[0].legend(loc="upper left", fontsize=8)
    fig.savefig(out / filename, dpi=DPI)
    med = frame.groupby(x_name)[[column[n] for n in names]].median()
    heads = [TITLES[n] for n in names]
    lines = [f"## {title}", "", f"![{title}]({filename})", "",
             f"Median per {'step over the runs (NA4 over each run in chronological order)' if runs else 'class'}:",
             "", f"| {x_name} | " + " | ".join(heads) + " |", "|---|" + "---:|" * len(heads)]
    for key, row in med.iterrows():
        label = key if runs else classes[key]
        lines.append(f"| {label} | " + " | ".join(f"{v:.4g}" for v in row.values) + " |")
    return lines + [""]
