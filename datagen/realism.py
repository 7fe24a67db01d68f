"""``datagen realism SIMULATED MEASURED``: does a simulated dataset look like measured recordings?

:func:`realism` reads up to ``max_per_class`` recordings of each class of both datasets (as
``datagen report`` reads them), pairs the classes (same ``label_name``, or the same fault type
through the common short names, :func:`datagen.diagnostics.realism.class_pairs`), computes the
statistics of :mod:`datagen.diagnostics.realism` for every recording of a paired class and compares
the ranges per class. :func:`markdown` gives the table, :func:`write_realism` writes it as
``realism.md`` with ``realism.png``: per pair of classes, the median Welch PSDs (dB) and the median
squared-envelope spectra of both datasets overlaid, with markers at BPFO, BPFI and 2 BSF.

The envelope lines need a bearing: the simulated dataset's machine (``params``) gives it, the
measured dataset takes an explicit geometry, else its own machine, else the simulated one.
"""
from __future__ import annotations

from pathlib import Path
from typing import NamedTuple

import numpy as np
import pandas as pd
from matplotlib.figure import Figure

from .dataset.storage import open_dataset
from .diagnostics import envelope_spectrum
from .diagnostics.realism import (
    BearingGeometry,
    class_pairs,
    class_summary,
    compare,
    envelope_band,
    fault_lines,
    machine_geometry,
    welch_psd,
)
from .machines.load import machine_from_dict
from .report import DPI, _read, _statistics, healthy_class

MARKERS = {"bpfo": "BPFO", "bpfi": "BPFI", "two_bsf": "2·BSF"}
ENVELOPE_SPAN = 1.6  # the envelope panels reach this many times the highest line


class Side(NamedTuple):
    """One dataset of a comparison."""

    name: str
    frame: pd.DataFrame
    """Scalar columns of the recordings read, of the paired classes only."""
    signals: dict
    """``sample_id -> (accel, tacho)``."""
    geometry: BearingGeometry
    summary: pd.DataFrame
    """:func:`~datagen.diagnostics.realism.class_summary` of the recordings read."""


class Realism(NamedTuple):
    """Result of :func:`realism`."""

    simulated: Side
    measured: Side
    pairs: list
    """``(simulated class, measured class)``."""
    comparison: pd.DataFrame
    """:func:`~datagen.diagnostics.realism.compare` of the two summaries."""
    max_per_class: int


def _read_dataset(path, max_per_class):
    ds = open_dataset(path)
    frame, signals, params = _read(ds, max_per_class)
    geometry = machine_geometry(machine_from_dict(params), ds.sensors[0]) if params else None
    return ds.info.get("name", Path(str(path)).name), frame, signals, geometry


def _classes(frame):
    return dict(zip(frame["label_name"], frame["fault_type"]))


def _side(name, frame, signals, geometry, classes, progress):
    frame = frame[frame["label_name"].isin(classes)].reset_index(drop=True)
    summary = class_summary(_statistics(frame, signals, geometry, progress), healthy_class(frame))
    return Side(name, frame, signals, geometry, summary)


def realism(simulated, measured, max_per_class: int = 20, geometry: BearingGeometry | None = None,
            progress: bool = False) -> Realism:
    """Compare the statistics of the classes two datasets have in common.

    ``simulated`` and ``measured`` are dataset folders or URLs; ``geometry`` the bearing of the
    measured recordings (default: the measured dataset's machine, else the simulated one's), also
    used for the simulated recordings when their ``params`` hold no machine; ``progress``: a bar over the
    recordings' statistics on stderr. Raises ValueError for a
    path that is not a dataset, no class in common or no bearing geometry."""
    sim_name, sim_frame, sim_signals, sim_geometry = _read_dataset(simulated, max_per_class)
    meas_name, meas_frame, meas_signals, meas_geometry = _read_dataset(measured, max_per_class)
    pairs = class_pairs(_classes(sim_frame), _classes(meas_frame))
    if not pairs:
        raise ValueError(f"no class in common between {simulated} ({', '.join(_classes(sim_frame))}) and "
                         f"{measured} ({', '.join(_classes(meas_frame))})")
    sim_geometry = sim_geometry or geometry
    meas_geometry = geometry or meas_geometry or sim_geometry
    if sim_geometry is None:
        raise ValueError(f"no bearing geometry for the envelope lines: {simulated} holds no machine with a bearing; "
                         "give --balls, --ball-diameter and --pitch-diameter")
    sim = _side(sim_name, sim_frame, sim_signals, sim_geometry, {s for s, _ in pairs}, progress)
    meas = _side(meas_name, meas_frame, meas_signals, meas_geometry, {m for _, m in pairs}, progress)
    return Realism(sim, meas, pairs, compare(sim.summary, meas.summary, pairs), max_per_class)


