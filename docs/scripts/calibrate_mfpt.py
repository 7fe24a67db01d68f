"""Calibrate the mfpt_rig preset to the fault recordings of the MFPT bearing data set (MFPT Society,
data owner Eric Bechhoefer; the MathWorks re-packaging "RollingElementBearingFaultDiagnosis-Data").
Used for docs/sim2real.md.

    python docs/scripts/calibrate_mfpt.py --data PATH/RollingElementBearingFaultDiagnosis-Data \\
        --work runs/calibrate-mfpt --classes-from manifests/mfpt_bearing_sim.yaml

The data set has no healthy recording at the faults' rate (its baselines are at 97,656 Hz), so the
machine is fitted to the fault recordings themselves, unlabelled (``datagen calibrate --unlabelled``),
as a user with only faulty recordings would: the **first half** of every ``*RaceFault_vload_*.mat``
file (``bearing.gs`` in g, scaled to m/s^2; ``bearing.sr``; 25 Hz), so that the second halves stay for
testing a classifier (``docs/scripts/sim_to_real.py mfpt --second-half``). Then

    datagen calibrate WORK/measured --unlabelled --machine mfpt_rig --out WORK/mfpt_calibrated.yaml \\
        --manifest-out WORK/mfpt_calibrated_faults.yaml --report WORK/report --jobs 2

and, with ``--classes-from MANIFEST``, ``WORK/mfpt_calibrated_sim.yaml``: the calibrated manifest with
MANIFEST's classes, counts, signal, seed, loads and fault-side ranges (the bearing's clearance, slips
and ovality; ``calibrate_uestc.with_classes``). Each step is skipped when its output is in ``--work``.
"""
from __future__ import annotations

import argparse
import csv
import re
import sys
from pathlib import Path

import yaml

sys.path.insert(0, str(Path(__file__).resolve().parent))
from calibrate_uestc import FAULT_SIDE, run, with_classes  # noqa: E402
from sim_to_real import G, mfpt_listing  # noqa: E402

# the fault side of calibrate_uestc, and the ovality that sets the load zones, which the PSDs do not show
OVALITY_SIDE = (*FAULT_SIDE, re.compile(r"^bearings\.[^.]+\.surface\.ovality$"))


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--data", type=Path, required=True, help="your copy of the MFPT data set")
    p.add_argument("--work", type=Path, required=True, help="output folder")
    p.add_argument("--jobs", type=int, default=2)
    p.add_argument("--classes-from", type=Path, metavar="MANIFEST", help="also write WORK/mfpt_calibrated_sim.yaml "
                   "with this manifest's classes and fault-side ranges")
    a = p.parse_args(argv)
    from scipy.io import loadmat

    a.work.mkdir(parents=True, exist_ok=True)
    measured, listing = a.work / "measured", a.work / "mfpt.csv"
    if not (measured / "dataset.json").exists():
        mfpt_listing(a.data, listing)
        half = min(loadmat(r["file"])["bearing"]["gs"][0, 0].size for r in csv.DictReader(open(listing))) // 2
        run([sys.executable, "-m", "datagen.cli", "import", "--list", listing, "--key", "bearing.gs", "--fs-key",
             "bearing.sr", "--load-nm", "0", "--scale", G, "--length", half, "--out", measured, "--quiet"])
    machine, manifest = a.work / "mfpt_calibrated.yaml", a.work / "mfpt_calibrated_faults.yaml"
    run([sys.executable, "-m", "datagen.cli", "calibrate", measured, "--unlabelled", "--machine", "mfpt_rig",
         "--out", machine, "--manifest-out", manifest, "--report", a.work / "report", "--jobs", a.jobs])
    run([sys.executable, "-m", "datagen.cli", "validate", manifest])
    print((a.work / "report" / "calibration.md").read_text())
    if a.classes_from:
        sim = a.work / "mfpt_calibrated_sim.yaml"
        sim.write_text(yaml.safe_dump(with_classes(yaml.safe_load(manifest.read_text()),
                                                   yaml.safe_load(a.classes_from.read_text()),
                                                   "mfpt_calibrated_sim", OVALITY_SIDE), sort_keys=False))
        run([sys.executable, "-m", "datagen.cli", "validate", sim])
    return 0


if __name__ == "__main__":
    sys.exit(main())
