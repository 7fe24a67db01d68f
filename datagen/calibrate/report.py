"""``datagen calibrate --report DIR``: the measured PSD against the calibrated machine simulated
healthy (with the fitted background drawn as ``datagen build`` draws it), and the residual per band.

Writes ``DIR/psd.png`` (median PSDs over the recordings, dB, and the residuals), ``DIR/residuals.json``
and ``DIR/calibration.md`` (the table)."""
from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from ..sim.sensors import coloured_noise, tones
from .pipeline import Calibration, simulate_recordings
from .path import model_psd
from .spectrum import band_residuals, psd, segment_length, smooth

EDGES_HZ = (100.0, 200.0, 500.0, 1e3, 2e3, 3e3, 4e3, 5e3, 6e3, 8e3, 10e3, 12e3, 16e3, 20e3)
DPI = 90


def band_edges(band) -> list[float]:
    """The report's bands within the fitted ``band``."""
    lo, hi = band
    return [lo, *[e for e in EDGES_HZ if lo < e < hi], hi]


def resimulated(c: Calibration, machine, values_line: dict | None, seed: int, jobs: int) -> list[np.ndarray]:
    """Each recording's conditions simulated on the calibrated ``machine`` (its sensor only), plus that
    recording's fitted coloured background and line harmonics (``{"frequency_hz", "harmonics"}`` and
    each recording's fundamental from its tones)."""
    one = dataclasses.replace(machine, sensors={c.sensor: machine.sensors[c.sensor]})
    out = []
    for i, (rec, y) in enumerate(zip(c.recordings, simulate_recordings(one, c.recordings, seed + 1, jobs))):
        rng = np.random.default_rng([seed, i, 2])
        b = c.joint.backgrounds[i]
        y = y + coloured_noise(rng, len(y), rec.fs, b.level, b.exponent)
        if values_line:
            t = np.arange(len(y)) / rec.fs
            k = np.arange(1, values_line["harmonics"] + 1)
            amp = c.tones[i].line[0][:len(k)] if c.tones[i].line.size else np.zeros(len(k))
            y = y + tones(t, k * values_line["frequency_hz"], amp, rng.uniform(0, 2 * np.pi, len(k)))
        out.append(y)
    return out


def write_report(c: Calibration, machine, line: dict | None, out_dir, seed: int = 0, jobs: int = 1) -> dict:
    """Write the figure, ``residuals.json`` and ``calibration.md``; returns the residuals."""
    out = Path(out_dir)
    edges = band_edges(c.band)
    f = c.spectra[0].f
    inside = (f >= c.band[0]) & (f <= c.band[1])
    measured, model, again = [], [], []
    for i, (s, y) in enumerate(zip(c.spectra, resimulated(c, machine, line, seed, jobs))):
        n = segment_length(s.fs, min(len(c.recordings[i].x), len(y)))
        measured.append(smooth(s.measured))
        model.append(smooth(model_psd(s, c.joint.modes, c.joint.scales[i], c.joint.backgrounds[i])))
        again.append(smooth(np.interp(f, *psd(y, s.fs, n))))
    med = {k: np.median(v, axis=0) for k, v in (("measured", measured), ("fit", model), ("simulated", again))}
    per_band = {"bands_hz": [[a, b] for a, b in zip(edges[:-1], edges[1:])],
                "fit_db": band_residuals(f, med["measured"], med["fit"], edges).round(2).tolist(),
                "simulated_db": band_residuals(f, med["measured"], med["simulated"], edges).round(2).tolist(),
                "fit_rms_db": round(c.joint.residual_db, 3),
                "simulated_rms_db": round(float(np.sqrt(np.mean(
                    (10 * np.log10(med["measured"][inside] / med["simulated"][inside])) ** 2))), 3),
                "recordings": len(c.recordings)}
    out.mkdir(parents=True, exist_ok=True)
    (out / "residuals.json").write_text(json.dumps(per_band, indent=1) + "\n")
    lines = ["# Calibration residual per band", "",
             f"{len(c.recordings)} recording(s); measured over modelled, dB, of the median PSDs (running median over "
             "a few bins: lines removed). `fit`: the fitted model; `simulated`: the calibrated machine simulated "
             "healthy with the fitted background.", "", "| band (Hz) | fit (dB) | simulated (dB) |", "|---|---:|---:|"]
    lines += [f"| {a:g}–{b:g} | {x:+.2f} | {y:+.2f} |" for (a, b), x, y in
              zip(per_band["bands_hz"], per_band["fit_db"], per_band["simulated_db"])]
    lines += [f"| all (rms) | {per_band['fit_rms_db']:.2f} | {per_band['simulated_rms_db']:.2f} |", "",
              "![measured and simulated PSD](psd.png)"]
    (out / "calibration.md").write_text("\n".join(lines) + "\n")
    structure = np.median([smooth(s.structure + s.periodic) for s in c.spectra], axis=0)
    _figure(f[inside], {k: v[inside] for k, v in med.items()}, structure[inside], c, out / "psd.png")
    return per_band


def _figure(f, med, structure, c, path):
    fig = Figure(figsize=(10, 6.5), layout="constrained")
    top, bottom = fig.subplots(2, 1, sharex=True, height_ratios=[3, 1.3])
    db = lambda p: 10 * np.log10(np.maximum(p, 1e-30))  # noqa: E731
    top.plot(f, db(med["measured"]), color="black", lw=1.0, label="measured")
    top.plot(f, db(med["simulated"]), color="tab:blue", lw=0.8, label="calibrated machine, simulated healthy")
    top.plot(f, db(med["fit"]), color="tab:orange", lw=0.8, ls="--", label="fitted model")
    top.plot(f, db(structure), color="tab:gray", lw=0.6,
             label="structure before calibration (no path or housing modes)")
    for m in c.joint.modes:
        top.axvline(m.frequency, color="tab:orange", lw=0.4, alpha=0.5)
    top.set(xscale="log", ylabel="PSD (dB re 1 (m/s²)²/Hz)",
            title=f"{c.machine.name}: median of {len(c.recordings)} recording(s), {len(c.joint.modes)} path modes")
    top.legend(fontsize=8, loc="lower left")
    bottom.plot(f, db(med["measured"]) - db(med["simulated"]), color="tab:blue", lw=0.7, label="measured − simulated")
    bottom.plot(f, db(med["measured"]) - db(med["fit"]), color="tab:orange", lw=0.7, label="measured − fit")
    bottom.axhline(0, color="black", lw=0.5)
    bottom.set(xlabel="frequency (Hz)", ylabel="dB")
    bottom.legend(fontsize=8)
    fig.savefig(path, dpi=DPI)
