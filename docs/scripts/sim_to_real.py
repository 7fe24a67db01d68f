"""Simulated to measured: train a classifier on simulated recordings only, evaluate it on a public
measured data set. Used for docs/realism.md.

    python docs/scripts/sim_to_real.py uestc --data PATH/UESTC-Bearing-Dataset --work runs/s2r-uestc
    python docs/scripts/sim_to_real.py mfpt  --data PATH/MFPT --work runs/s2r-mfpt

``--data`` is your download of the public data (nothing here points to a particular machine):

- ``uestc``: a clone of https://github.com/ChangLiu2024/UESTC-Bearing-Dataset (C. Liu et al.); every
  ``<N|I|O|B>_<rpm>_<part>.mat`` below it is imported (variable ``Data``, ``SampleFrequency``). The shaft
  speed of each file is estimated from its 1X line (the nominal rpm is the motor's, the 1X lies up to
  about 8 % off it). ``Data`` is taken as the accelerometer voltage and scaled to m/s^2 with the
  stated 10.22 mV/(m/s^2) (``--scale``, an assumption: the data set does not state the unit).
- ``mfpt``: the MFPT Society's bearing fault data (data owner Eric Bechhoefer, CC BY-NC-SA 4.0), either
  the original archive or the MathWorks re-packaging; every ``InnerRaceFault_vload_*.mat`` and
  ``OuterRaceFault_vload_*.mat`` below it is imported (``bearing.gs`` in g, ``bearing.sr``; 25 Hz).

Steps, each skipped when its output is already in ``--work``:

1. ``datagen build manifests/<uestc|mfpt>_bearing_sim.yaml`` into ``--sim`` (default ``WORK/sim``; with
   ``--fs-out HZ`` or ``--manifest-seed N`` a copy of it at that output rate or with that seed,
   ``WORK/manifest.yaml``);
2. ``datagen import`` of the measured files (a CSV listing with a label and speed per file) into
   ``WORK/real``, all in the ``test`` split;
3. ``python -m training.train`` on the simulated data (its default model: wdcnn, speccnn for ``--input
   logspec``; model selection on its
   validation split only); ``--input``, ``--band``/``--order-domain``, ``--augment`` and ``--fs`` (a training
   rate: both sides resampled to it) are passed through, and with ``--adapt adabn|coral|dann`` the measured test recordings are the unlabelled target (``--target WORK/real``:
   their windows, never their labels, are seen in training), or with ``--adapt-on GLOB...`` other measured
   files, imported into ``WORK/target`` (see docs/sim2real.md);
4. ``python -m training.evaluate`` on every measured recording into ``WORK/eval``;
5. ``datagen realism SIM SEGMENTS --out WORK/realism``, where SEGMENTS (``WORK/real_segments``) holds
   each measured recording cut into pieces as long as the simulated recordings (``--segment``, 1 s; up
   to ``--segments-per-file`` of them, spread over the file): the envelope-line prominence, the crest
   factor and the kurtosis depend on the length analysed (a line's prominence over the spectral floor
   grows about as the square root of it), so the two sides are compared at the same length;

then it prints the balanced accuracy (mean per-class recall) per window and per recording, the
per-class recall and the confusion matrices, and writes them to ``WORK/summary.json``.
"""
from __future__ import annotations

import argparse
import csv
import fnmatch
import json
import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO))

UESTC_CLASSES = {"N": ("healthy", "healthy"), "I": ("inner_race", "bearing_inner_race"),
                 "O": ("outer_race", "bearing_outer_race"), "B": ("ball", "bearing_ball")}
UESTC_FILE = re.compile(r"^([NIOB])_(\d+)_(\d+)\.mat$")
UESTC_SCALE = 1 / 10.22e-3  # m/s^2 per volt: the stated 10.22 mV/(m/s^2)
MFPT_FILE = re.compile(r"^(Inner|Outer)RaceFault_vload_(\d+)\.mat$")
G = 9.80665


def run(cmd: list[str]) -> None:
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(REPO)] + [p for p in env.get("PYTHONPATH", "").split(os.pathsep) if p])
    print("+", " ".join(str(c) for c in cmd), flush=True)
    subprocess.run([str(c) for c in cmd], check=True, env=env, cwd=REPO)


