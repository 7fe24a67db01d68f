"""``datagen build``: run a plan in parallel with joblib (local processes or a Dask cluster) and write
its shards, resumably and reproducibly.

* Shards and their parts are fixed by the manifest alone, never by the job count, so the dataset is the
  same bit for bit whatever the backend, the number of jobs or the order. A split's shards hold about
  ``storage.SHARD_BYTES`` of signals each (one at least); a shard is a run of parts, each at most
  ``storage.ROW_GROUP_BYTES`` of signals and at least ``MIN_PARTS_PER_SPLIT`` in a split that has the
  recordings, so that small datasets keep their parallelism in few files.
* A task is one part: the worker simulates its rows and writes them as a one-row-group file in
  ``.build/`` (under a temporary name, then renamed), returning only a small summary; at most
  ``2 * jobs`` tasks are in flight, so memory stays flat however large the dataset. When every part of
  a shard is there, this process joins them, row group after row group, into the shard.
* Resume: a part or shard file that exists is complete (the rename is atomic); its summary lies beside
  it in ``.build/``. Rerunning the same command completes an interrupted build.
* A sample whose simulation fails goes to ``errors.jsonl`` with its parameters and seed; the build
  goes on (``fail_fast`` stops it). So does a recording of a fault class whose ``fault_visibility``
  is below the manifest's ``min_fault_visibility`` (its label is not visible in its signal).
* At the end, the fault classes whose median ``fault_visibility`` is below ``VISIBILITY_WARNING``
  are reported (:attr:`BuildSummary.warnings`).
"""
from __future__ import annotations

import dataclasses
import json
import math
import contextlib
import os
import signal
import sys
import threading
import time
from dataclasses import dataclass

import joblib
import numpy as np

from .. import memory
from ..progress import progress as bar_of
from ..sim.simulate import SimulationError
from . import storage
from .manifest import load_manifest, manifest_from_dict
from .rows import indicator_columns, make_row
from .sampling import manifest_hash, plan, sample
from .spec import SampleSpec

VISIBILITY_WARNING = 0.01  # median fault_visibility of a fault class below which the build warns
MIN_PARTS_PER_SPLIT = 8  # tasks of a split with that many recordings: parallelism and progress granularity


class BuildError(RuntimeError):
    """The build stopped: a sample failed with fail_fast, or the backend is unknown (exit 1)."""


class OutputError(ValueError):
    """``out`` holds something this build may not write into (a file, another dataset, other files, the
    finished dataset itself): bad input, like an invalid manifest."""


class FaultNotVisible(ValueError):
    """A fault recording whose ``fault_visibility`` is below the manifest's ``min_fault_visibility``."""


@dataclass(frozen=True)
class Part:
    """One task: consecutive recordings of a shard, simulated by one worker and written as one row group."""

    shard: str  # the shard's file name
    index: int  # the part's position in its shard
    specs: tuple[SampleSpec, ...]

    @property
    def name(self) -> str:
        """The part's file name in ``.build/``."""
        return f"{self.shard}.part-{self.index:05d}.parquet"


@dataclass(frozen=True)
class Shard:
    split: str
    index: int
    count: int
    parts: tuple[Part, ...]

    @property
    def name(self) -> str:
        return f"{self.split}-{self.index:05d}-of-{self.count:05d}.parquet"


@dataclass
class BuildSummary:
    out: str
    samples: int
    written: int
    kept: int  # recordings (failed ones included) kept from an earlier run of the same build
    errors: int
    wall_s: float
    simulate_s: float  # worker time spent in tasks (simulation and writing)
    jobs: int
    warnings: tuple[str, ...] = ()  # fault classes whose labels the signals hardly show

    def __str__(self) -> str:
        rate = self.written / self.wall_s if self.wall_s > 0 else 0.0
        busy = self.simulate_s / (self.wall_s * self.jobs) if self.wall_s > 0 else 0.0
        return (f"{self.samples} recordings in {self.out}: {self.written} simulated now in {self.wall_s:.1f} s "
                f"({rate:.2f}/s, {rate * 3600:.0f} per hour on {self.jobs} job(s), workers busy {busy:.0%}), "
                f"{self.kept} recording(s) kept from an earlier run, {self.errors} failed sample(s)"
                + (" (see errors.jsonl)" if self.errors else ""))


