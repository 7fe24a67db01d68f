"""``datagen build`` end to end on tiny manifests (tests/data/): bit-identical datasets whatever the job
count, backend (loky or a real Dask cluster) or interruption (SIGKILL, Ctrl-C), overwrite rules, failed
samples, invalid manifests, verify/inspect, the loaders, and the bound on tasks in flight."""
from __future__ import annotations

import json
import os
import re
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import joblib
import numpy as np
import pyarrow.parquet as pq
import pytest

from datagen.cli import main
from datagen import progress
from datagen.dataset import runner, storage
from datagen.dataset.manifest import load_manifest
from datagen.dataset.sampling import plan
from optional import require

DATA = Path(__file__).parent / "data"
TINY = DATA / "tiny_rig.yaml"  # bearing rig, 3 classes x 3 recordings of 0.1 s: 2 shards, 9 parts
SLOW = DATA / "tiny_slow.yaml"  # gearbox, 16 half-second recordings: 2 shards, 16 parts of one row
HELD = Path(__file__).with_name("held_build.py")  # datagen with the build's parts held after the first two
FAILING = DATA / "tiny_failing.yaml"  # bearing rig, 8 recordings, 5 of them too stiff to integrate
DATAGEN = [str(Path(sys.executable).with_name("datagen"))]
if not Path(DATAGEN[0]).exists():
    DATAGEN = [sys.executable, "-m", "datagen.cli"]

pytestmark = pytest.mark.timeout(300)


def files(root: Path) -> dict[str, bytes]:
    """Every file under ``root`` (hidden ones included) -> its bytes."""
    return {str(p.relative_to(root)): p.read_bytes() for p in sorted(root.rglob("*")) if p.is_file()}


def assert_same_files(a: Path, b: Path) -> None:
    fa, fb = files(a), files(b)
    assert sorted(fa) == sorted(fb)
    different = [name for name in fa if fa[name] != fb[name]]
    assert not different, f"files differ: {different}"


def datagen(capsys, *argv) -> tuple[int, str, str]:
    """``datagen ARGV`` in this process: (exit code, stdout, stderr)."""
    capsys.readouterr()
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


def build(capsys, manifest, out, *options) -> tuple[int, str, str]:
    return datagen(capsys, "build", manifest, "--out", out, "--quiet", *options)


@pytest.fixture(scope="module")
def reference(tmp_path_factory) -> Path:
    """The tiny manifest built once with two jobs (loky): the dataset every other build must equal."""
    out = tmp_path_factory.mktemp("reference") / "tiny"
    runner.build(str(TINY), str(out), jobs=2, progress=False)
    return out


# ------------------------------------------------------------------------------------- determinism


def test_same_bytes_whatever_the_job_count_and_between_runs(capsys, tmp_path, reference):
    for name, jobs in (("one", 1), ("two", 2)):
        code, out, err = build(capsys, TINY, tmp_path / name, "--jobs", jobs)
        assert code == 0, err
        assert "9 recordings" in out and "0 failed" in out
    names = set(files(reference))
    assert {"README.md", "dataset.json"} <= names
    assert sorted(n for n in names if n.startswith("data/")) == [
        "data/test-00000-of-00001.parquet", "data/train-00000-of-00001.parquet"]  # one shard per split
    groups = {s: pq.ParquetFile(reference / "data" / f"{s}-00000-of-00001.parquet").metadata.num_row_groups
              for s in ("train", "test")}
    assert groups == {"train": 6, "test": 3}  # a row group per part, the unit of work of the build    assert_same_files(tmp_path / "one", reference)
    assert_same_files(tmp_path / "two", reference)


def test_same_bytes_with_failed_samples_and_errors_jsonl(capsys, tmp_path):
    for name, jobs in (("one", 1), ("two", 2)):
        code, _, err = build(capsys, FAILING, tmp_path / name, "--jobs", jobs)
        assert code == 0, err
    assert (tmp_path / "one" / "errors.jsonl").exists()
    assert_same_files(tmp_path / "one", tmp_path / "two")


