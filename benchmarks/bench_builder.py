"""Throughput of ``datagen build`` on this machine (figures printed, nothing asserted).

    python benchmarks/bench_builder.py [--bench-total 480] [--small-total 48] [--skip-jobs1-bench] [--skip-dask]
                                       [--smoke]

Every build runs in a fresh Python process (fresh loky workers, as ``datagen build`` would), into a
temporary folder, after one warm-up build that fills the JIT cache. Prints, for ``manifests/quickstart.yaml``
(96 one-second 48 kHz recordings) and a copy of ``manifests/benchmark.yaml`` with ``total`` lowered
(``--bench-total``, default 480: about a minute on 2 cores):

* recordings per hour with ``--jobs 1`` (baseline) and ``--jobs 2`` (candidate), and the scaling 1 -> 2 jobs
  (goal >= 1.8x); the goal on 2 cores is >= 20,000 one-second 48 kHz recordings per hour;
* the benchmark copy built with ``--backend dask`` on a fresh LocalCluster of 2 single-threaded worker
  processes (started before the build, its start-up printed apart; the workers' environment without
  ``MALLOC_TRIM_THRESHOLD_``, see docs/scaling.md), beside loky with 2 jobs, and the scaling from loky's
  1 job to the cluster's 2 workers (goal >= 1.8x: N workers build N times faster);
* the peak RSS of each worker (VmHWM of the loky or Dask worker processes, read from /proc once the build is
  done, while the reusable executor or the cluster keeps them alive; for 1 job the build runs in the parent:
  its ru_maxrss),
  goal < 1 GB, and flat when the count grows 10x (``--small-total`` vs ``--bench-total``);
* the CPU seconds per recording (the build process's, from its start, and its workers'), which other
  processes on the machine skew far less than the wall time;
* the share of wall time spent outside simulate(): with 1 job, simulate() is wrapped in the build
  process and timed (goal < 5 %); with 2 jobs, 1 - (worker time inside tasks) / (wall x jobs), the idle
  share of the workers (tasks include writing their parts).

The wall time is that of ``runner.build`` (manifest validation, planning, the parallel run and the
index/card); the process wall (Python start-up and imports, about a second) is printed beside it.
"""
from __future__ import annotations

import argparse
import contextlib
import functools
import json
import os
import re
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
sys.path.insert(0, str(ROOT))

GB = 2**30
MB = 2**20


# ----------------------------------------------------------------------------------------- child side


def _vm_hwm(pid: int) -> int | None:
    """Peak resident set size of a process in bytes (VmHWM), None if gone."""
    try:
        text = Path(f"/proc/{pid}/status").read_text()
    except OSError:
        return None
    m = re.search(r"^VmHWM:\s+(\d+) kB", text, re.M)
    return int(m.group(1)) * 1024 if m else None


def _cpu_s(pid: int) -> float:
    """User and system CPU seconds of a process so far (0 if gone)."""
    try:
        fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    except OSError:
        return 0.0
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def _worker_pids() -> list[int]:
    """The loky worker processes under this one (the resource tracker excluded)."""
    try:
        import psutil

        procs = psutil.Process().children(recursive=True)
        return [p.pid for p in procs if "resource_tracker" not in " ".join(p.cmdline())]
    except ImportError:
        out = []
        for d in Path("/proc").iterdir():
            if d.name.isdigit():
                try:
                    stat = (d / "stat").read_text()
                    ppid = int(stat.rsplit(")", 1)[1].split()[1])
                    cmd = (d / "cmdline").read_bytes().decode(errors="replace")
                except (OSError, ValueError, IndexError):
                    continue
                if ppid == os.getpid() and "resource_tracker" not in cmd:
                    out.append(int(d.name))
        return out


@contextlib.contextmanager
def _dask_cluster(workers: int):
    """``(scheduler address, cluster start-up s, the workers' pids)`` of a fresh LocalCluster of ``workers``
    single-threaded worker processes (fresh workers, as loky's are: they import datagen and load the JIT
    cache in the build), the cluster ``datagen build --backend dask`` starts without ``--scheduler``
    (:func:`datagen.dataset.runner.local_dask_cluster`)."""
    from dask.distributed import Client

    from datagen.dataset.runner import local_dask_cluster

    t = time.perf_counter()
    with local_dask_cluster(workers) as cluster, Client(cluster) as client:
        yield cluster.scheduler_address, time.perf_counter() - t, lambda: list(client.run(os.getpid).values())