def shards_for(manifest, specs: list[SampleSpec]) -> list[Shard]:
    """Shards per split in sample order, and their parts: about ``storage.SHARD_BYTES`` of float32 signals
    per shard (at least one shard per split), parts of at most ``storage.ROW_GROUP_BYTES`` (so a worker's
    memory is bounded whatever the dataset size) and at least ``MIN_PARTS_PER_SPLIT`` per split when the
    split has that many recordings; the parts are shared out evenly between a split's shards."""
    row_bytes = 4 * _n_samples(manifest) * (len(manifest.sensors) + 1)
    per_part = max(int(storage.ROW_GROUP_BYTES // row_bytes), 1)
    out = []
    for split in dict.fromkeys(s.split for s in specs):
        rows = [s for s in specs if s.split == split]
        size = max(1, min(per_part, math.ceil(len(rows) / MIN_PARTS_PER_SPLIT)))
        parts = [tuple(rows[i:i + size]) for i in range(0, len(rows), size)]
        n = min(len(parts), max(1, math.ceil(len(rows) * row_bytes / storage.SHARD_BYTES)))
        for i in range(n):
            name = Shard(split, i, n, ()).name
            mine = parts[i * len(parts) // n:(i + 1) * len(parts) // n]
            out.append(Shard(split, i, n, tuple(Part(name, k, p) for k, p in enumerate(mine))))
    return out


def run_part(part: Part, out: str, schema_args: dict, fail_fast: bool, min_visibility: float | None = None) -> dict:
    """Worker task: simulate the part's rows, write them to ``.build/``, return its summary (no signals)."""
    t0 = time.perf_counter()
    rows, errors = [], []
    for spec in part.specs:
        try:
            row = make_row(spec, schema_args["sensors"], indicators=bool(schema_args["extra_columns"]))
            require_visible(spec, row["fault_visibility"], min_visibility)
            rows.append(_float32_signals(row, schema_args["sensors"]))
        except (SimulationError, RuntimeError, ValueError, ArithmeticError) as e:
            # RuntimeError: also the static equilibrium that does not converge (bearing_statics)
            if fail_fast:
                raise BuildError(f"sample {spec.sample_id} failed: {e}") from e
            errors.append({"sample_id": spec.sample_id, "index": spec.index, "seed": [spec.seed, spec.index],
                           "error": f"{type(e).__name__}: {e}",
                           "label_name": spec.label_name, "machine": spec.machine,
                           "machine_overrides": spec.machine_overrides,
                           "scenario": json.loads(json.dumps(dataclasses.asdict(spec.scenario), default=str))})
    storage.write_shard(f"{out}/.build/{part.name}", rows, storage.row_schema(**schema_args),
                        row_group_rows=max(1, len(rows)))
    summary = {"shard": part.shard, "part": part.name, "rows": len(rows), "labels": [r["label"] for r in rows],
               "fault_visibility": [r["fault_visibility"] for r in rows], "errors": errors}
    storage.write_text(f"{out}/.build/{part.name}.json", json.dumps(summary, sort_keys=True))
    summary["seconds"] = time.perf_counter() - t0
    return summary


def join_parts(shard: Shard, out: str, schema) -> None:
    """Write the shard from its parts in ``.build/`` (one row group each, in order) and its summary beside
    them, then delete the parts."""
    parts = [f"{out}/.build/{p.name}" for p in shard.parts]
    storage.write_row_groups(f"{out}/data/{shard.name}", (storage.read_shard(p) for p in parts), schema)
    summaries = [json.loads(storage.read_text(f"{p}.json")) for p in parts]
    summary = {"shard": shard.name, "split": shard.split, "rows": sum(s["rows"] for s in summaries),
               **{k: [v for s in summaries for v in s[k]] for k in ("labels", "fault_visibility", "errors")}}
    storage.write_text(f"{out}/.build/{shard.name}.json", json.dumps(summary, sort_keys=True))
    for p in parts:
        storage.remove_tree(p)
        storage.remove_tree(f"{p}.json")


def require_visible(spec: SampleSpec, visibility: float, minimum: float | None) -> None:
    """Raise :class:`FaultNotVisible` when ``spec`` is a fault recording and ``visibility`` (NaN:
    unknown) is not at least ``minimum``; nothing without a minimum or for a healthy recording."""
    if minimum is None or not spec.scenario.faults or visibility >= minimum:
        return
    seen = "unknown (the simulator did not report it)" if math.isnan(visibility) else f"{visibility:.3g}"
    raise FaultNotVisible(f"fault_visibility {seen} is below min_fault_visibility {minimum:g}: "
                          "the label is not visible in the signal")


def visibility_warnings(manifest, summaries: list[dict]) -> list[str]:
    """One line per fault class whose median ``fault_visibility`` is below ``VISIBILITY_WARNING``, and
    one naming the fault classes whose visibility is unknown (NaN)."""
    values: dict[int, list[float]] = {c.label: [] for c in manifest.classes if c.faults}
    for s in summaries:
        for label, v in zip(s["labels"], s.get("fault_visibility", [])):
            if label in values:
                values[label].append(v)
    names = manifest.label_names
    out, unknown = [], []
    for label, vs in values.items():
        known = [v for v in vs if not math.isnan(v)]
        if not known:
            unknown += [names[label]] if vs else []
        elif (median := float(np.median(known))) < VISIBILITY_WARNING:
            out.append(f"class {names[label]}: median fault_visibility {median:.3f} — the label is not visible "
                       "in the signal")
    if unknown:
        out.append(f"class{'es' * (len(unknown) > 1)} {', '.join(unknown)}: fault_visibility unknown (the "
                   "simulator did not report it) — the labels are not checked")
    return out


def _float32_signals(row: dict, sensors) -> dict:
    """The row's signals as float32 at once (the shard stores float32, and the writer casts alike), so
    that a worker accumulating a shard's rows holds half the bytes."""
    for name in storage.signal_columns(list(sensors)):
        v = row.get(name)
        if isinstance(v, np.ndarray) and v.dtype != np.float32:
            with np.errstate(over="ignore"):  # an overflow to Inf is refused by the writer as before
                row[name] = v.astype(np.float32)
    return row


def build(manifest_path: str, out: str | None = None, jobs: int | None = None, backend: str = "loky",
          scheduler: str | None = None, overwrite: bool = False, fail_fast: bool = False,
          progress: bool = True) -> BuildSummary:
    """Validate the manifest, then build (or complete) its dataset at ``out`` (default: its ``output``).
    A build whose tasks would not fit in memory is refused (ValueError) before anything is written."""
    manifest = load_manifest(manifest_path)
    out = str(out or manifest.output).rstrip("/")
    digest = manifest_hash(manifest)
    specs = plan(manifest)
    shards = shards_for(manifest, specs)
    n_jobs = jobs or joblib.cpu_count()
    with _backend(backend, scheduler, n_jobs) as pool:
        check_memory(manifest, shards, *pool.memory(n_jobs))
        _prepare_output(out, digest, overwrite)
        storage.write_text(f"{out}/{storage.BUILD_MANIFEST}", os.path.abspath(manifest_path))
        storage.remove_temporaries(out)
        return _run(manifest, out, digest, specs, shards, n_jobs, fail_fast, progress)


@contextlib.contextmanager
def _interrupt_between_results():
    """A Ctrl-C (SIGINT) noted and raised as KeyboardInterrupt by the caller between two results, not
    inside joblib's result retrieval, where it can be lost under load (joblib/loky#477); a list that is
    non-empty once interrupted. Outside the main thread (no signal handlers there) it stays empty."""
    interrupted: list[int] = []
    if threading.current_thread() is not threading.main_thread():
        yield interrupted
        return
    previous = signal.signal(signal.SIGINT, lambda *_: interrupted.append(1))
    try:
        yield interrupted
    finally:
        signal.signal(signal.SIGINT, previous)
    if interrupted:
        raise KeyboardInterrupt


def _run(manifest, out, digest, specs, shards, n_jobs, fail_fast, progress) -> BuildSummary:
    """The parts not written yet, in parallel; each shard joined once its parts are there; the index."""
    schema_args = shard_schema_args(manifest)
    schema = storage.row_schema(**schema_args)
    # done: the file and its summary (a kill between the two renames leaves a file without summary)
    built = set(storage.listdir(f"{out}/.build"))
    written = set(storage.listdir(f"{out}/data"))
    todo = [s for s in shards if not (s.name in written and f"{s.name}.json" in built)]
    waiting = {s.name: {p.name for p in s.parts if not {p.name, f"{p.name}.json"} <= built} for s in todo}
    parts = [p for s in todo for p in s.parts if p.name in waiting[s.name]]
    if manifest.fidelity == "cms" and parts:
        _prepare_cms(manifest, progress)
    t0 = time.perf_counter()
    results = []
    by_name = {s.name: s for s in todo}
    for s in todo:
        if not waiting[s.name]:  # every part written by an earlier run
            join_parts(s, out, schema)
    with bar_of(total=sum(len(p.specs) for p in parts), enabled=progress) as bar:
        tasks = (joblib.delayed(run_part)(p, out, schema_args, fail_fast, manifest.min_fault_visibility)
                 for p in parts)
        # batch_size=1: joblib's automatic batching would pull batch_size * n_jobs tasks at once when the
        # parts are quick, beyond the 2 * n_jobs in flight
        runner = joblib.Parallel(n_jobs=n_jobs, return_as="generator_unordered", pre_dispatch="2*n_jobs",
                                 batch_size=1)
        with _interrupt_between_results() as interrupted:
            for r in runner(tasks):
                if interrupted:
                    raise KeyboardInterrupt
                results.append(r)
                bar.update(len(r["labels"]) + len(r["errors"]))
                waiting[r["shard"]].discard(r["part"])
                if not waiting[r["shard"]]:
                    join_parts(by_name[r["shard"]], out, schema)
    wall = time.perf_counter() - t0
    summaries = [json.loads(storage.read_text(f"{out}/.build/{s.name}.json")) for s in shards]
    _finish(out, manifest, digest, shards, summaries)
    return BuildSummary(out, len(specs), sum(len(r["labels"]) for r in results),
                        len(specs) - sum(len(p.specs) for p in parts), sum(len(s["errors"]) for s in summaries),
                        wall, sum(r["seconds"] for r in results), n_jobs,
                        tuple(visibility_warnings(manifest, summaries)))


def check_memory(manifest, shards: list[Shard], slots: int, available: float | None, where: str) -> None:
    """Refuse (ValueError naming ``signal.duration_s``) a build whose tasks at once need more memory than
    ``available`` (``where``: to whom): ``slots`` tasks in parallel, each simulating one recording
    (:func:`datagen.memory.recording_bytes`) beside the float32 rows of its part."""
    if available is None:
        return
    row = 4 * _n_samples(manifest) * (len(manifest.sensors) + 1)
    part = max(len(p.specs) for s in shards for p in s.parts) * row
    task = memory.recording_bytes(len(manifest.sensors), manifest.signal_fs, manifest.duration_s) + part
    at_once = min(slots, sum(len(s.parts) for s in shards))
    if at_once * task > available:
        fix = "use fewer --jobs" if task <= available else "shorten signal.duration_s"
        raise ValueError(f"signal.duration_s: {manifest.duration_s:g} s recordings need about "
                         f"{at_once * task / memory.GIB:.1f} GiB of memory for {at_once} task(s) at once "
                         f"({task / memory.GIB:.1f} GiB each: one recording simulated and its part of a shard), "
                         f"{available / memory.GIB:.1f} GiB are available {where}; {fix}")


def shard_schema_args(manifest) -> dict:
    """The :func:`~datagen.dataset.storage.row_schema` arguments of the manifest's shards (what
    :func:`run_part` takes)."""
    return {"n_samples": _n_samples(manifest), "sensors": tuple(manifest.sensors),
            "extra_columns": indicator_columns(manifest), "label_names": tuple(manifest.label_names)}


def _n_samples(manifest) -> int:
    return round(manifest.signal.duration_s * manifest.signal_fs)


def _prepare_output(out: str, digest: str, overwrite: bool) -> None:
    """Refuse an ``out`` that holds anything but this manifest's unfinished build (:class:`OutputError`),
    unless ``overwrite`` (a file is always refused); then mark it as this manifest's build."""
    marker = f"{out}/{storage.BUILD_MARKER}"
    index = f"{out}/dataset.json"
    if storage.is_file(out):
        raise OutputError(f"{out}: a file, not a folder; --out names the dataset's folder")
    if storage.exists(index) or storage.exists(marker):
        built = storage.read_text(marker).strip() if storage.exists(marker) else _built_from(index)
        if built != digest and not overwrite:
            made = f"built from another manifest (sha256 {built[:12]}...)" if built else "not built from a manifest"
            raise OutputError(f"{out} holds a dataset {made}; use --overwrite to replace it or --out to build elsewhere")
        if built == digest and not overwrite and not storage.exists(marker):  # complete: nothing to resume
            raise OutputError(f"{out} already holds the complete dataset of this manifest; use --overwrite "
                              f"to rebuild it or --out to build elsewhere")
        if built != digest or (overwrite and storage.exists(index)):
            storage.remove_tree(out)
    elif storage.exists(out) and storage.listdir(out) and not overwrite:
        raise OutputError(f"{out} exists and is not a dataset of this manifest; use --overwrite or another --out")
    elif overwrite and storage.exists(out):
        storage.remove_tree(out)
    storage.write_text(marker, digest)


def _built_from(index: str) -> str | None:
    """The manifest sha256 in a ``dataset.json`` (None: not a build's, e.g. ``datagen import``'s, or unreadable)."""
    try:
        info = json.loads(storage.read_text(index))
    except ValueError:
        return None
    return info.get("manifest_sha256") if isinstance(info, dict) else None


def _finish(out, manifest, digest, shards, summaries) -> None:
    """errors.jsonl, dataset.json and the card, from the shard summaries; nothing time-dependent, so
    that an interrupted and resumed build ends byte-identical to an uninterrupted one."""
    errors = sorted((e for s in summaries for e in s["errors"]), key=lambda e: e["index"])
    if errors:
        storage.write_text(f"{out}/errors.jsonl", "".join(json.dumps(e, sort_keys=True) + "\n" for e in errors))
    names = list(manifest.label_names)
    counts: dict[str, dict[str, int]] = {}
    for s in summaries:
        split = counts.setdefault(s["split"], {n: 0 for n in names})
        for label in s["labels"]:
            split[names[label]] += 1
    schema = storage.row_schema(**shard_schema_args(manifest))
    info = manifest.to_dict()
    storage.write_index(out, info, names, schema, counts, [f"data/{s.name}" for s in shards],
                        manifest_sha256=digest, n_errors=len(errors))
    storage.write_card(out, info, names, schema, counts, n_errors=len(errors))
    storage.remove_tree(f"{out}/.build")


# distributed's nannies give their workers MALLOC_TRIM_THRESHOLD_=65536, which costs a recording 13x the
# page faults (docs/scaling.md); None leaves it unset
DASK_WORKER_CONFIG = {"distributed.nanny.pre-spawn-environ.MALLOC_TRIM_THRESHOLD_": None}


def local_dask_cluster(n_workers: int):
    """A Dask LocalCluster of ``n_workers`` single-threaded worker processes (the compiled loop holds the
    GIL), started with :data:`DASK_WORKER_CONFIG`: what ``datagen build --backend dask`` uses without
    ``--scheduler``."""
    import dask
    from dask.distributed import LocalCluster

    with dask.config.set(DASK_WORKER_CONFIG):
        return LocalCluster(n_workers=n_workers, threads_per_worker=1, processes=True, dashboard_address=None)


class _backend:
    """joblib backend context: processes on this machine, or a Dask cluster at ``scheduler``; without one,
    a local cluster of ``n_jobs`` single-threaded worker processes (the compiled loop holds the GIL)."""

    def __init__(self, name: str, scheduler: str | None, n_jobs: int = 1):
        if name not in ("loky", "dask"):
            raise BuildError(f"--backend: {name!r} is not loky or dask")
        self.name, self.scheduler, self.n_jobs = name, scheduler, n_jobs
        self.client = self.cluster = self.config = None

    def __enter__(self):
        if self.name == "dask":
            from dask.distributed import Client

            if self.scheduler is None:
                self.cluster = local_dask_cluster(self.n_jobs)
            self.client = Client(self.scheduler or self.cluster)
            self.config = joblib.parallel_config(backend="dask")
            self.config.__enter__()
        return self

    def memory(self, n_jobs: int) -> tuple[int, float | None, str]:
        """``(tasks at once, bytes available to them, to whom)``: loky's jobs share this machine's memory;
        a Dask task has the smallest worker's memory limit shared by its threads (None: no limit)."""
        if self.client is None:
            return n_jobs, memory.available_bytes(), "on this machine"
        workers = self.client.scheduler_info()["workers"].values()
        limits = [w["memory_limit"] / max(1, w["nthreads"]) for w in workers if w.get("memory_limit")]
        return 1, (min(limits) if limits else None), "to a task of the smallest Dask worker"

    def __exit__(self, *exc):
        if self.config is not None:
            self.config.__exit__(*exc)
        if self.client is not None:
            self.client.close()
        if self.cluster is not None:
            self.cluster.close()
        return False


def _prepare_cms(manifest, progress: bool) -> None:
    """The reduced casing (and the full casing's modes for the impulse response) computed here, once,
    rather than by the first worker of each process while the others wait behind its lock."""
    from ..sim.cms import prepare

    t = time.perf_counter()
    if progress:
        print("fidelity cms: the reduced casing from the cache, or computed and cached (minutes, first use only)",
              file=sys.stderr, flush=True)
    prepare(manifest.nominal_machine, manifest.virtual_sensor)
    if progress:
        print(f"fidelity cms: ready in {time.perf_counter() - t:.1f} s", file=sys.stderr, flush=True)


def verify(out: str, n_resimulate: int = 3, seed: int = 0, progress: bool = True) -> list[str]:
    """Problems found: the checksums of every shard; then, for a dataset built from a manifest
    (:func:`resimulates`), ``n_resimulate`` random rows simulated again and compared bit for bit with the
    stored ones. :class:`~datagen.dataset.storage.DatasetError` for a path that is not a dataset with a
    ``dataset.json``. ``progress``: bars over the shards hashed and the rows simulated again."""
    ds = storage.open_dataset(out, checksums=False)  # the checksums are checked below, all of them
    if not ds.info:
        raise storage.DatasetError(f"{out}: no dataset.json, so nothing to check the shards against")
    problems = storage.verify_checksums(out, progress)
    if not resimulates(ds.info):
        return problems
    manifest = manifest_from_dict(ds.info["manifest"])
    try:  # a corrupt shard is a problem to report, not a crash
        ids = ds.to_table(columns=["sample_id"]).column("sample_id").to_pylist()
    except OSError as e:
        return problems + [str(e)]
    chosen = np.random.default_rng(seed).choice(len(ids), size=min(n_resimulate, len(ids)), replace=False)
    with bar_of(sorted(chosen), desc="simulated again", enabled=progress) as bar:
        for i in bar:
            try:
                stored = ds.row(ids[i])
            except OSError as e:  # CorruptShardError names the shard
                problems.append(f"{ids[i]}: {e}")
                continue
            fresh = make_row(sample(manifest, stored["index"]), tuple(manifest.sensors), indicators=manifest.indicators)
            for col, value in fresh.items():
                same = np.array_equal(stored[col], np.asarray(value, dtype=np.float32)) if isinstance(value, np.ndarray) \
                    else stored[col] == value or _both_nan(stored[col], value)
                if not same:
                    problems.append(f"{ids[i]}: column {col} differs from a new simulation")
    return problems


def resimulates(info: dict) -> bool:
    """Whether :func:`verify` simulates rows again of the dataset of ``info`` (its ``dataset.json``): one
    built from a manifest, not, e.g., measured recordings from ``datagen import``."""
    return "manifest_sha256" in info


def _both_nan(a, b) -> bool:
    return isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b)