def test_dask_cluster_gives_the_same_bytes(capsys, tmp_path, reference):
    distributed = require("dask.distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster:
        code, out, err = build(capsys, TINY, tmp_path / "dask", "--jobs", 2, "--backend", "dask",
                               "--scheduler", cluster.scheduler_address)
        assert code == 0, err
        with distributed.Client(cluster.scheduler_address) as client:
            assert len(client.scheduler_info()["workers"]) == 2
    assert_same_files(tmp_path / "dask", reference)


def test_dask_without_a_scheduler_starts_single_threaded_workers_without_the_malloc_trim_threshold():
    """``--backend dask`` alone: ``--jobs`` local worker processes of one thread each (the compiled loop holds
    the GIL), started without the nannies' MALLOC_TRIM_THRESHOLD_ (docs/scaling.md); closed afterwards."""
    require("dask.distributed")
    code = ("import json, os\nfrom datagen.dataset import runner\nwith runner._backend('dask', None, 2) as pool:\n"
            "    threads = [w['nthreads'] for w in pool.client.scheduler_info()['workers'].values()]\n"
            "    trim = list(pool.client.run(lambda: os.environ.get('MALLOC_TRIM_THRESHOLD_')).values())\n"
            "print(json.dumps([threads, trim, pool.cluster.status.name]))")
    env = {k: v for k, v in os.environ.items() if k != "MALLOC_TRIM_THRESHOLD_"}  # as a fresh `datagen build` starts
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120, env=env)
    assert done.returncode == 0, done.stderr[-2000:]
    assert json.loads(done.stdout.splitlines()[-1]) == [[1, 1], [None, None], "closed"]


def test_a_dask_worker_too_small_for_a_task_is_refused_before_anything_is_written(capsys, tmp_path):
    """The memory check on a Dask cluster: a task gets its worker's memory limit over the worker's threads.
    One worker of 800 MiB with two threads leaves 400 MiB a task, below the model alone
    (``memory.MODEL_BYTES``, 512 MiB): refused, naming the Dask worker, and nothing written."""
    distributed = require("dask.distributed")
    with distributed.LocalCluster(n_workers=1, threads_per_worker=2, processes=True, memory_limit="800MiB",
                                  dashboard_address=None) as cluster:
        code, _, err = build(capsys, TINY, tmp_path / "ds", "--backend", "dask", "--scheduler", cluster.scheduler_address)
    assert code == 2 and err.count("\n") == 1, err
    assert "0.4 GiB are available to a task of the smallest Dask worker; shorten signal.duration_s" in err
    assert not (tmp_path / "ds").exists()


# ------------------------------------------------------------------------------------- interruption


@pytest.fixture(scope="module")
def slow_reference(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("slow") / "uninterrupted"
    runner.build(str(SLOW), str(out), jobs=2, progress=False)
    return out


def held(out: Path) -> tuple[Path, dict]:
    """The release file of a held build into ``out`` (tests/held_build.py) and the environment that
    holds it: the file's name, and the folder of held_build on the path, for the workers."""
    release = out.parent / f"{out.name}.release" / "go"
    release.parent.mkdir(parents=True)
    return release, {"DATAGEN_TEST_RELEASE": str(release),
                     "PYTHONPATH": os.pathsep.join([str(HELD.parent), os.environ.get("PYTHONPATH", "")])}


def start_and_interrupt(out: Path, sig: int) -> subprocess.CompletedProcess:
    """Start ``datagen build`` as its own process group with every part after the first two held
    (tests/held_build.py), send ``sig`` to the group (the terminal's Ctrl-C or a kill of every process of
    the build) once those two are written, then release the held parts; returns the finished process.
    The build cannot end, nor write another part, before the signal, whatever the load."""
    release, env = held(out)
    cmd = [sys.executable, str(HELD), "build", str(SLOW), "--out", str(out), "--jobs", "2", "--quiet"]
    proc = subprocess.Popen(cmd, start_new_session=True, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            env={**os.environ, **env})
    try:
        wait_for_parts(proc, out, 2)
        assert proc.poll() is None, f"the build ended before it could be interrupted: {proc.communicate()}"
        assert len(done_parts(out)) == 2  # the others are held
        os.killpg(proc.pid, sig)
        release.touch()
        # a Ctrl-C that reaches the main process inside joblib's result retrieval can be lost under
        # heavy load (joblib/loky#477, joblib#181): press it again, as a user would
        for _ in range(40):
            try:
                stdout, stderr = proc.communicate(timeout=0.5)
                break
            except subprocess.TimeoutExpired:
                os.killpg(proc.pid, sig)
        else:
            stdout, stderr = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
    time.sleep(0.2)  # let killed workers go
    return subprocess.CompletedProcess(cmd, proc.returncode, stdout, stderr)


def rerun(out: Path) -> subprocess.CompletedProcess:
    cmd = [*DATAGEN, "build", str(SLOW), "--out", str(out), "--jobs", "2", "--quiet"]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=300)