def shaft_speed(x: np.ndarray, fs: float, nominal_hz: float, spread: float = 0.12) -> float:
    """The 1X of a recording: the frequency within +-``spread`` of ``nominal_hz`` that maximises the
    summed log-spectrum at 1X and 2X (0.01 Hz grid, Hann-windowed spectrum of the whole recording)."""
    x = np.asarray(x, float) - np.mean(x)
    spec = np.abs(np.fft.rfft(x * np.hanning(len(x))))
    df = fs / len(x)
    grid = np.arange(nominal_hz * (1 - spread), nominal_hz * (1 + spread), 0.01)

    def level(f):  # the largest bin within one bin of f
        i = np.rint(f / df).astype(int)
        return np.log(np.maximum.reduce([spec[i - 1], spec[i], spec[i + 1]]) + 1e-30)

    return float(grid[np.argmax(level(grid) + 0.5 * level(2 * grid))])


def _files(data: Path, pattern: re.Pattern, include: list[str] | None):
    for path in sorted(data.rglob("*.mat")):
        m = pattern.match(path.name)
        if m and (not include or any(fnmatch.fnmatch(path.name, g) for g in include)):
            yield path, m


def uestc_listing(data: Path, listing: Path, include=None) -> int:
    from scipy.io import loadmat

    rows = []
    for path, m in _files(data, UESTC_FILE, include):
        label, fault_type = UESTC_CLASSES[m.group(1)]
        rpm = float(m.group(2))
        mat = loadmat(path)
        fs = float(np.ravel(mat["SampleFrequency"])[0])
        speed = shaft_speed(mat["Data"].ravel(), fs, rpm / 60)
        rows.append({"file": str(path.resolve()), "label": label, "fault_type": fault_type,
                     "speed_hz": f"{speed:.3f}", "motor_rpm": int(rpm), "part": int(m.group(3))})
        print(f"  {path.name}: {label}, motor {rpm:.0f} rpm ({rpm / 60:.2f} Hz), 1X {speed:.2f} Hz "
              f"({100 * (speed / (rpm / 60) - 1):+.1f} %)")
    _write_listing(listing, rows)
    return len(rows)


def mfpt_listing(data: Path, listing: Path, include=None) -> int:
    rows = []
    for path, m in _files(data, MFPT_FILE, include):
        label = f"{m.group(1).lower()}_race"
        rows.append({"file": str(path.resolve()), "label": label, "fault_type": f"bearing_{label}",
                     "speed_hz": "25", "vload": int(m.group(2))})
    _write_listing(listing, rows)
    return len(rows)


def _write_listing(listing: Path, rows: list[dict]) -> None:
    if not rows:
        raise SystemExit("no recording found under the --data folder")
    listing.parent.mkdir(parents=True, exist_ok=True)
    with open(listing, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)


def _signal(r: dict, fs_key: str, key: str):
    from datagen.dataset.importers import pick_signal, read_variables

    variables, _, _ = read_variables(r["file"])
    x, _ = pick_signal(variables, key, None, r["file"])
    return x, float(np.ravel(variables[fs_key])[0])


def _save_piece(r: dict, x, start: int, n: int, fs: float, path: Path) -> dict:
    """``x[start:start + n]`` saved as ``path`` (.npy, raw values: the import applies the scale); its listing row."""
    np.save(path, np.asarray(x[start:start + n], np.float64))
    return {"file": str(path), "label": r["label"], "fault_type": r["fault_type"], "speed_hz": r["speed_hz"],
            "fs_hz": fs, "sample_id": path.stem, "start_s": start / fs}