def child(manifest: str, out: str, jobs: int, instrument: bool, backend: str = "loky") -> dict:
    """One build in this process (with ``backend`` dask: on a LocalCluster of ``jobs`` workers); returns its
    figures."""
    from datagen.dataset import rows, runner

    inside = {"s": 0.0, "calls": 0}
    parts: dict[str, float] = {}
    if instrument:  # with 1 job joblib runs the tasks here, so these wrappers see every call

        def timed(module, name, key, count=False):
            real = getattr(module, name)

            def wrapper(*args, **kwargs):
                t = time.perf_counter()
                try:
                    return real(*args, **kwargs)
                finally:
                    dt = time.perf_counter() - t
                    parts[key] = parts.get(key, 0.0) + dt
                    if count:
                        inside["s"] += dt
                        inside["calls"] += 1

            setattr(module, name, wrapper)

        timed(rows, "simulate", "simulate()", count=True)
        timed(rows, "machine_for", "machine (load_machine per override set)")
        timed(rows.storage, "row_from_recording", "row assembly")
        timed(rows, "coloured_noise", "coloured noise")
        timed(runner, "load_manifest", "manifest validation")
        timed(runner, "plan", "plan")
        timed(runner.storage, "write_shard", "write_shard (a part: Parquet, zstd, sha256)")
        timed(runner, "join_parts", "join_parts (parts into shards)")
        timed(runner, "_finish", "index and card")
    local = (None, 0.0, _worker_pids if jobs > 1 else list)  # loky: the workers are children (none for 1 job)
    with _dask_cluster(jobs) if backend == "dask" else contextlib.nullcontext(local) as (scheduler, start_s, pids):
        t0 = time.perf_counter()
        summary = runner.build(manifest, out, jobs=jobs, backend=backend, scheduler=scheduler, progress=False)
        wall = time.perf_counter() - t0
        workers = {pid: _vm_hwm(pid) for pid in pids()}
        own = resource.getrusage(resource.RUSAGE_SELF)  # the build process (and a LocalCluster's scheduler)
        cpu = own.ru_utime + own.ru_stime + sum(_cpu_s(pid) for pid in workers)
    size = sum(p.stat().st_size for p in Path(out, "data").glob("*.parquet"))
    return {"wall_s": wall, "samples": summary.samples, "written": summary.written, "errors": summary.errors,
            "task_s": summary.simulate_s, "jobs": jobs, "simulate_s": inside["s"], "simulate_calls": inside["calls"],
            "cluster_start_s": start_s, "cpu_s": cpu, "parent_peak": own.ru_maxrss * 1024,
            "worker_peaks": [v for v in workers.values() if v], "bytes": size,
            "shards": len(list(Path(out, "data").glob("*.parquet"))), "parts": parts}