def wait_for_parts(proc: subprocess.Popen, out: Path, count: int) -> None:
    """Until the build ``proc`` has completed ``count`` parts or ended (no clock: the module's pytest
    timeout bounds a build that hangs)."""
    while proc.poll() is None and len(done_parts(out)) < count:
        time.sleep(0.02)


def done_parts(out: Path) -> list[str]:
    """The parts of an interrupted build that are complete: their file and its summary in .build/."""
    return sorted(p.name for p in (out / ".build").glob("*.part-*.parquet") if p.with_name(p.name + ".json").exists())


def test_a_dask_worker_killed_mid_build_and_the_build_still_completes_byte_identical(tmp_path, slow_reference):
    """A LocalCluster of two worker processes and a held build (tests/held_build.py): once two parts are
    written and each worker holds its next one, one worker is killed with SIGKILL, the nanny starts
    another, the parts are released: the scheduler gives the lost task to a worker again and the dataset
    equals the undisturbed one."""
    distributed = require("dask.distributed")
    out = tmp_path / "dask-killed"
    release, env = held(out)
    os.environ.update(env)  # for the workers, started now
    try:
        with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                      dashboard_address=None) as cluster, distributed.Client(cluster.scheduler_address) as client:
            pids = client.run(os.getpid)
            cmd = [sys.executable, str(HELD), "build", str(SLOW), "--out", str(out), "--jobs", "2", "--quiet",
                   "--backend", "dask", "--scheduler", cluster.scheduler_address]
            proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
            try:
                wait_for_parts(proc, out, 2)
                assert proc.poll() is None, f"the build ended before a worker could be killed: {proc.communicate()}"
                assert len(done_parts(out)) == 2  # each worker holds its next part
                killed = next(iter(pids.values()))
                os.kill(killed, signal.SIGKILL)
                while not restarted(client, killed):
                    time.sleep(0.05)  # the nanny starts another worker in its place
                release.touch()
                stdout, stderr = proc.communicate(timeout=240)
            finally:
                if proc.poll() is None:
                    proc.kill()
                    proc.wait()
    finally:
        for key in env:
            os.environ.pop(key)
    assert proc.returncode == 0, stderr
    assert "16 recordings" in stdout and "0 failed" in stdout
    assert_no_leftovers(out)
    assert_same_files(out, slow_reference)


def restarted(client, killed: int) -> bool:
    """Whether the cluster has two workers again, none of them the process ``killed``."""
    try:
        pids = list(client.run(os.getpid).values())
    except OSError:  # the scheduler still broadcasts to the dead worker (CommClosedError)
        return False
    return len(pids) == 2 and killed not in pids


def assert_no_leftovers(out: Path) -> None:
    left = [str(p.relative_to(out)) for p in out.rglob("*") if p.name.endswith(".tmp") or ".build" in p.parts]
    assert not left, f"temporary files left: {left}"


def test_resume_after_sigkill_is_byte_identical(tmp_path, slow_reference):
    out = tmp_path / "killed"
    killed = start_and_interrupt(out, signal.SIGKILL)
    assert killed.returncode == -signal.SIGKILL
    done = done_parts(out)
    assert 2 <= len(done) < 16 and not (out / "dataset.json").exists()
    # what a writer killed mid-write leaves (SIGKILL skips its cleanup): hidden temporaries, and a part
    # renamed into place whose summary was not yet written
    (out / ".build" / f".{done[-1]}.0123456789abcdef.tmp").write_bytes(b"PAR1 half a part")
    (out / "data").mkdir(exist_ok=True)  # no shard joined yet
    (out / "data" / ".train-00000-of-00001.parquet.0123456789abcdef.tmp").write_bytes(b"PAR1 half a shard")
    (out / ".dataset.json.0123456789abcdef.tmp").write_text("{")
    (out / ".build" / f"{done[0]}.json").unlink()
    result = rerun(out)
    assert result.returncode == 0, result.stderr
    kept = int(re.search(r"(\d+) recording\(s\) kept from an earlier run", result.stdout).group(1))
    assert kept == len(done) - 1  # one recording per part; the part without its summary was simulated again
    assert_no_leftovers(out)
    assert_same_files(out, slow_reference)