def segment_listing(listing: Path, out: Path, seconds: float, per_file: int, fs_key: str, key: str) -> Path:
    """Cut every recording of ``listing`` into up to ``per_file`` pieces of ``seconds``, evenly spread
    over the file, saved as .npy; returns their listing."""
    out.mkdir(parents=True, exist_ok=True)
    rows = []
    for r in csv.DictReader(open(listing)):
        x, fs = _signal(r, fs_key, key)
        n = int(round(seconds * fs))
        k = min(per_file, len(x) // n)
        for j, start in enumerate(np.linspace(0, len(x) - n, k).astype(int) if k > 1 else [0][:k]):
            rows.append(_save_piece(r, x, start, n, fs, out / f"{Path(r['file']).stem}_seg{j}.npy"))
    seg_listing = out / "listing.csv"
    _write_listing(seg_listing, rows)
    return seg_listing


def second_half_listing(listing: Path, out: Path, fs_key: str, key: str, every: bool = False) -> Path:
    """The recordings of ``listing``, each healthy one (``every``: each one) cut to its second half (its
    first half calibrated the machine: docs/scripts/calibrate_uestc.py, calibrate_mfpt.py), saved as
    .npy; returns their listing."""
    out.mkdir(parents=True, exist_ok=True)
    rows = []
    for r in csv.DictReader(open(listing)):
        x, fs = _signal(r, fs_key, key)
        start = len(x) // 2 if every or r["label"] == "healthy" else 0
        rows.append(_save_piece(r, x, start, len(x) - start, fs, out / f"{Path(r['file']).stem}.npy"))
    half_listing = out / "listing.csv"
    _write_listing(half_listing, rows)
    return half_listing


def manifest_variant(manifest: Path, out: Path, fs_out: float | None = None, seed: int | None = None) -> Path:
    """A copy of ``manifest`` in ``out`` with ``signal.fs_out`` (Hz) and the draws' ``seed`` replaced where
    given: the same machines, faults and randomization simulated at another output rate, or drawn anew."""
    import yaml

    tree = yaml.safe_load(manifest.read_text())
    if fs_out is not None:
        tree["signal"]["fs_out"] = fs_out
    if seed is not None:
        tree["seed"] = seed
    out.write_text(yaml.safe_dump(tree, sort_keys=False))
    return out


def print_metrics(title: str, m: dict) -> None:
    names = m["label_names"]
    print(f"\n{title}: n = {m['n']}, accuracy {m['accuracy']:.3f}, balanced accuracy {m['balanced_accuracy']:.3f}, "
          f"macro-F1 {m['macro_f1']:.3f}")
    print("  recall: " + ", ".join(f"{k} {v:.3f}" for k, v in m["per_class_recall"].items() if v is not None))
    width = max(len(n) for n in names) + 2
    print("  confusion (rows true, columns predicted):")
    print(" " * (width + 2) + "".join(f"{n:>{width}}" for n in names))
    for n, row in zip(names, m["confusion_matrix"]):
        if sum(row):
            print(f"  {n:<{width}}" + "".join(f"{v:>{width}}" for v in row))


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("source", choices=("uestc", "mfpt"), help="which public data set")
    p.add_argument("--data", type=Path, required=True, help="folder of the downloaded data set (searched recursively)")
    p.add_argument("--include", nargs="+", metavar="GLOB", help="import only the files whose name matches one of "
                   "these patterns, e.g. '*_1.mat' '*_1000_2.mat' (default: all)")
    p.add_argument("--work", type=Path, required=True, help="output folder, e.g. runs/s2r-uestc")
    p.add_argument("--sim", type=Path, help="simulated dataset (default WORK/sim, built from the manifest if missing)")
    p.add_argument("--manifest", type=Path, help="default manifests/<source>_bearing_sim.yaml")
    p.add_argument("--fs-out", type=float, metavar="HZ", help="build the manifest at this output rate (a copy with "
                   "signal.fs_out changed, WORK/manifest.yaml)")
    p.add_argument("--manifest-seed", type=int, metavar="N", help="build the manifest with this seed: another draw of "
                   "its recordings (a copy, WORK/manifest.yaml)")
    p.add_argument("--fs", type=float, metavar="HZ", help="training.train --fs: train at this rate, the simulated "
                   "and the measured recordings resampled to it")
    p.add_argument("--jobs", type=int, default=2, help="build jobs (default %(default)s)")
    p.add_argument("--epochs", type=int, default=30)
    p.add_argument("--patience", type=int, default=10)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--input", default="raw", help="training.train --input (default %(default)s)")
    p.add_argument("--band", type=float, nargs=2, metavar=("LO", "HI"), help="training.train --band (envelope)")
    p.add_argument("--order-domain", type=int, metavar="N", help="training.train --order-domain")
    p.add_argument("--augment", nargs="+", metavar="NAME", help="training.train --augment (path, noise, polarity; "
                   "none to train without; default training.train's: all three on raw windows)")
    p.add_argument("--adapt", choices=("adabn", "coral", "dann"), help="adapt to the measured recordings, unlabelled")
    p.add_argument("--adapt-on", nargs="+", metavar="GLOB", help="with --adapt: adapt to these measured files "
                   "(e.g. '*_3.mat') instead of the test files themselves")
    p.add_argument("--scale", type=float, help="signal factor to m/s^2 (default: UESTC 1/10.22e-3, MFPT 9.80665)")
    p.add_argument("--healthy-second-half", action="store_true", help="measured healthy recordings: their "
                   "second halves only (for a machine calibrated on their first halves, docs/scripts/calibrate_uestc.py)")
    p.add_argument("--second-half", action="store_true", help="every measured recording: its second half only "
                   "(for a machine calibrated on the first halves, unlabelled: docs/scripts/calibrate_mfpt.py)")
    p.add_argument("--no-realism", action="store_true", help="skip datagen realism")
    p.add_argument("--segment", type=float, default=1.0, help="length of the measured pieces for realism, s "
                   "(default %(default)s, the simulated recordings' length)")
    p.add_argument("--segments-per-file", type=int, default=4, help="default %(default)s")
    a = p.parse_args(argv)

    work = a.work.resolve()
    sim = (a.sim or work / "sim").resolve()
    manifest = (a.manifest or REPO / "manifests" / f"{a.source}_bearing_sim.yaml").resolve()
    real, run_dir, eval_dir = work / "real", work / "run", work / "eval"
    datagen = [sys.executable, "-m", "datagen.cli"]

    if not (sim / "dataset.json").exists():
        if a.fs_out or a.manifest_seed is not None:
            work.mkdir(parents=True, exist_ok=True)
            manifest = manifest_variant(manifest, work / "manifest.yaml", a.fs_out, a.manifest_seed)
        run(datagen + ["build", manifest, "--jobs", a.jobs, "--out", sim, "--quiet"])

    key, fs_key = ("Data", "SampleFrequency") if a.source == "uestc" else ("bearing.gs", "bearing.sr")
    scale = a.scale or (UESTC_SCALE if a.source == "uestc" else G)
    def measured(out: Path, listing: Path, include) -> None:
        """Import the measured files matching ``include`` into ``out`` (skipped when it exists)."""
        if out.exists():
            return
        print(f"measured recordings under {a.data}:")
        n = (uestc_listing if a.source == "uestc" else mfpt_listing)(a.data, listing, include)
        print(f"  {n} files")
        reading = ["--key", key, "--fs-key", fs_key]
        if a.healthy_second_half or a.second_half:
            listing = second_half_listing(listing, out.parent / f"{out.name}_halves", fs_key, key, a.second_half)
            reading = []
        name = f"{a.source}_measured" + ("_target" if out != real else "")
        run(datagen + ["import", "--list", listing, "--out", out, "--name", name, *reading, "--load-nm", "0",
                       "--scale", scale])

    measured(real, work / "listing.csv", a.include)
    target = real
    if a.adapt_on:  # adapt to other measured files than the test ones (labels imported but never read)
        target = work / "target"
        measured(target, work / "target_listing.csv", a.adapt_on)

    if not (run_dir / "model.pt").exists():
        extra = (["--band", *a.band] if a.band else []) + (["--order-domain", a.order_domain] if a.order_domain else []) \
            + (["--target", target, "--adapt", a.adapt] if a.adapt else []) + (["--augment", *a.augment] if a.augment else []) \
            + (["--fs", a.fs] if a.fs else [])
        run([sys.executable, "-m", "training.train", "--data", sim, "--out", run_dir,  # training's model for the input
             "--epochs", a.epochs, "--patience", a.patience, "--seed", a.seed, "--device", "cpu", "--quiet",
             "--input", a.input, *extra])
    run([sys.executable, "-m", "training.evaluate", "--checkpoint", run_dir / "model.pt", "--data", real,
         "--out", eval_dir, "--device", "cpu", "--quiet"])
    if not a.no_realism:
        segments = work / "real_segments"
        if not segments.exists():
            seg_listing = segment_listing(work / "listing.csv", work / "segments", a.segment, a.segments_per_file,
                                          fs_key, key)
            run(datagen + ["import", "--list", seg_listing, "--out", segments, "--name", f"{a.source}_measured_{a.segment:g}s",
                           "--load-nm", "0", "--scale", scale])
        run(datagen + ["realism", sim, segments, "--out", work / "realism", "--max-per-class", "40"])

    val = json.loads((run_dir / "metrics.json").read_text())
    m = json.loads((eval_dir / "metrics.json").read_text())
    print_metrics("simulated validation split (model selection), per window", val.get("validation", val))
    print_metrics("measured, per window", m)
    print_metrics("measured, per recording", m["recording"])
    for r in csv.DictReader(open(eval_dir / "predictions.csv")):
        print(f"  {r['sample_id']}: {r['true']} -> {r['predicted']} ({float(r['probability']):.2f}, {r['windows']} windows)")
    summary = {"source": a.source, "simulated": str(sim), "measured": str(real), "input": a.input, "adapt": a.adapt,
               "augment": val["config"]["augment"], "healthy_second_half": a.healthy_second_half,
               "second_half": a.second_half, "seed": a.seed,
               "validation_balanced_accuracy": val.get("validation", val)["balanced_accuracy"],
               "window": {"balanced_accuracy": m["balanced_accuracy"], "accuracy": m["accuracy"],
                          "per_class_recall": m["per_class_recall"], "confusion_matrix": m["confusion_matrix"]},
               "recording": {"balanced_accuracy": m["recording"]["balanced_accuracy"], "accuracy": m["recording"]["accuracy"],
                             "per_class_recall": m["recording"]["per_class_recall"],
                             "confusion_matrix": m["recording"]["confusion_matrix"]},
               "label_names": m["label_names"]}
    (work / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    print(f"\nwrote {work / 'summary.json'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
