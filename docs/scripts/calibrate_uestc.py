"""Calibrate the uestc_rig preset to the healthy recordings of the UESTC Bearing Dataset (C. Liu et
al., https://github.com/ChangLiu2024/UESTC-Bearing-Dataset). Used for docs/calibrate.md.

    python docs/scripts/calibrate_uestc.py --data PATH/UESTC-Bearing-Dataset --work runs/calibrate-uestc

``--data`` is your clone of the public data; every healthy file ``N_<rpm>_<part>.mat`` below it is
imported (variable ``Data``, ``SampleFrequency``), its **first half** only (``--half``: the second
half stays for testing a classifier, never seen by the calibration), with the nominal motor speed as
its label (the calibration finds the shaft speed from the spectrum) and ``Data`` scaled to m/s^2 with
the stated 10.22 mV/(m/s^2) (an assumption: the data set does not state the unit). Then

    datagen calibrate WORK/healthy --machine uestc_rig --out WORK/uestc_calibrated.yaml \\
        --manifest-out WORK/uestc_calibrated_faults.yaml --report WORK/report --jobs 2

and ``datagen validate`` of the manifest. Each step is skipped when its output is in ``--work``.

With ``--classes-from MANIFEST`` (e.g. ``manifests/uestc_bearing_sim.yaml``) it also writes
``WORK/uestc_calibrated_sim.yaml``: the calibrated manifest with MANIFEST's classes, counts, signal
and seed, and what healthy recordings cannot show, which sets the faults' signature: MANIFEST's
``radial_load_n`` and ``load_nm`` and its randomized bearing clearance and slips
(:data:`FAULT_SIDE`). Everything the calibration fitted (path, background, surfaces, shaft orders)
stays as fitted; MANIFEST's other randomization (drawn path and housing modes, pedestal, casing) is
left out, as the fitted modes replace it. Build it with ``datagen build`` and score it with
``docs/scripts/sim_to_real.py uestc --sim ... --healthy-second-half`` (docs/sim2real.md).
"""
from __future__ import annotations

import argparse
import csv
import os
import re
import subprocess
import sys
from pathlib import Path

import yaml

REPO = Path(__file__).resolve().parents[2]
HEALTHY = re.compile(r"^N_(\d+)_(\d+)\.mat$")
SCALE = 1 / 10.22e-3  # m/s^2 per volt: the stated 10.22 mV/(m/s^2)
FAULT_SIDE = (re.compile(r"^bearings\.[^.]+\.(radial_clearance|slip|cage_slip)$"),)


def run(cmd: list) -> None:
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(REPO)] + [p for p in env.get("PYTHONPATH", "").split(os.pathsep) if p])
    print("+", " ".join(str(c) for c in cmd), flush=True)
    subprocess.run([str(c) for c in cmd], check=True, env=env, cwd=REPO)


def with_classes(calibrated: dict, faults: dict, name: str = "uestc_calibrated_sim", fault_side=FAULT_SIDE) -> dict:
    """The calibrated manifest named ``name`` with ``faults``' classes, counts, signal and seed, its load and
    radial load, and its randomized parameters matching ``fault_side``."""
    out = {**calibrated, "name": name, "output": f"datasets/{name}"}
    for key in ("seed", "signal", "samples_per_class", "classes", "min_fault_visibility"):
        if key in faults:
            out[key] = faults[key]
    conditions = faults.get("operating_conditions", {})
    out["operating_conditions"] = {**calibrated["operating_conditions"],
                                   **{k: conditions[k] for k in ("load_nm", "radial_load_n") if k in conditions}}
    out["randomize"] = {**calibrated.get("randomize", {}),
                        **{k: v for k, v in faults.get("randomize", {}).items() if any(r.match(k) for r in fault_side)}}
    return out


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--data", type=Path, required=True, help="your clone of the UESTC Bearing Dataset")
    p.add_argument("--work", type=Path, required=True, help="output folder")
    p.add_argument("--half", choices=("first", "all"), default="first", help="import the first half of each file "
                   "(default) or all of it")
    p.add_argument("--jobs", type=int, default=2)
    p.add_argument("--classes-from", type=Path, metavar="MANIFEST", help="also write WORK/uestc_calibrated_sim.yaml "
                   "with this manifest's classes and fault-side ranges")
    a = p.parse_args(argv)
    from scipy.io import loadmat

    files = sorted(f for f in a.data.rglob("*.mat") if HEALTHY.match(f.name))
    if not files:
        sys.exit(f"{a.data}: no N_<rpm>_<part>.mat file below it")
    a.work.mkdir(parents=True, exist_ok=True)
    healthy = a.work / "healthy"
    if not (healthy / "dataset.json").exists():
        lengths = [loadmat(f, variable_names=["Data"])["Data"].size for f in files]
        listing = a.work / "healthy.csv"
        with open(listing, "w", newline="") as out:
            w = csv.DictWriter(out, ["file", "label", "fault_type", "speed_hz", "sample_id"])
            w.writeheader()
            for f in files:
                rpm, part = HEALTHY.match(f.name).groups()
                w.writerow({"file": f.resolve(), "label": "healthy", "fault_type": "healthy",
                            "speed_hz": int(rpm) / 60, "sample_id": f.stem})
        length = ["--length", str(min(lengths) // 2)] if a.half == "first" else []
        run([sys.executable, "-m", "datagen.cli", "import", "--list", listing, "--key", "Data", "--fs-key",
             "SampleFrequency", "--load-nm", "0", "--scale", SCALE, *length, "--out", healthy, "--quiet"])
    machine, manifest = a.work / "uestc_calibrated.yaml", a.work / "uestc_calibrated_faults.yaml"
    run([sys.executable, "-m", "datagen.cli", "calibrate", healthy, "--machine", "uestc_rig", "--out", machine,
         "--manifest-out", manifest, "--report", a.work / "report", "--jobs", a.jobs])
    run([sys.executable, "-m", "datagen.cli", "validate", manifest])
    print((a.work / "report" / "calibration.md").read_text())
    if a.classes_from:
        sim = a.work / "uestc_calibrated_sim.yaml"
        sim.write_text(yaml.safe_dump(with_classes(yaml.safe_load(manifest.read_text()),
                                                   yaml.safe_load(a.classes_from.read_text())), sort_keys=False))
        run([sys.executable, "-m", "datagen.cli", "validate", sim])
    return 0


if __name__ == "__main__":
    sys.exit(main())