def test_resume_after_ctrl_c_is_byte_identical(tmp_path, slow_reference):
    out = tmp_path / "interrupted"
    stopped = start_and_interrupt(out, signal.SIGINT)
    assert stopped.returncode != 0
    assert not (out / "dataset.json").exists()
    assert not list(out.rglob("*.tmp"))  # the writers clean up after KeyboardInterrupt
    result = rerun(out)
    assert result.returncode == 0, result.stderr
    assert_no_leftovers(out)
    assert_same_files(out, slow_reference)


# ------------------------------------------------------------------------------------- overwrite


def test_overwrite_rules(capsys, tmp_path, reference):
    out = tmp_path / "ds"
    shutil.copytree(reference, out)
    before = files(out)

    code, _, err = build(capsys, TINY, out)  # complete, same manifest
    assert code == 2 and "--overwrite" in err and "Traceback" not in err
    assert files(out) == before

    other = tmp_path / "other.yaml"
    other.write_text(TINY.read_text().replace("seed: 7", "seed: 8"))
    code, _, err = build(capsys, other, out)
    assert code == 2 and "another manifest" in err and "--overwrite" in err
    assert files(out) == before

    code, _, err = build(capsys, other, out, "--overwrite")
    assert code == 0, err
    index = json.loads((out / "dataset.json").read_text())
    assert index["manifest_sha256"] == runner.manifest_hash(load_manifest(str(other)))
    assert storage.verify_checksums(out) == []  # no stale shard of the old dataset
    assert files(out) != before

    code, _, err = build(capsys, TINY, out, "--overwrite")
    assert code == 0, err
    assert_same_files(out, reference)

    stranger = tmp_path / "not_a_dataset"
    stranger.mkdir()
    (stranger / "notes.txt").write_text("mine")
    code, _, err = build(capsys, TINY, stranger)
    assert code == 2 and "--overwrite" in err
    assert files(stranger) == {"notes.txt": b"mine"}


# ------------------------------------------------------------------------------------- failures


def test_failed_samples_are_recorded_and_the_build_goes_on(capsys, tmp_path):
    out = tmp_path / "ds"
    code, stdout, err = build(capsys, FAILING, out, "--jobs", 2)
    assert code == 0, err
    specs = plan(load_manifest(str(FAILING)))
    stiff = [s for s in specs if s.machine_overrides["bearings.de.hertz_constant"] > 1e12]
    assert 0 < len(stiff) < len(specs)
    assert f"{len(stiff)} failed sample(s)" in stdout

    errors = [json.loads(line) for line in (out / "errors.jsonl").read_text().splitlines()]
    assert [e["sample_id"] for e in errors] == [s.sample_id for s in stiff]
    for e, s in zip(errors, stiff):
        assert e["seed"] == [s.seed, s.index] and e["index"] == s.index
        assert e["machine_overrides"]["bearings.de.hertz_constant"] == 1e22
        assert e["scenario"]["speed"]["speed_hz"] == 29.0 and e["label_name"] == s.label_name
        assert "SimulationError" in e["error"] and "above max_internal_hz" in e["error"]

    index = json.loads((out / "dataset.json").read_text())
    assert index["n_errors"] == len(stiff)
    assert sum(v["rows"] for v in index["splits"].values()) == len(specs) - len(stiff)
    assert f"{len(stiff)} sample(s) failed" in (out / "README.md").read_text()
    ds = storage.open_dataset(out)
    stored = ds.to_table(columns=["sample_id"])["sample_id"].to_pylist()
    assert sorted(stored) == sorted(s.sample_id for s in specs if s not in stiff)
    for column in ("accel", "tacho"):
        assert np.isfinite(ds.to_numpy(column)).all()


def test_a_statics_failure_is_a_failed_sample_too(capsys, tmp_path):
    """A Hertz constant so large that the static equilibrium does not converge (a RuntimeError before
    any integration): recorded like a divergence, not a crash of the build."""
    manifest = tmp_path / "statics.yaml"
    manifest.write_text(FAILING.read_text().replace("1.0e22", "1.0e300"))
    code, stdout, err = build(capsys, manifest, tmp_path / "ds", "--jobs", 1)
    assert code == 0, err
    errors = [json.loads(line) for line in (tmp_path / "ds" / "errors.jsonl").read_text().splitlines()]
    assert errors and all(e["error"].startswith("RuntimeError: bearing_statics") for e in errors)


def test_fail_fast_stops_with_exit_1(capsys, tmp_path):
    code, _, err = build(capsys, FAILING, tmp_path / "ds", "--jobs", 2, "--fail-fast")
    assert code == 1
    assert "build failed" in err and "failed: integration step" in err and "Traceback" not in err
    assert not (tmp_path / "ds" / "dataset.json").exists()


