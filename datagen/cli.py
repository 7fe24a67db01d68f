"""The ``datagen`` command: argument parsing, messages and exit codes (0 ok, 1 run failed, 2 bad input)."""
from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

from . import __version__, memory
from .machines.load import MachineError, describe_machine, list_presets, load_machine
from .sim.scenario import FAULT_TYPES, FIDELITIES, VIRTUAL_SENSORS

SIMULATE_EPILOG = f"""\
--set KEY=VALUE (repeatable):
  fault.<field>=VALUE     a field of the fault: fault.size=2mm, fault.depth=0.1mm,
                          fault.bearing=input_de, fault.extent=extended, fault.tooth=3,
                          fault.severity=0.5 (see datagen/sim/scenario.py)
  <path>=VALUE            a machine parameter by its dotted path: bearings.input_de.n_balls=11,
                          operating.speed_hz=1800rpm, torsion.links.0.stiffness=2e3
                          ("datagen machines show NAME" lists every path)
  Values are SI numbers or numbers with a unit (7.12mm, 15kHz, 20deg).

fault types: {", ".join(FAULT_TYPES)}

exit codes: 0 done, 1 the simulation or writing failed, 2 bad arguments, machine or fault.

example:
  datagen simulate --fault bearing_outer_race --set fault.size=2mm --out or.parquet --plot or.png
"""


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return args.command(args)
    except (MachineError, ValueError) as e:
        print(f"datagen: error: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("datagen: interrupted; a build resumes where it stopped when the same command is run again",
              file=sys.stderr)
        return 130


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="datagen",
        description="Physically simulated, labelled gearbox and bearing vibration recordings.",
    )
    parser.add_argument("--version", action="version", version=f"%(prog)s {__version__}")
    commands = parser.add_subparsers(title="commands", required=True, metavar="COMMAND")

    sim = commands.add_parser(
        "simulate",
        help="simulate one recording and write it to Parquet",
        description="Simulate one recording of a machine under a fault and write it as a one-row Parquet\n"
        "file: labels, accel and tacho as list<float32>, params as JSON.",
        epilog=SIMULATE_EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    sim.add_argument("--machine", default="unsw_spur_gearbox", metavar="PRESET_OR_PATH",
                     help=f"machine preset ({', '.join(list_presets())}) or a YAML file (default: %(default)s)")
    sim.add_argument("--fault", default="healthy", choices=FAULT_TYPES, metavar="FAULT_TYPE",
                     help="fault type, one of the list below (default: %(default)s)")
    sim.add_argument("--set", dest="settings", action="append", type=_key_value, default=[], metavar="KEY=VALUE",
                     help="a fault or machine value; repeatable, see below")
    sim.add_argument("--fidelity", default="lpm", choices=FIDELITIES,
                     help="lpm: lumped-parameter model; cms: finite-element casing and shafts, Craig-Bampton "
                          "reduced (the first run reduces the casing, minutes, and caches it) (default: %(default)s)")
    sim.add_argument("--virtual-sensor", default="recovery", choices=VIRTUAL_SENSORS,
                     help="cms: accelerations recovered from the reduced casing, or the bearing forces convolved "
                          "with impulse responses of the full casing (default: %(default)s)")
    sim.add_argument("--duration", type=_positive_float, default=1.0, metavar="S",
                     help="recorded duration in seconds (default: %(default)s)")
    sim.add_argument("--seed", type=_non_negative_int, default=0, metavar="N",
                     help="random seed; the same seed gives the same recording (default: %(default)s)")
    sim.add_argument("--out", type=Path, default=Path("simulated.parquet"), metavar="FILE.parquet",
                     help="output file (default: %(default)s)")
    sim.add_argument("--plot", type=Path, metavar="FILE.png",
                     help="also save a figure: time signal, PSD and envelope spectrum")
    sim.set_defaults(command=_simulate)

    machines = commands.add_parser(
        "machines",
        help="list the machine presets, or show one",
        description="Without arguments, list the machine presets; 'show NAME' prints every resolved "
        "parameter of a preset or YAML file in SI units with its source.",
    )
    machines.set_defaults(command=_list_machines)
    show = machines.add_subparsers(title="commands", metavar="COMMAND").add_parser(
        "show", help="print every parameter of a machine", description="Print every resolved parameter "
        "of a machine (dotted path, SI value and unit, source); the paths are those --set accepts.")
    show.add_argument("name", metavar="NAME", help="preset name or YAML file")
    show.set_defaults(command=_show_machine)

    validate = commands.add_parser(
        "validate", help="check a dataset manifest and print what it would build",
        description="Check a dataset manifest (YAML) and print its classes, split counts and hash. Every "
        "problem is reported at once as 'field path: reason'; nothing is written.",
        epilog="exit codes: 0 valid, 2 invalid manifest (or unreadable file).")
    validate.add_argument("manifest", metavar="MANIFEST", help="manifest YAML file, e.g. manifests/quickstart.yaml")
    validate.set_defaults(command=_validate)

    build = commands.add_parser(
        "build", help="build the dataset of a manifest: simulations in parallel, Parquet shards, card",
        description="Validate MANIFEST, then simulate every sample of its plan in parallel and write labelled "
        "Parquet shards (data/<split>-<i>-of-<n>.parquet), a dataset card (README.md) and dataset.json. "
        "Deterministic: the same manifest gives the same bytes whatever --jobs or --backend. An interrupted "
        "build completes when the same command is run again.",
        epilog="exit codes: 0 built, 1 a build failure (--fail-fast), 2 invalid manifest or arguments (an --out "
        "that is a file, or holds anything but this manifest's unfinished build without --overwrite).\n\n"
        "examples:\n  datagen build manifests/quickstart.yaml\n"
        "  datagen build manifests/benchmark.yaml --jobs 8 --out s3://bucket/bench  (pyarrow's S3 filesystem)\n"
        "  datagen build manifests/benchmark.yaml --backend dask --scheduler tcp://10.0.0.5:8786",
        formatter_class=argparse.RawDescriptionHelpFormatter)
    build.add_argument("manifest", metavar="MANIFEST")
    build.add_argument("--out", metavar="PATH_OR_URL", help="output directory or URL (default: the manifest's output)")
    build.add_argument("--jobs", type=_positive_int, metavar="N", help="parallel jobs (default: all cores)")
    build.add_argument("--backend", choices=("loky", "dask"), default="loky",
                       help="joblib backend: local processes (loky) or a Dask cluster (default: %(default)s)")
    build.add_argument("--scheduler", metavar="ADDRESS", help="Dask scheduler address, e.g. tcp://HOST:8786 (default "
                       "with --backend dask: a local cluster of --jobs single-threaded workers)")
    build.add_argument("--overwrite", action="store_true", help="replace an existing output")
    build.add_argument("--fail-fast", action="store_true", help="stop at the first failed sample")
    build.add_argument("--quiet", action="store_true", help="no progress bar")
    build.set_defaults(command=_build)

    inspect = commands.add_parser(
        "inspect", help="print a dataset's class x split table, ranges and sizes",
        epilog="exit codes: 0 printed, 2 not a readable dataset (no such folder, an unfinished build, a missing, "
        "corrupt or altered shard).")
    inspect.add_argument("path", metavar="DIR_OR_URL")
    inspect.set_defaults(command=_inspect)

    verify = commands.add_parser(
        "verify", help="check every shard's checksum and re-simulate a few rows bit for bit",
        description="Check every shard's size and sha256 against dataset.json; for a dataset built from a "
        "manifest, also simulate --resimulate random rows again and compare them bit for bit (an imported "
        "dataset has its checksums checked only).",
        epilog="exit codes: 0 intact, 1 problems found, 2 not a dataset (no such folder, no dataset.json, an "
        "unfinished build).")
    verify.add_argument("path", metavar="DIR_OR_URL")
    verify.add_argument("--resimulate", type=_non_negative_int, default=3, metavar="N",
                        help="rows to simulate again (default: %(default)s)")
    verify.add_argument("--quiet", action="store_true", help="no progress bar")
    verify.set_defaults(command=_verify)

    report = commands.add_parser(
        "report", help="write figures and an index page (Markdown) for a dataset",
        description="Read up to --max-per-class recordings of each class of a dataset and write PNG figures and "
        "index.md: PSD of each fault class against the healthy one, envelope spectra with the shaft, FTF, BPFO, "
        "BPFI, 2xBSF and mesh frequencies, and the gear (FM4, NA4, FM0, M6A, M8A) and bearing indicators against "
        "the step of each degradation run or against the class.",
        epilog="exit codes: 0 written, 2 bad input (no dataset, remote dataset without --out).")
    report.add_argument("path", metavar="DIR", help="dataset folder or URL")
    report.add_argument("--out", metavar="DIR", help="output folder (default: DIR/report)")
    report.add_argument("--max-per-class", type=_positive_int, default=20, metavar="N",
                        help="recordings read per class (default: %(default)s)")
    report.add_argument("--quiet", action="store_true", help="no progress bar")
    report.set_defaults(command=_report)

    real = commands.add_parser(
        "realism", help="compare the statistics of a simulated dataset with measured recordings, class by class",
        description="Read up to --max-per-class recordings of each class of both datasets, pair the classes (same "
        "label_name, or the same fault type: healthy/normal, bearing_inner_race/inner_race, bearing_outer_race/"
        "outer_race, bearing_ball/ball) and print, per pair and statistic (RMS, crest factor, kurtosis, band-power "
        "shares, spectral flatness, envelope-line prominence at BPFO, BPFI and 2xBSF, RMS over the healthy class's), "
        "the simulated and measured min / median / max and whether the simulated median lies in the measured range. "
        "The bearing comes from the simulated dataset's machine; the geometry options give the measured one "
        "(default: its own machine, else the simulated one), and the simulated one too if it has no machine.",
        epilog="exit codes: 0 compared, 2 bad input (not a dataset, no class in common, no bearing geometry); "
        "nothing is written then.\n\nexample:\n  datagen realism datasets/quickstart datasets/measured --balls 9 "
        "--ball-diameter 7.94 --pitch-diameter 39.04 --out realism",
        formatter_class=argparse.RawDescriptionHelpFormatter)
    real.add_argument("simulated", metavar="SIMULATED", help="simulated dataset folder or URL")
    real.add_argument("measured", metavar="MEASURED", help="measured dataset folder or URL (e.g. from datagen import)")
    real.add_argument("--out", type=Path, metavar="DIR", help="also write DIR/realism.md and DIR/realism.png")
    real.add_argument("--max-per-class", type=_positive_int, default=20, metavar="N",
                      help="recordings read per class of each dataset (default: %(default)s)")
    real.add_argument("--balls", type=_positive_int, metavar="N", help="rolling elements of the measured bearing")
    real.add_argument("--ball-diameter", type=_positive_float, metavar="MM", help="ball diameter, mm")
    real.add_argument("--pitch-diameter", type=_positive_float, metavar="MM", help="pitch diameter, mm")
    real.add_argument("--contact-angle", type=float, default=0.0, metavar="DEG",
                      help="contact angle, degrees (default: %(default)s)")
    real.add_argument("--quiet", action="store_true", help="no progress bar")
    real.set_defaults(command=_realism)

    cal = commands.add_parser(
        "calibrate", help="fit a machine to healthy recordings of it: transfer path, background, speed",
        description="Fit a machine to measured recordings (a dataset in the shard schema, e.g. from datagen "
        "import; by default its recordings labelled healthy): the shaft speed of each (--set, a measured tacho, "
        "or the spectrum around the nominal speed), the transfer path's modes (frequency, damping, participation; "
        "they replace the machine's drawn path and housing modes) "
        "and each recording's background (coloured level and exponent, sensor floor, structure excitation) "
        "from the PSDs, the line frequency and its harmonics, the 1X and 2X lines (unbalance, misalignment). "
        "Writes the machine (every fitted value with its source) and optionally a manifest of fault data for it "
        "whose randomization covers the recordings' spread with --margin (docs/calibrate.md).",
        epilog="exit codes: 0 written, 1 cannot write, 2 bad input (no dataset, no healthy recording, an unknown "
        "--set key, an output that cannot be written); nothing is written then.\n\nexample:\n"
        "  datagen calibrate datasets/measured --machine uestc_rig --set sensors.accel.sensitivity=10.22mV/g \\\n"
        "      --out my_machine.yaml --manifest-out my_faults.yaml --report calibration",
        formatter_class=argparse.RawDescriptionHelpFormatter)
    cal.add_argument("measured", metavar="MEASURED", help="dataset folder or URL of the measured recordings")
    cal.add_argument("--machine", required=True, metavar="PRESET_OR_FILE", help="the machine to start from")
    cal.add_argument("--set", dest="settings", action="append", type=_key_value, default=[], metavar="KEY=VALUE",
                     help="a known machine value by its dotted path (bearing geometry, operating.speed_hz: then "
                          "not fitted); repeatable")
    cal.add_argument("--out", type=Path, required=True, metavar="FILE.yaml", help="the calibrated machine")
    cal.add_argument("--manifest-out", type=Path, metavar="FILE.yaml", help="also a manifest of fault data for it")
    cal.add_argument("--report", type=Path, metavar="DIR",
                     help="also DIR/psd.png (measured against simulated healthy), DIR/residuals.json, DIR/calibration.md")
    cal.add_argument("--unlabelled", action="store_true", help="calibrate from every recording, not only healthy ones")
    cal.add_argument("--margin", type=float, default=0.1, metavar="M",
                     help="randomization ranges widened by this fraction (default: %(default)s)")
    cal.add_argument("--max-modes", type=_positive_int, default=12, metavar="N",
                     help="most transfer-path modes fitted (default: %(default)s)")
    cal.add_argument("--jobs", type=_positive_int, metavar="N", help="parallel simulations (default: all cores)")
    cal.add_argument("--seed", type=_non_negative_int, default=0, metavar="N", help="simulation seed (default: 0)")
    cal.add_argument("--quiet", action="store_true", help="no progress bar")
    cal.set_defaults(command=_calibrate)

    imp = commands.add_parser(
        "import", help="convert measured recordings (CSV, .mat, WAV, .npy/.npz) into a dataset",
        description="Convert measured recordings, one file per recording, into the shard schema and layout of a "
        "built dataset (data/<split>-*.parquet, README.md, dataset.json), with the labels, sample rate, speed and "
        "load you give, so that training.evaluate runs on them. Into an existing imported dataset, the recordings "
        "are added. Readers and options: datagen/dataset/importers.py.",
        epilog="exit codes: 0 imported, 1 cannot write, 2 bad input (file, key, missing label or rate...); "
        "nothing is written unless every file is read.\n\nexamples:\n"
        "  datagen import or1.mat or2.mat --label outer_race --key bearing.gs --fs-key bearing.sr \\\n"
        "      --speed-hz 25 --load-nm 0 --scale 9.80665 --out datasets/real\n"
        "  datagen import --list recordings.csv --speed-hz 25 --load-nm 0 --out datasets/real   "
        "(columns file,label[,split,fs_hz,...])",
        formatter_class=argparse.RawDescriptionHelpFormatter)
    imp.add_argument("files", nargs="*", metavar="FILE", help="recordings, all with the options' label and values")
    imp.add_argument("--list", dest="listing", metavar="LISTING", help="CSV or YAML listing, one recording per line")
    imp.add_argument("--out", required=True, metavar="DIR_OR_URL")
    imp.add_argument("--label", help="class name of the files (a listing's label column overrides it)")
    imp.add_argument("--split", default="test", help="split of the files: train, validation (or val), test or "
                     "another name (default: %(default)s)")
    imp.add_argument("--fs", type=_positive_float, metavar="HZ", help="sample rate (or --fs-key, or the WAV header)")
    imp.add_argument("--fs-key", metavar="KEY", help="variable holding the sample rate, e.g. bearing.sr")
    imp.add_argument("--speed-hz", type=_positive_float, metavar="HZ", help="shaft speed")
    imp.add_argument("--load-nm", type=float, metavar="NM", help="load torque")
    imp.add_argument("--format", help="csv, mat, wav, npy or npz (default: from the extension)")
    imp.add_argument("--key", help="variable or column of the signal (default: the only numeric array)")
    imp.add_argument("--channel", type=_non_negative_int, metavar="N", help="column of a 2-D array")
    imp.add_argument("--tacho-key", metavar="KEY", help="measured tacho signal (default: pulses synthesised at --speed-hz)")
    imp.add_argument("--fault-type", default="unknown", help="fault_type column (default: %(default)s)")
    imp.add_argument("--scale", type=float, default=1.0, help="signal factor, e.g. 9.80665 for g to m/s^2")
    imp.add_argument("--length", type=_positive_int, metavar="N", help="cut or zero-pad to N samples "
                     "(default: keep every length, variable-length lists)")
    imp.add_argument("--sensor", default="measured", help="sensor name in the schema (default: %(default)s)")
    imp.add_argument("--name", help="dataset name (default: the folder name)")
    imp.add_argument("--overwrite", action="store_true", help="replace recordings whose sample_id is already there")
    imp.add_argument("--quiet", action="store_true", help="no progress bar")
    imp.set_defaults(command=_import)
    return parser


def _import(args: argparse.Namespace) -> int:
    from .dataset.importers import Source, import_recordings, sources_from

    defaults = Source(file="", label=args.label, split=args.split, fs_hz=args.fs, speed_hz=args.speed_hz,
                      load_nm=args.load_nm, format=args.format, key=args.key, fs_key=args.fs_key,
                      channel=args.channel, tacho_key=args.tacho_key, fault_type=args.fault_type, scale=args.scale)
    sources = sources_from(args.files, args.listing, defaults)
    try:
        s = import_recordings(sources, args.out, name=args.name, length=args.length, sensor=args.sensor,
                              overwrite=args.overwrite, progress=not args.quiet)
    except OSError as e:
        print(f"datagen: cannot write: {e}", file=sys.stderr)
        return 1
    print(f"{s['imported']} recording(s) imported into {s['out']} ({s['replaced']} replaced): {s['rows']} in all, "
          + ", ".join(f"{k} {v}" for k, v in s["splits"].items()) + f"; labels {', '.join(s['label_names'])}"
          + (f"; listing columns kept as metadata: {', '.join(s['metadata_columns'])}" if s["metadata_columns"] else ""))
    return 0


def _calibrate(args: argparse.Namespace) -> int:
    import datetime
    import statistics

    from .calibrate.outputs import line_noise, write_outputs
    from .calibrate.pipeline import calibrate
    from .calibrate.report import write_report

    for path, option in ((args.out, "--out"), (args.manifest_out, "--manifest-out")):
        if path is not None:
            _check_output_file(path, option, {".yaml", ".yml"})
            _check_writable(path.parent, option)
    if args.report is not None:
        if args.report.exists() and not args.report.is_dir():
            raise ValueError(f"--report {args.report}: a file, not a folder")
        _check_writable(args.report if args.report.is_dir() else args.report.parent, "--report")
    if not args.margin >= 0:
        raise ValueError(f"--margin: must be >= 0, got {args.margin:g}")
    fault, overrides = _split_settings(args.settings)
    if fault:
        raise ValueError(f"--set fault.{next(iter(fault))}: calibration fits a machine; it takes no fault fields")
    c = calibrate(args.measured, args.machine, overrides, args.unlabelled, args.seed, args.jobs, args.max_modes,
                  progress=not args.quiet)
    date = datetime.datetime.now(datetime.timezone.utc).date().isoformat()
    try:
        machine = write_outputs(c, args.machine, str(args.measured), args.out, args.manifest_out, date, args.margin)
        if args.report is not None:
            res = write_report(c, machine, line_noise(c, args.margin), args.report, args.seed, args.jobs or 1)
    except OSError as e:
        print(f"datagen: cannot write: {e}", file=sys.stderr)
        return 1
    speeds = ", ".join(f"{r.speed_hz:.3g}" for r in c.recordings)
    modes = ", ".join(f"{m.frequency:.0f} Hz ({100 * m.damping_ratio:.2g} %)" for m in c.joint.modes)
    print(f"calibrated {c.machine.name} to {len(c.recordings)} recording(s) of {args.measured}: shaft speed {speeds} Hz "
          f"(from the {', '.join(sorted({r.speed_from for r in c.recordings}))}); {len(c.joint.modes)} path mode(s) "
          f"{modes}; coloured background {statistics.median(b.level for b in c.joint.backgrounds):.3g} m/s² rms; residual "
          f"{c.joint.residual_db:.2f} dB rms" + (f" (simulated healthy: {res['simulated_rms_db']:.2f} dB)"
                                                  if args.report is not None else ""))
    written = [args.out, args.manifest_out, args.report]
    print("wrote " + ", ".join(str(p) for p in written if p is not None))
    return 0


def _check_writable(folder: Path, option: str) -> None:
    if not os.access(folder, os.W_OK):
        raise ValueError(f"{option}: cannot write into {folder} (no permission)")


def _build(args: argparse.Namespace) -> int:
    from .dataset.runner import BuildError, build

    try:
        summary = build(args.manifest, args.out, args.jobs, args.backend, args.scheduler, args.overwrite,
                        args.fail_fast, progress=not args.quiet)
    except BuildError as e:
        print(f"datagen: build failed: {e}", file=sys.stderr)
        return 1
    print(summary)
    for line in summary.warnings:
        print(f"datagen: warning: {line}", file=sys.stderr)
    return 0


def _inspect(args: argparse.Namespace) -> int:
    from .dataset.storage import inspect

    print(inspect(args.path))
    return 0


def _verify(args: argparse.Namespace) -> int:
    from .dataset.runner import resimulates, verify
    from .dataset.storage import open_dataset

    problems = verify(args.path, args.resimulate, progress=not args.quiet)  # DatasetError (exit 2): not a dataset
    for p in problems:
        print(p)
    built = resimulates(open_dataset(args.path, checksums=False).info)
    checked = (f"checksums, and {args.resimulate} random row(s) simulated again" if built else
               "checksums only: not built from a manifest, so nothing to simulate again")
    print(f"{args.path}: {'intact' if not problems else f'{len(problems)} problem(s)'}; checked {checked}")
    return 1 if problems else 0


def _report(args: argparse.Namespace) -> int:
    from .report import write_report

    index = write_report(args.path, args.out, args.max_per_class, progress=not args.quiet)
    print(f"wrote {index} and its figures")
    return 0


def _realism(args: argparse.Namespace) -> int:
    from .diagnostics.realism import BearingGeometry
    from .realism import markdown, realism, write_realism

    given = [args.balls, args.ball_diameter, args.pitch_diameter]
    if any(v is not None for v in given) and None in given:
        raise ValueError("give --balls, --ball-diameter and --pitch-diameter together")
    geometry = (BearingGeometry(args.balls, args.ball_diameter * 1e-3, args.pitch_diameter * 1e-3, args.contact_angle)
                if args.balls else None)
    result = realism(args.simulated, args.measured, args.max_per_class, geometry, progress=not args.quiet)
    print(markdown(result), end="")
    if args.out:
        write_realism(result, args.out)
    return 0


def _validate(args: argparse.Namespace) -> int:
    from .dataset.manifest import load_manifest

    print(load_manifest(args.manifest).summary())  # ManifestError is a ValueError: exit 2
    return 0


def _simulate(args: argparse.Namespace) -> int:
    from .io import write_recording
    from .sim.simulate import Settings, SimulationError, default_scenario, simulate

    fault, machine_overrides = _split_settings(args.settings)
    _check_output_file(args.out, "--out", {".parquet"})
    if args.plot is not None:
        from matplotlib.figure import Figure

        _check_output_file(args.plot, "--plot", {f".{e}" for e in Figure().canvas.get_supported_filetypes()})
    machine = load_machine(args.machine, machine_overrides)
    needed, available = memory.recording_bytes(len(machine.sensors), machine.operating.fs_out, args.duration), \
        memory.available_bytes()
    if available is not None and needed > available:
        raise ValueError(f"--duration {args.duration:g}: a recording this long needs about {needed / memory.GIB:.1f} "
                         f"GiB of memory, {available / memory.GIB:.1f} GiB are available; simulate shorter recordings "
                         "(or many with datagen build)")
    scenario = default_scenario(machine, args.fault, fault)
    if args.virtual_sensor != "recovery" and args.fidelity != "cms":
        raise ValueError("--virtual-sensor: applies to --fidelity cms only")
    if args.fidelity == "cms":
        from .sim.cms import prepare, require_cms

        require_cms(machine)
        print("datagen: fidelity cms: the reduced casing from the cache (on first use it is computed, "
              "a few minutes)", file=sys.stderr, flush=True)
        prepare(machine, args.virtual_sensor)
    start = time.perf_counter()
    try:
        rec = simulate(machine, scenario, args.duration, args.seed,
                       Settings(fidelity=args.fidelity, virtual_sensor=args.virtual_sensor))
    except SimulationError as e:
        print(f"datagen: simulation failed: {e}", file=sys.stderr)
        return 1
    wall = time.perf_counter() - start
    try:
        write_recording(rec, args.out)
        if args.plot is not None:
            from .plot import plot_recording

            plot_recording(rec, args.plot)
    except OSError as e:
        print(f"datagen: cannot write: {e}", file=sys.stderr)
        return 1
    print(_summary(args, machine.name, rec, wall))
    return 0


def _check_output_file(path: Path, option: str, suffixes: set[str]) -> None:
    """``path`` may be written: a file name (not a folder) with one of ``suffixes``, in a folder that exists."""
    if not path.parent.is_dir():
        raise ValueError(f"{path}: the folder {path.parent} does not exist")
    if path.is_dir():
        raise ValueError(f"{option} {path}: a folder; give a file name")
    if path.suffix.lower() not in suffixes:
        shown = ", ".join(sorted(suffixes)) if len(suffixes) < 4 else "e.g. .png, .pdf, .svg"
        raise ValueError(f"{option} {path}: the extension gives the file's format and must be {shown}, "
                         f"not {repr(path.suffix) if path.suffix else 'none'}")


def _summary(args: argparse.Namespace, machine: str, rec, wall: float) -> str:
    from .diagnostics import rms

    sensors = ", ".join(f"{name} rms {rms(x):.4g} m/s²" for name, x in rec.accel.items())
    written = f"{args.out}" + (f" and {args.plot}" if args.plot else "")
    return (
        f"Simulated {rec.duration:g} s of {machine} ({rec.labels['fault_type']}, "
        f"{rec.labels['speed_hz']:g} Hz, {rec.labels['load_nm']:g} N·m, seed {rec.seed}, fidelity {args.fidelity}) "
        f"at fs {rec.fs:g} Hz "
        f"in {wall:.1f} s wall time; {len(rec.accel)} sensor(s): {sensors}. Wrote {written}."
    )


def _list_machines(args: argparse.Namespace) -> int:
    for name in list_presets():
        print(f"{name}\n    {load_machine(name).description}")
    return 0


def _show_machine(args: argparse.Namespace) -> int:
    rows = describe_machine(args.name)
    width = max(len(path) for path, *_ in rows)
    for path, value, unit, source in rows:
        text = f"{'null' if value is None else format(value, 'g'):>12}" if unit else f"{value!s:<12}"
        print(f"{path:<{width}}  {text} {unit:<10} {source}".rstrip())
    return 0


def _split_settings(settings: list[tuple[str, str]]) -> tuple[dict, dict]:
    """``--set`` pairs as fault fields and machine overrides."""
    fault, machine = {}, {}
    for key, value in settings:
        group, _, field = key.partition(".")
        if group == "fault" and field:
            fault[field] = value
        else:
            machine[key] = value
    return fault, machine


def _key_value(text: str) -> tuple[str, str]:
    key, sep, value = text.partition("=")
    if not sep or not key.strip():
        raise argparse.ArgumentTypeError(f"expected KEY=VALUE, got {text!r}")
    return key.strip(), value.strip()


def _positive_float(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not value > 0:
        raise argparse.ArgumentTypeError(f"must be > 0, got {text}")
    return value


def _int_at_least(low: int):
    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected an integer, got {text!r}") from None
        if value < low:
            raise argparse.ArgumentTypeError(f"must be >= {low}, got {text}")
        return value

    return parse


_non_negative_int = _int_at_least(0)
_positive_int = _int_at_least(1)


if __name__ == "__main__":
    sys.exit(main())