def cap_child(manifest: str, out: str, max_rows: int | None = None) -> dict:
    """Peak RSS of a worker task (``runner.run_part``) for a part at the size cap
    (``storage.ROW_GROUP_BYTES`` of float32 signals; at most ``max_rows`` rows), without simulating every
    row: one row is simulated and ``make_row`` then returns copies of it (distinct arrays, as real rows are)."""
    import numpy as np

    from datagen.dataset import rows, runner
    from datagen.dataset.manifest import load_manifest
    from datagen.dataset.sampling import sample

    m = load_manifest(manifest)
    schema_args = runner.shard_schema_args(m)
    per_part = max(int(runner.storage.ROW_GROUP_BYTES // (4 * schema_args["n_samples"] * (len(m.sensors) + 1))), 1)
    per_part = min(per_part, max_rows or per_part)
    spec = sample(m, 0)
    row = rows.make_row(spec, tuple(m.sensors), indicators=m.indicators)
    dtype = str(next(v.dtype for v in row.values() if isinstance(v, np.ndarray)))
    before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
    runner.make_row = lambda *args, **kwargs: {k: (v.copy() if isinstance(v, np.ndarray) else v) for k, v in row.items()}
    part = runner.Part("train-00000-of-00001.parquet", 0, (spec,) * per_part)
    runner.run_part(part, out, schema_args, False)
    size = Path(out, ".build", part.name).stat().st_size
    return {"rows": per_part, "dtype": dtype, "before": before, "bytes": size,
            "peak": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024}


# ----------------------------------------------------------------------------------------- parent side


@functools.cache  # the smoke run asks for the same builds under several names
def run(manifest: Path, jobs: int, instrument: bool = False, cap: bool = False, max_rows: int | None = None,
        backend: str = "loky") -> dict:
    with tempfile.TemporaryDirectory(prefix="bench_builder_") as tmp:
        cmd = [sys.executable, __file__, "--child", json.dumps(
            {"manifest": str(manifest), "out": f"{tmp}/ds", "jobs": jobs, "instrument": instrument, "cap": cap,
             "max_rows": max_rows, "backend": backend})]
        t = time.perf_counter()
        proc = subprocess.run(cmd, capture_output=True, text=True, env={**os.environ, "PYTHONPATH": str(ROOT)})
        process_wall = time.perf_counter() - t
    if proc.returncode != 0:
        raise RuntimeError(f"build of {manifest} failed:\n{proc.stderr[-3000:]}")
    result = json.loads(proc.stdout.strip().splitlines()[-1])
    result["process_wall_s"] = process_wall
    return result


def with_total(tmp: Path, total: int, duration_s: float | None = None) -> Path:
    """A copy of manifests/benchmark.yaml with ``total`` recordings (of ``duration_s`` if given)."""
    text = (ROOT / "manifests" / "benchmark.yaml").read_text()
    for key, value in (("total", total), ("duration_s", duration_s)):
        if value is not None:
            text, n = re.subn(rf"^( *){key}: *[\d.]+", rf"\g<1>{key}: {value}", text, flags=re.M)
            assert n == 1, f"manifests/benchmark.yaml: no '{key}:' line"
    path = tmp / f"benchmark_{total}.yaml"
    path.write_text(text)
    return path


def runner_min_parts() -> int:
    from datagen.dataset import runner

    return runner.MIN_PARTS_PER_SPLIT


def per_hour(r: dict) -> float:
    return r["written"] / r["wall_s"] * 3600


def worker_peak(r: dict) -> float:
    return max(r["worker_peaks"]) if r["worker_peaks"] else r["parent_peak"]


def idle(r: dict) -> float:
    """The workers' share of the wall time outside their tasks."""
    return 1 - r["task_s"] / (r["wall_s"] * r["jobs"])


def describe(name: str, r: dict) -> str:
    peaks = r["worker_peaks"] or [r["parent_peak"]]
    outside = (1 - r["simulate_s"] / r["wall_s"]) if r["simulate_calls"] else None
    return (f"  {name:<30} {r['jobs']:>4}  {r['written']:>5}  {r['shards']:>6}  {r['wall_s']:>7.1f}  "
            f"{r['process_wall_s']:>7.1f}  {per_hour(r):>9.0f}  "
            f"{'/'.join(f'{p / MB:.0f}' for p in peaks):>11}  {idle(r):>9.1%}  "
            f"{'-' if outside is None else format(outside, '.1%'):>9}  {r['cpu_s'] / r['written']:>9.3f}  "
            f"{r['bytes'] / MB:>7.1f}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--bench-total", type=int, default=480, help="recordings of the benchmark copy (default 480)")
    ap.add_argument("--small-total", type=int, default=48, help="the 10x smaller build for flat memory (default 48)")
    ap.add_argument("--skip-jobs1-bench", action="store_true", help="no 1-job build of the benchmark copy")
    ap.add_argument("--skip-cap", action="store_true", help="no memory figure for a part at the size cap")
    ap.add_argument("--skip-dask", action="store_true", help="no build of the benchmark copy on a Dask LocalCluster")
    ap.add_argument("--smoke", action="store_true", help="every build of 8 recordings of 0.05 s and a part of 4 "
                    "rows at the cap: a quick run of every measurement, figures meaningless")
    ap.add_argument("--child", help=argparse.SUPPRESS)
    a = ap.parse_args()
    if a.child:
        cfg = json.loads(a.child)
        if cfg.get("cap"):
            print(json.dumps(cap_child(cfg["manifest"], cfg["out"], cfg["max_rows"])))
        else:
            print(json.dumps(child(cfg["manifest"], cfg["out"], cfg["jobs"], cfg["instrument"], cfg["backend"])))
        return

    import joblib
    import numpy as np

    import datagen

    print(f"gearbox-datagen {datagen.__version__}, python {sys.version.split()[0]}, numpy {np.__version__}, "
          f"joblib {joblib.__version__}; {os.cpu_count()} cores ({len(os.sched_getaffinity(0))} usable); "
          f"load average {os.getloadavg()[0]:.2f} (other processes skew every figure: run on an idle machine)")
    smoke = {"duration_s": 0.05, "max_rows": 4} if a.smoke else {"duration_s": None, "max_rows": None}
    if a.smoke:
        a.bench_total = a.small_total = 8  # one per class
    with tempfile.TemporaryDirectory(prefix="bench_manifests_") as tmp:
        tmp = Path(tmp)
        small, large = (with_total(tmp, n, smoke["duration_s"]) for n in (a.small_total, a.bench_total))
        quick = large if a.smoke else ROOT / "manifests" / "quickstart.yaml"
        if not a.smoke:
            t = time.perf_counter()
            run(with_total(tmp, 8), 2)
            print(f"warm-up build (8 recordings, fills the JIT cache): {time.perf_counter() - t:.1f} s\n")

        rows = {}  # in the smoke run, the quickstart and both benchmark sizes are one manifest: three builds
        rows["quickstart, baseline"] = q1 = run(quick, 1, instrument=True)
        rows["quickstart, candidate"] = q2 = run(quick, 2)
        b1 = None
        if not a.skip_jobs1_bench:
            rows[f"benchmark[{a.bench_total}], baseline"] = b1 = run(large, 1, instrument=True)
        rows[f"benchmark[{a.bench_total}], candidate"] = b2 = run(large, 2)
        d2 = None
        if not a.skip_dask:
            rows[f"benchmark[{a.bench_total}], dask"] = d2 = run(large, 2, backend="dask")
        rows[f"benchmark[{a.small_total}], candidate"] = s2 = run(small, 2)
        cap = None if a.skip_cap else run(large, 1, cap=True, max_rows=smoke["max_rows"])

    print("baseline = --jobs 1, candidate = --jobs 2, dask = --backend dask on a LocalCluster of 2 single-threaded "
          "worker processes; wall = runner.build, process = the whole command")
    print(f"  {'build':<30} {'jobs':>4}  {'recs':>5}  {'shards':>6}  {'wall s':>7}  {'process':>7}  "
          f"{'recs/hour':>9}  {'peak MB/wkr':>11}  {'idle wkrs':>9}  {'outside':>9}  {'CPU s/rec':>9}  {'MB out':>7}")
    for name, r in rows.items():
        print(describe(name, r))

    def line(label, value, goal, ok):
        print(f"  {label:<58} {value:>16}   goal {goal:<16} {'met' if ok else 'NOT met'}")

    print("\nsummary")
    for name, one, two in (("quickstart", q1, q2), (f"benchmark[{a.bench_total}]", b1, b2)):
        rate = per_hour(two)
        line(f"{name}: recordings per hour on 2 jobs", f"{rate:,.0f}", ">= 20,000", rate >= 20000)
        if one is not None:
            s = per_hour(two) / per_hour(one)
            line(f"{name}: scaling 1 -> 2 jobs", f"{s:.2f}x", ">= 1.8x", s >= 1.8)
            outside = 1 - one["simulate_s"] / one["wall_s"]
            line(f"{name}: wall time outside simulate(), 1 job", f"{outside:.1%}", "< 5 %", outside < 0.05)
        line(f"{name}: workers idle (outside tasks), 2 jobs", f"{idle(two):.1%}", "< 5 %", idle(two) < 0.05)
    if d2 is not None:
        name = f"benchmark[{a.bench_total}]"
        r = per_hour(d2) / per_hour(b2)
        line(f"{name}: dask, 2 workers vs loky, 2 jobs", f"{r:.2f}x", "~1x (>= 0.95x)", r >= 0.95)
        c = (d2["cpu_s"] / d2["written"]) / (b2["cpu_s"] / b2["written"])
        line(f"{name}: CPU per recording, dask vs loky, 2 jobs", f"{c:.2f}x", "~1x (<= 1.05x)", c <= 1.05)
        if b1 is not None:
            s = per_hour(d2) / per_hour(b1)
            line(f"{name}: scaling loky 1 job -> dask 2 workers", f"{s:.2f}x", ">= 1.8x", s >= 1.8)
        line(f"{name}: dask workers idle (outside tasks)", f"{idle(d2):.1%}", "< 5 %", idle(d2) < 0.05)
        print(f"    (the LocalCluster started in {d2['cluster_start_s']:.1f} s, before the build and not in its wall)")
    peak_large, peak_small = worker_peak(b2), worker_peak(s2)
    line(f"peak RSS per worker, benchmark[{a.bench_total}], 2 jobs", f"{peak_large / MB:.0f} MB", "< 1 GB",
         peak_large < GB)
    growth = peak_large / peak_small
    line(f"peak per worker {a.bench_total} vs {a.small_total} recordings (10x)",
         f"{peak_small / MB:.0f} -> {peak_large / MB:.0f} MB ({growth:.2f}x)", "flat (~1x)", growth < 1.25)
    if cap is not None:
        line(f"peak RSS, one worker writing a part at the cap ({cap['rows']} rows)", f"{cap['peak'] / MB:.0f} MB",
             "< 1 GB", cap["peak"] < GB)
        print(f"    (make_row gives {cap['dtype']} signals; {cap['before'] / MB:.0f} MB after simulating one row; "
              f"parts reach the cap when a split has {cap['rows'] * runner_min_parts()} recordings)")
    if b1 is not None:
        line(f"peak RSS, 1 job (the build process), benchmark[{a.bench_total}]", f"{b1['parent_peak'] / MB:.0f} MB",
             "< 1 GB", b1["parent_peak"] < GB)
    print(f"\nload average at the end {os.getloadavg()[0]:.2f}")
    for name, r in rows.items():
        if r.get("parts"):
            print(f"\nwhere the time goes, {name} (1 job, wall {r['wall_s']:.1f} s; nested calls overlap)")
            for key, v in sorted(r["parts"].items(), key=lambda kv: -kv[1]):
                print(f"  {key:<42} {v:>7.2f} s  {v / r['wall_s']:>6.1%}")


if __name__ == "__main__":
    main()