INVALID = """\
schema_version: 1
name: broken
seed: 1
machine: {preset: bearing_rig}
signal: {duration_s: 0.1, fs_out: 48000}
samples_per_class: 2
clases: []
classes:
  - {name: healthy, type: healthy}
  - {name: outer, type: bearing_outer_race, bearing: de, size_mm: 40}
operating_conditions: {speed_hz: -3}
"""


@pytest.mark.parametrize("command", ["validate", "build"])
def test_invalid_manifest_exits_2_and_writes_nothing(capsys, tmp_path, command):
    manifest = tmp_path / "broken.yaml"
    manifest.write_text(INVALID)
    out = tmp_path / "out"
    args = [command, manifest] + (["--out", out, "--quiet"] if command == "build" else [])
    cwd = os.getcwd()
    os.chdir(tmp_path)  # the default output (datasets/broken) would land here
    try:
        code, _, err = datagen(capsys, *args)
    finally:
        os.chdir(cwd)
    assert code == 2
    for field in ("clases", "classes[1]", "speed_hz"):
        assert field in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["broken.yaml"]


# ------------------------------------------------------------------------------------- verify, inspect


def corrupt_one_byte(shard: Path) -> None:
    """Flip a byte inside the first data page of the ``accel`` column."""
    meta = pq.ParquetFile(shard).metadata.row_group(0)
    column = next(meta.column(i) for i in range(meta.num_columns) if meta.column(i).path_in_schema.startswith("accel"))
    data = bytearray(shard.read_bytes())
    data[column.data_page_offset + column.total_compressed_size // 2] ^= 0x01
    shard.write_bytes(bytes(data))


def test_verify(capsys, tmp_path, reference, monkeypatch):
    monkeypatch.setattr(progress, "DELAY_S", 0)  # the bars show at once
    out = tmp_path / "ds"
    shutil.copytree(reference, out)
    code, stdout, err = datagen(capsys, "verify", out)
    assert code == 0 and "intact" in stdout
    assert "checksums" in err and "simulated again" in err  # the progress bars
    code, _, err = datagen(capsys, "verify", out, "--quiet")
    assert code == 0 and err == ""

    shard = sorted((out / "data").glob("train-*.parquet"))[0]
    corrupt_one_byte(shard)
    for n in (3, 9):  # 9: every row re-simulated, the corrupt one included
        code, stdout, err = datagen(capsys, "verify", out, "--resimulate", n)
        assert code == 1, err
        assert f"modified: data/{shard.name}" in stdout
        assert "Traceback" not in err


def test_inspect_prints_the_class_by_split_table(capsys, reference):
    code, stdout, _ = datagen(capsys, "inspect", reference)
    assert code == 0
    rows = {}
    for line in stdout.splitlines():  # the table comes first; the class names recur in the ranges below
        if line.strip():
            rows.setdefault(line.split()[0], line.split()[1:])
    assert rows["class"] == ["train", "test", "total"]
    for name in ("healthy", "inner_race", "outer_race"):
        assert rows[name] == ["2", "1", "3"]
    assert rows["total"] == ["6", "3", "9"]


# ------------------------------------------------------------------------------------- loaders


def test_loaders(reference):
    from training.data import WindowDataset

    ds = storage.open_dataset(reference)
    x = ds.to_numpy("accel")
    assert x.shape == (9, 4800) and x.dtype == np.float32
    assert ds.to_numpy("accel", split="test").shape == (3, 4800)
    windows = WindowDataset(reference, "train", window=1024)
    assert len(windows) == 6 * 4  # 4800 // 1024 windows in each of 6 recordings
    sample, label = windows[0]
    assert tuple(sample.shape) == (1, 1024) and label in (0, 1, 2)
    assert len(WindowDataset(reference, "train", window=1024, hop=512)) == 6 * ((4800 - 1024) // 512 + 1)


def test_hf_load_dataset_has_a_validation_split(tmp_path, monkeypatch):
    """A manifest naming the split by its alias ``val`` builds Hugging Face's ``validation``."""
    monkeypatch.setenv("HF_HUB_OFFLINE", "1")
    monkeypatch.setenv("HF_DATASETS_OFFLINE", "1")
    datasets = require("datasets")
    manifest = tmp_path / "three.yaml"
    manifest.write_text(TINY.read_text().replace("fractions: {train: 0.67, test: 0.33}",
                                                 "fractions: {train: 0.34, val: 0.33, test: 0.33}"))
    runner.build(str(manifest), str(tmp_path / "ds"), jobs=1, progress=False)
    info = json.loads((tmp_path / "ds" / "dataset.json").read_text())
    assert list(info["splits"]) == ["train", "validation", "test"]
    assert (tmp_path / "ds" / "data" / "validation-00000-of-00001.parquet").exists()
    dd = datasets.load_dataset(str(tmp_path / "ds"), cache_dir=str(tmp_path / "cache"))
    assert list(dd) == ["train", "validation", "test"]
    validation = dd["validation"].with_format("numpy")[:]
    assert validation["accel"].shape == (3, 4800) and set(validation["split"]) == {"validation"}


def test_shards_are_sized_by_bytes_and_tasks_by_row_group(monkeypatch):
    m = load_manifest(str(TINY))
    specs = plan(m)
    row = 4 * 4800 * (len(m.sensors) + 1)  # float32 signals of a recording
    monkeypatch.setattr(runner.storage, "SHARD_BYTES", 2 * row)  # two recordings a shard
    shards = runner.shards_for(m, specs)
    assert [s.name for s in shards] == [f"train-{i:05d}-of-00003.parquet" for i in range(3)] + [
        f"test-{i:05d}-of-00002.parquet" for i in range(2)]
    assert [[len(p.specs) for p in s.parts] for s in shards] == [[1, 1], [1, 1], [1, 1], [1], [1, 1]]
    for split in ("train", "test"):  # every recording once, in plan order
        assert [x for s in shards if s.split == split for p in s.parts for x in p.specs] == [
            x for x in specs if x.split == split]
    monkeypatch.setattr(runner, "MIN_PARTS_PER_SPLIT", 1)
    monkeypatch.setattr(runner.storage, "ROW_GROUP_BYTES", 2 * row)  # a part holds two recordings at most
    monkeypatch.setattr(runner.storage, "SHARD_BYTES", 100 * row)
    assert [[len(p.specs) for p in s.parts] for s in runner.shards_for(m, specs)] == [[2, 2, 2], [2, 1]]


def test_several_shards_a_split_are_the_same_bytes_whatever_the_job_count(tmp_path, monkeypatch):
    m = load_manifest(str(TINY))
    monkeypatch.setattr(runner.storage, "SHARD_BYTES", 2 * 4 * 4800 * (len(m.sensors) + 1))
    for jobs in (1, 2):
        runner.build(str(TINY), str(tmp_path / str(jobs)), jobs=jobs, progress=False)
    assert_same_files(tmp_path / "1", tmp_path / "2")
    ds = storage.open_dataset(tmp_path / "1")
    assert [len(ds.shards(s)) for s in ds.splits] == [3, 2] and ds.num_rows() == 9
    for split in ds.splits:  # the recordings of a split in plan order across its shards
        assert ds.to_table(split, ["sample_id"])["sample_id"].to_pylist() == [
            x.sample_id for x in plan(m) if x.split == split]


# ------------------------------------------------------------------------------------- memory


def test_at_most_two_tasks_per_job_in_flight(tmp_path, monkeypatch):
    """36 quick parts (under joblib's 0.2 s, when its automatic batching would hand many to each
    worker at once) on two loky workers, every part held until released (tests/held_build.py): while
    none can finish, the tasks taken from the runner's task generator never exceed 2 * jobs dispatched
    plus the jobs - 1 that joblib takes ahead of dispatching, whatever the size of the dataset; released,
    the build completes."""
    import functools
    import threading

    import held_build

    jobs = 2
    manifest = tmp_path / "many.yaml"
    manifest.write_text(TINY.read_text().replace("samples_per_class: 3", "samples_per_class: 12"))
    monkeypatch.setattr(runner, "MIN_PARTS_PER_SPLIT", 100)  # 36 parts of one recording
    release = tmp_path / "held" / "go"
    release.parent.mkdir()
    monkeypatch.setattr(runner, "run_part", functools.partial(held_build.held_run_part, release=str(release), free=0))
    taken, real_delayed = [], joblib.delayed

    def counting_delayed(function):
        make = real_delayed(function)

        def task(*args, **kwargs):
            taken.append(1)
            return make(*args, **kwargs)

        return task

    monkeypatch.setattr(runner.joblib, "delayed", counting_delayed)
    result = {}
    build_thread = threading.Thread(target=lambda: result.update(
        summary=runner.build(str(manifest), str(tmp_path / "ds"), jobs=jobs, progress=False)))
    build_thread.start()
    try:
        held = lambda: len(list(release.parent.glob("ticket-*")))  # noqa: E731, parts a worker has started
        while held() < jobs and build_thread.is_alive():
            time.sleep(0.01)
        time.sleep(1.0)  # while nothing can finish, joblib has taken all it will take
        in_flight = len(taken)
    finally:
        release.touch()
        build_thread.join(timeout=240)
    print("tasks taken while every part is held:", in_flight)
    assert jobs <= in_flight <= 2 * jobs + jobs - 1, in_flight
    assert result["summary"].written == 36 and len(taken) == 36


# ------------------------------------------------------------------------------- absolute background, checks


def fake_simulate(signal, checks):
    """A stand-in for the simulator (which does not fill ``Recording.checks`` yet): ``signal(t, scenario)``
    on every sensor, the labels of the real one, and ``checks(scenario)``."""
    from datagen.sim.recording import Recording
    from datagen.sim.simulate import labels

    def simulate(machine, scenario, duration_s, seed, settings=None):
        fs = machine.operating.fs_out
        t = np.arange(round(duration_s * fs)) / fs
        return Recording(fs=fs, accel={name: signal(t, scenario) for name in machine.sensors}, tacho=np.zeros(len(t)),
                         labels=labels(machine, scenario), params={}, seed=0, checks=checks(scenario))
    return simulate


def tiny_spec(noise: dict, index: int = 0):
    from datagen.dataset.manifest import manifest_from_dict
    from datagen.dataset.sampling import sample

    d = load_manifest(str(TINY)).raw | {"noise": noise}
    return sample(manifest_from_dict(d, base_dir=DATA), index)


def test_line_harmonics_are_in_the_row_at_the_drawn_frequency(monkeypatch):
    from datagen.dataset import rows

    monkeypatch.setattr(rows, "simulate", fake_simulate(lambda t, s: np.zeros_like(t), lambda s: {}))
    spec = tiny_spec({"line": {"frequency_hz": {"choice": [50, 60]}, "harmonics": 3, "amplitude": 0.01}}, 1)
    row = rows.make_row(spec)
    x = row["accel"]
    spectrum = np.abs(np.fft.rfft(x)) * 2 / len(x)
    f = np.fft.rfftfreq(len(x), 1 / row["fs_hz"])  # 10 Hz bins: the tones fall on bins
    peaks = sorted(np.argsort(spectrum)[-3:])
    f0 = spec.noise.line[0].frequency_hz
    assert f0 in (50.0, 60.0)
    assert list(f[peaks]) == [f0, 2 * f0, 3 * f0]
    np.testing.assert_allclose(spectrum[peaks], [0.01, 0.005, 0.01 / 3], rtol=1e-3)


def test_shaft_orders_follow_the_recording_speed(monkeypatch):
    from datagen.dataset import rows

    monkeypatch.setattr(rows, "simulate", fake_simulate(lambda t, s: np.zeros_like(t), lambda s: {}))
    spec = tiny_spec({"shaft_orders": {"orders": [2], "amplitude": 0.05}}, 2)
    x = rows.make_row(spec)["accel"]
    t = np.arange(len(x)) / 48000.0
    w = 2 * np.pi * 2 * spec.scenario.speed.speed_hz * t
    c, s = 2 * np.mean(x * np.cos(w)), 2 * np.mean(x * np.sin(w))  # Fourier coefficient at 2 x speed
    assert abs(np.hypot(c, s) - 0.05) < 2e-3


@pytest.mark.parametrize("level", [0.05, 0.5, 1.27, 5.0])  # SNR about +28, +8, 0 and -12 dB
def test_snr_db_column_is_the_closed_form(monkeypatch, level):
    """A sine of amplitude A under gain g, a white background of rms L and the sensor's floor F (the bearing
    rig's 1e-3 m/s^2): 10 log10(g^2 A^2 / 2 / (L^2 + g^2 F^2)), the simulator's signal_rms S for A / sqrt 2
    when it gives one (its clean signal then holds the floor); at SNRs on both sides of 0 dB, where a
    power taken for an amplitude or a sign error would show."""
    from datagen.dataset import rows

    a, gain, floor = 2.0, 0.9, 3e-3
    sine = lambda t, s: a * np.sin(2 * np.pi * 1000 * t)  # noqa: E731
    monkeypatch.setattr(rows, "simulate", fake_simulate(sine, lambda s: {}))
    spec = tiny_spec({"gain": gain, "coloured": {"level": level, "exponent": 0.0}})
    assert rows.machine_for(spec).sensors["de_accel"].noise_floor == floor
    row = rows.make_row(spec)
    expected = 10 * np.log10(gain**2 * a**2 / 2 / (level**2 + gain**2 * floor**2))
    assert row["snr_db"] == pytest.approx(expected, abs=1e-5)  # stored from float32 signals
    assert np.isnan(row["fault_visibility"])

    s = 1.25
    with_floor = lambda t, _: sine(t, _) + floor * np.random.default_rng(0).standard_normal(len(t))  # noqa: E731
    monkeypatch.setattr(rows, "simulate", fake_simulate(with_floor, lambda _: {"signal_rms": s}))
    row = rows.make_row(spec)
    assert row["snr_db"] == pytest.approx(10 * np.log10(gain**2 * s**2 / (level**2 + gain**2 * floor**2)), abs=1e-5)


def visibility_by_class(s):
    """fault_visibility of the fake simulator: 0 healthy, 1e-3 outer race, 0.5 inner race."""
    kind = s.faults[0].type if s.faults else "healthy"
    return {"fault_visibility": {"healthy": 0.0, "bearing_outer_race": 1e-3, "bearing_inner_race": 0.5}[kind]}


def test_a_class_below_min_fault_visibility_goes_to_errors_jsonl(capsys, tmp_path, monkeypatch):
    from datagen.dataset import rows

    monkeypatch.setattr(rows, "simulate", fake_simulate(lambda t, s: np.sin(2 * np.pi * 100 * t), visibility_by_class))
    manifest = tmp_path / "tiny.yaml"
    manifest.write_text(TINY.read_text() + "min_fault_visibility: 0.01\n")
    code, stdout, err = build(capsys, manifest, tmp_path / "ds", "--jobs", 1)
    assert code == 0, err
    assert "3 failed sample(s)" in stdout
    errors = [json.loads(line) for line in (tmp_path / "ds" / "errors.jsonl").read_text().splitlines()]
    assert [e["label_name"] for e in errors] == ["outer_race"] * 3
    assert all(e["error"] == "FaultNotVisible: fault_visibility 0.001 is below min_fault_visibility 0.01: the "
                             "label is not visible in the signal" for e in errors)
    t = storage.open_dataset(tmp_path / "ds").to_table(columns=["label_name", "fault_visibility", "snr_db"])
    assert sorted(set(t["label_name"].to_pylist())) == ["healthy", "inner_race"]
    assert sorted(set(t["fault_visibility"].to_pylist())) == [0.0, 0.5]
    assert np.isfinite(t["snr_db"].to_numpy()).all()
    assert "median fault_visibility" not in err  # healthy is not a fault class; inner_race is visible


def test_the_build_warns_of_classes_whose_label_is_not_visible(capsys, tmp_path, monkeypatch):
    from datagen.dataset import rows

    monkeypatch.setattr(rows, "simulate", fake_simulate(lambda t, s: np.sin(2 * np.pi * 100 * t), visibility_by_class))
    code, stdout, err = build(capsys, TINY, tmp_path / "ds", "--jobs", 1)
    assert code == 0 and "0 failed" in stdout
    assert err.splitlines() == ["datagen: warning: class outer_race: median fault_visibility 0.001 — the label is "
                                "not visible in the signal"]
    assert runner.verify(str(tmp_path / "ds"), n_resimulate=9) == []  # NaN-free here; the columns compare equal


def test_visibility_is_stored_and_verifies_and_unknown_is_reported(capsys, reference):
    """The simulator's self-check is stored (0 for healthy, positive for the faults), verify compares
    it equal on re-simulation; a simulator without checks gives NaN, reported as unchecked."""
    t = storage.open_dataset(reference).to_table(columns=["label_name", "fault_visibility", "snr_db"]).to_pandas()
    assert (t.fault_visibility[t.label_name == "healthy"] == 0).all()
    assert (t.fault_visibility[t.label_name != "healthy"] > 0.01).all() and np.isfinite(t.snr_db).all()
    assert runner.verify(str(reference), n_resimulate=2) == []
    names = [c.name for c in load_manifest(str(TINY)).classes if c.faults]
    summaries = [{"labels": [1, 2], "fault_visibility": [float("nan")] * 2}]
    assert runner.visibility_warnings(load_manifest(str(TINY)), summaries) == [
        f"classes {', '.join(names)}: fault_visibility unknown (the simulator did not report it) — the labels are "
        "not checked"]
