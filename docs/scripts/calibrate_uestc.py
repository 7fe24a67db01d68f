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
"""
from __future__ import annotations

import argparse
import csv
import os
import re
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
HEALTHY = re.compile(r"^N_(\d+)_(\d+)\.mat$")
SCALE = 1 / 10.22e-3  # m/s^2 per volt: the stated 10.22 mV/(m/s^2)


def run(cmd: list) -> None:
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(REPO)] + [p for p in env.get("PYTHONPATH", "").split(os.pathsep) if p])
    print("+", " ".join(str(c) for c in cmd), flush=True)
    subprocess.run([str(c) for c in cmd], check=True, env=env, cwd=REPO)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--data", type=Path, required=True, help="your clone of the UESTC Bearing Dataset")
    p.add_argument("--work", type=Path, required=True, help="output folder")
    p.add_argument("--half", choices=("first", "all"), default="first", help="import the first half of each file "
                   "(default) or all of it")
    p.add_argument("--jobs", type=int, default=2)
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
    return 0


if __name__ == "__main__":
    sys.exit(main())