def _geometry_text(g):
    return (f"{g.n_balls} balls, d = {g.ball_d * 1e3:.4g} mm, D = {g.pitch_d * 1e3:.4g} mm, "
            f"{g.contact_angle_deg:g}°, shaft ratio {g.shaft_ratio:.4g}")


def _cell(row, prefix):
    values = [row[f"{prefix}_{k}"] for k in ("min", "median", "max")]
    return "–" if np.isnan(values[1]) else " / ".join(f"{v:.3g}" for v in values)


def markdown(result: Realism) -> str:
    """The comparison as a Markdown page: what was read, then one table row per pair of classes and statistic."""
    sim, meas = result.simulated, result.measured
    table = result.comparison
    lines = [f"# Realism: {sim.name} against {meas.name}", "",
             f"{len(sim.frame)} simulated and {len(meas.frame)} measured recordings of the classes in common (at "
             f"most {result.max_per_class} per class). Bearing lines: simulated {_geometry_text(sim.geometry)}; "
             f"measured {_geometry_text(meas.geometry)}; each row's `speed_hz`.", "",
             f"Simulated medians inside the measured range: {int(table['inside'].sum())} of {len(table)}.", "",
             "| simulated | measured | statistic | simulated min / median / max | measured min / median / max "
             "| inside |", "|---|---|---|---:|---:|:---:|"]
    for row in table.to_dict("records"):
        known = not (np.isnan(row["sim_median"]) or np.isnan(row["meas_min"]))
        lines.append(f"| {row['simulated']} | {row['measured']} | {row['statistic']} | {_cell(row, 'sim')} | "
                     f"{_cell(row, 'meas')} | {('yes' if row['inside'] else 'no') if known else '–'} |")
    return "\n".join(lines) + "\n"


def _median_spectra(side, label_name):
    """Median Welch PSD and median squared-envelope spectrum of a class (recordings at the class's
    first sample rate, cut to the shortest of them)."""
    rows = side.frame[side.frame["label_name"] == label_name]
    fs = float(rows["fs_hz"].iloc[0])
    xs = [side.signals[s][0] for s in rows.loc[rows["fs_hz"] == fs, "sample_id"]]
    n = min(len(x) for x in xs)
    psd = [welch_psd(x[:n], fs) for x in xs]
    ses = [envelope_spectrum(x[:n], fs, envelope_band(fs)) for x in xs]
    lines = fault_lines(side.geometry, float(rows["speed_hz"].median()))
    median_psd = (psd[0][0], np.median([p for _, p in psd], axis=0))
    return median_psd, (ses[0][0], np.median([s for _, s in ses], axis=0)), lines


def _figure(result, path):
    pairs = result.pairs
    fig = Figure(figsize=(11, 2.4 * len(pairs) + 0.6), layout="constrained")
    axes = fig.subplots(len(pairs), 2, squeeze=False)
    for (ax_psd, ax_env), (s, m) in zip(axes, pairs):
        curves = [(result.simulated, s, "tab:blue", "-"), (result.measured, m, "black", "--")]
        spectra = [_median_spectra(side, name) for side, name, *_ in curves]
        top = ENVELOPE_SPAN * max(max(lines.values()) for *_, lines in spectra)
        for (side, name, color, style), ((f, p), (fe, e), lines) in zip(curves, spectra):
            label = f"{side.name}: {name}"
            ax_psd.plot(f / 1e3, 10 * np.log10(np.maximum(p, 1e-30)), color=color, lw=0.6, label=label)
            keep = fe <= top
            ax_env.plot(fe[keep], e[keep] / np.median(e[keep]), color=color, lw=0.6, label=label)
            for i, (key, freq) in enumerate(lines.items()):
                ax_env.axvline(freq, color="tab:orange", ls=style, lw=0.7)
                if side is result.simulated:
                    ax_env.annotate(MARKERS[key], (freq, 0.97 - 0.12 * (i % 2)), xycoords=("data", "axes fraction"),
                                    va="top", fontsize=7)
        ax_psd.set(xlabel="frequency (kHz)", ylabel="PSD (dB re 1 (m/s²)²/Hz)", title=f"{s} / {m}: median Welch PSD")
        ax_env.set(xlim=(0, top), xlabel="frequency (Hz)", ylabel="SES / its median",
                   title="median squared-envelope spectrum (lines: sim. solid, meas. dashed)")
        ax_psd.legend(loc="upper right", fontsize=7)
    fig.savefig(path, dpi=DPI)


def write_realism(result: Realism, out_dir) -> Path:
    """Write ``realism.md`` (:func:`markdown` and the figure) and ``realism.png`` into ``out_dir``; returns the page."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    _figure(result, out / "realism.png")
    page = out / "realism.md"
    page.write_text(markdown(result) + "\n![Median PSDs and squared-envelope spectra of each pair of classes]"
                    "(realism.png)\n")
    return page
