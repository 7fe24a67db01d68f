"""Dataset storage: schema, shards (atomic, deterministic, NaN refused), card and index, checksums, the
reader, and round trips through pyarrow, pandas, polars and Hugging Face `datasets` (synthetic rows)."""
import json
import os

import numpy as np
import pyarrow as pa
import pyarrow.compute as pc
import pyarrow.parquet as pq
import pytest

from datagen.dataset import storage
from datagen.dataset.spec import SampleSpec
from datagen.dataset.storage import CorruptShardError, open_dataset, row_schema, shard_name, write_shard
from datagen.sim.recording import Recording
from optional import require

NAMES = ["healthy", "bearing_inner_race", "bearing_outer_race"]
SENSORS = ["casing_above_output_de", "x"]
N = 256
MANIFEST = {"name": "tiny", "version": 3, "seed": 11, "description": "A tiny synthetic test dataset."}


def make_row(i: int, split: str, n: int = N, seed: int = 0) -> dict:
    rng = np.random.default_rng([seed, i])
    label = i % len(NAMES)
    healthy = label == 0
    return {
        "sample_id": f"tiny-{i:05d}", "index": i, "split": split, "label": label, "label_name": NAMES[label],
        "fault_type": NAMES[label], "fault_component": None if healthy else "output_de/row0",
        "fault_extent": "none" if healthy else "localized", "fault_size_mm": 0.0 if healthy else 0.5 + 0.1 * i,
        "fault_depth_mm": 0.0 if healthy else 0.1, "fault_severity": 0.0 if healthy else 0.01 * i,
        "speed_hz": 10.0 + i, "load_nm": 20.0 + 2 * i, "fs_hz": 48e3, "seed": 11, "run_id": "none", "step": 0,
        "params": {"machine": {"name": "unsw_spur_gearbox"}, "i": i},
        "accel": rng.normal(size=n), "accel_x": rng.normal(size=n).astype(np.float32),
        "tacho": (np.arange(n) % 64 < 2).astype(float),
    }


LAYOUT = {"train": [range(0, 7), range(7, 14)], "validation": [range(14, 18)], "test": [range(18, 24)]}


def build(out, layout=LAYOUT, row_group_rows=2, n=N, metadata=True, schema=None) -> dict:
    schema = schema or row_schema(n, SENSORS, label_names=NAMES)
    rows = {}
    for split, parts in layout.items():
        for k, part in enumerate(parts):
            chunk = [make_row(i, split, n) for i in part]
            rows.update({r["sample_id"]: r for r in chunk})
            write_shard(f"{out}/{shard_name(split, k, len(parts))}", chunk, schema, row_group_rows=row_group_rows)
    if metadata:
        storage.write_metadata(out, MANIFEST, NAMES, schema, summary={"failed": 0, "samples": len(rows)})
    return rows


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    out = tmp_path_factory.mktemp("ds") / "tiny"
    return out, build(out)


def files(folder) -> list[str]:
    return sorted(os.path.relpath(os.path.join(d, f), folder) for d, _, fs in os.walk(folder) for f in fs)


# ------------------------------------------------------------------------------------------------ schema, rows


def test_schema_columns_and_types():
    s = row_schema(N, SENSORS)
    for name in ["sample_id", "split", "label_name", "fault_type", "fault_component", "fault_extent", "run_id", "params"]:
        assert s.field(name).type == pa.string(), name
    for name in ["label", "seed", "step", "index"]:
        assert s.field(name).type == pa.int64(), name
    for name in ["fault_size_mm", "fault_depth_mm", "fault_severity", "speed_hz", "load_nm", "fs_hz"]:
        assert s.field(name).type == pa.float64(), name
    for name in ["accel", "accel_x", "tacho"]:
        assert s.field(name).type == pa.list_(pa.float32(), N), name
    assert storage.schema_sensors(s) == SENSORS
    assert row_schema(None, ["a"]).field("accel").type == pa.list_(pa.float32())
    assert row_schema(N, ["a"]).names[-2:] == ["accel", "tacho"]
    extra = row_schema(N, ["a"], extra_columns={"ind_fm4": pa.float64(), "bearing_id": pa.string()})
    assert extra.field("ind_fm4").type == pa.float64() and "bearing_id" in extra.names
    with pytest.raises(ValueError, match="duplicate"):
        row_schema(N, ["a"], extra_columns={"label": pa.int64()})
    with pytest.raises(ValueError):
        shard_name("held-out", 0, 1)  # '-' would break the data/<split>-* globs
    assert shard_name("train", 3, 12) == "data/train-00003-of-00012.parquet"


def test_row_from_recording(tmp_path):
    n = 128
    rec = Recording(fs=48e3, accel={"a": np.ones(n), "b": np.zeros(n)}, tacho=np.zeros(n),
                    labels={k: v for k, v in make_row(1, "train").items() if k in storage.LABELS},
                    params={"duration_s": n / 48e3}, seed=5)
    spec = SampleSpec(index=4, sample_id="q-00004", split="test", label=1, label_name=NAMES[1], machine="m")
    row = storage.row_from_recording(spec, rec)
    assert row["accel"] is rec.accel["a"] and row["accel_b"] is rec.accel["b"] and row["index"] == 4
    path = tmp_path / "x.parquet"
    write_shard(path, [row], row_schema(n, ["a", "b"]))
    t = pq.read_table(path)
    assert t["sample_id"][0].as_py() == "q-00004" and t["split"][0].as_py() == "test"
    assert json.loads(t["params"][0].as_py()) == rec.params


def test_categorical_none_and_defaults(tmp_path):
    r = make_row(0, "train")
    del r["run_id"], r["step"]
    path = tmp_path / "x.parquet"
    write_shard(path, [r], row_schema(N, SENSORS))
    t = pq.read_table(path)
    assert t["fault_component"][0].as_py() == "none" and t["run_id"][0].as_py() == "none" and t["step"][0].as_py() == 0
    assert all(t[c].null_count == 0 for c in t.column_names)


@pytest.mark.parametrize("column, value, match", [
    ("accel", "nan", r"tiny-00003.*accel.*nan"),
    ("tacho", "inf", r"tiny-00003.*tacho"),
    ("accel_x", 1e39, r"tiny-00003.*accel_x"),  # overflows float32
    ("speed_hz", float("nan"), r"tiny-00003.*speed_hz"),
    ("load_nm", float("-inf"), r"tiny-00003.*load_nm"),
    ("params", {"k": float("nan")}, r"tiny-00003.*params"),
])
def test_nan_and_inf_refused(tmp_path, column, value, match):
    rows = [make_row(i, "train") for i in range(5)]
    if isinstance(value, str) or (column.startswith(("accel", "tacho")) and isinstance(value, float)):
        x = np.array(rows[3][column], dtype=np.float64)
        x[17] = float(value)
        value = x
    rows[3][column] = value
    with pytest.raises(ValueError, match=match):
        write_shard(tmp_path / "out" / "data" / "train-00000-of-00001.parquet", rows, row_schema(N, SENSORS))
    assert not (tmp_path / "out").exists()  # nothing touched the filesystem


@pytest.mark.parametrize("edit, match", [
    (lambda r: r.pop("speed_hz"), r"tiny-00001: missing speed_hz"),
    (lambda r: r.update(speedhz=3.0), r"tiny-00001: unknown speedhz"),
    (lambda r: r.update(accel=np.zeros(N - 1)), r"tiny-00001, column accel: signal of shape \(255,\)"),
    (lambda r: r.update(load_nm=None), r"tiny-00001, column load_nm: null"),
])
def test_bad_rows_refused(tmp_path, edit, match):
    rows = [make_row(i, "train") for i in range(3)]
    edit(rows[1])
    with pytest.raises(ValueError, match=match):
        write_shard(tmp_path / "x.parquet", rows, row_schema(N, SENSORS))
    assert list(tmp_path.iterdir()) == []


# ------------------------------------------------------------------------------------------------ shards


def test_deterministic_bytes(tmp_path):
    rows = [make_row(i, "train") for i in range(9)]
    a, b = tmp_path / "a.parquet", tmp_path / "b" / "b.parquet"
    ra = write_shard(a, rows, row_schema(N, SENSORS, label_names=NAMES))
    rb = write_shard(b, [dict(r) for r in rows], row_schema(N, SENSORS, label_names=NAMES))
    assert a.read_bytes() == b.read_bytes()
    assert ra["sha256"] == rb["sha256"] == storage.sha256_file(a)
    assert ra["bytes"] == a.stat().st_size and ra["rows"] == 9
    # a whole dataset: same tree, same bytes (card and index included)
    build(tmp_path / "d1")
    build(tmp_path / "d2")
    assert files(tmp_path / "d1") == files(tmp_path / "d2")
    for f in files(tmp_path / "d1"):
        assert (tmp_path / "d1" / f).read_bytes() == (tmp_path / "d2" / f).read_bytes(), f


def test_row_groups_and_encodings(tmp_path):
    rows = [make_row(i, "train", n=4096) for i in range(10)]  # 3 signals x 16 KiB per row
    path = tmp_path / "x.parquet"
    write_shard(path, rows, row_schema(4096, SENSORS), row_group_bytes=100 * 1024)
    meta = pq.ParquetFile(path).metadata
    assert [meta.row_group(i).num_rows for i in range(meta.num_row_groups)] == [2, 2, 2, 2, 2]
    write_shard(path, rows, row_schema(4096, SENSORS))  # default 32 MiB: one group; overwrites atomically
    meta = pq.ParquetFile(path).metadata
    assert meta.num_row_groups == 1 and meta.num_rows == 10
    names = [meta.row_group(0).column(j).path_in_schema for j in range(meta.num_columns)]
    accel = meta.row_group(0).column(names.index("accel.list.element"))
    assert accel.compression == "ZSTD" and "BYTE_STREAM_SPLIT" in accel.encodings and not accel.has_dictionary_page
    assert meta.row_group(0).column(names.index("fault_type")).compression == "ZSTD"
    assert list(tmp_path.iterdir()) == [path]  # no temporary left behind


def test_atomic_write_leaves_nothing_on_failure(tmp_path, monkeypatch):
    path = tmp_path / "data" / "train-00000-of-00001.parquet"
    rows = [make_row(i, "train") for i in range(6)]
    write_shard(path, rows[:2], row_schema(N, SENSORS))
    before = path.read_bytes()
    real = pq.ParquetWriter.write_table

    def crash(self, table, row_group_size=None):
        real(self, table.slice(0, 2), row_group_size=1)  # some bytes reach the temporary file
        raise KeyboardInterrupt  # like Ctrl-C in the middle of a shard

    monkeypatch.setattr(pq.ParquetWriter, "write_table", crash)
    with pytest.raises(KeyboardInterrupt):
        write_shard(path, rows, row_schema(N, SENSORS))
    assert os.listdir(path.parent) == [path.name]  # no temporary, the old shard untouched
    assert path.read_bytes() == before
    monkeypatch.undo()
    assert storage.remove_temporaries(tmp_path) == []


def test_remove_temporaries(tmp_path):
    (tmp_path / "data").mkdir()
    (tmp_path / "data" / ".train-00000-of-00001.parquet.abc.tmp").write_bytes(b"partial")
    removed = storage.remove_temporaries(tmp_path)
    assert len(removed) == 1 and os.listdir(tmp_path / "data") == []


# ------------------------------------------------------------------------------------------------ card, index


def test_index(built):
    out, rows = built
    info = json.loads((out / "dataset.json").read_text())
    assert info["label_names"] == NAMES and info["label_map"] == {n: i for i, n in enumerate(NAMES)}
    assert info["manifest"] == MANIFEST and info["summary"]["samples"] == 24
    assert info["code_version"] and info["sensors"] == SENSORS and info["n_samples"] == N
    assert {c["name"] for c in info["schema"]} >= {"accel", "accel_x", "tacho", "params", "label"}
    assert info["counts"] == {"train": {NAMES[0]: 5, NAMES[1]: 5, NAMES[2]: 4},
                              "validation": {NAMES[0]: 1, NAMES[1]: 1, NAMES[2]: 2},
                              "test": {NAMES[0]: 2, NAMES[1]: 2, NAMES[2]: 2}}
    assert list(info["splits"]) == ["train", "validation", "test"]
    assert [s["path"] for s in info["shards"]] == [
        "data/train-00000-of-00002.parquet", "data/train-00001-of-00002.parquet",
        "data/validation-00000-of-00001.parquet", "data/test-00000-of-00001.parquet"]
    for s in info["shards"]:
        assert s["sha256"] == storage.sha256_file(out / s["path"]) and s["bytes"] == (out / s["path"]).stat().st_size
    assert storage.verify_checksums(out) == []


def test_card_yaml(built):
    import yaml

    out, _ = built
    text = (out / "README.md").read_text()
    assert text.startswith("---\n")
    header = yaml.safe_load(text.split("---\n")[1])
    feats = {f["name"]: f for f in header["dataset_info"]["features"]}
    assert feats["label"]["dtype"]["class_label"]["names"] == {str(i): n for i, n in enumerate(NAMES)}
    for c in ["accel", "accel_x", "tacho"]:
        assert feats[c] == {"name": c, "sequence": "float32", "length": N}
    assert feats["speed_hz"]["dtype"] == "float64" and feats["sample_id"]["dtype"] == "string"
    assert header["configs"] == [{"config_name": "default", "data_files": [
        {"split": s, "path": f"data/{s}-*"} for s in ["train", "validation", "test"]]}]
    assert [s["num_examples"] for s in header["dataset_info"]["splits"]] == [14, 4, 6]
    assert "| bearing_inner_race | 1 | 5 | 1 | 2 | 8 |" in text


def test_write_index_refuses_incomplete(tmp_path):
    build(tmp_path, metadata=False)
    (tmp_path / "data" / "train-00001-of-00002.parquet").unlink()
    with pytest.raises(ValueError, match="missing data/train-00001-of-00002.parquet"):
        storage.write_index(tmp_path, MANIFEST, NAMES)


def test_index_with_expected_shards_fields_and_empty_shard(tmp_path):
    schema = row_schema(N, SENSORS, label_names=NAMES)
    write_shard(tmp_path / shard_name("train", 0, 2), [make_row(i, "train") for i in range(3)], schema)
    res = write_shard(tmp_path / shard_name("train", 1, 2), [], schema)  # every sample of it failed
    assert res["rows"] == 0
    expected = [shard_name("train", 0, 2), shard_name("train", 1, 2)]
    counts = {"train": {NAMES[0]: 1, NAMES[1]: 1, NAMES[2]: 1}}
    text = storage.write_card(tmp_path, MANIFEST, NAMES, schema, counts, n_errors=2)
    assert "2 sample(s) failed" in text
    info = storage.write_index(tmp_path, MANIFEST, NAMES, schema, counts, expected, manifest_sha256="ab12", n_errors=2)
    assert info["manifest_sha256"] == "ab12" and [s["rows"] for s in info["shards"]] == [3, 0]
    d = open_dataset(tmp_path)
    assert d.to_numpy("accel").shape == (3, N) and d.num_rows() == 3
    assert storage.verify_checksums(tmp_path) == []
    row = d.row("tiny-00001")
    np.testing.assert_array_equal(row["accel"], make_row(1, "train")["accel"].astype(np.float32))
    assert row["speed_hz"] == 11.0 and row["fault_component"] == "output_de/row0" and row["step"] == 0
    with pytest.raises(KeyError, match="tiny-00099"):
        d.row("tiny-00099")
    with pytest.raises(ValueError, match="missing data/test-00000-of-00001.parquet"):
        storage.write_index(tmp_path, MANIFEST, NAMES, schema, counts, expected + [shard_name("test", 0, 1)])


def test_filesystem_helpers(tmp_path):
    target = tmp_path / "a" / ".build" / "x.json"
    assert not storage.exists(target) and storage.listdir(tmp_path / "a") == []
    storage.write_text(target, "{}")
    assert storage.exists(target) and storage.read_text(target) == "{}" and storage.listdir(target.parent) == ["x.json"]
    with pytest.raises(FileNotFoundError, match="nope.txt"):
        storage.read_text(tmp_path / "nope.txt")
    storage.remove_tree(tmp_path / "a")
    storage.remove_tree(tmp_path / "a")  # gone already: nothing to do
    assert not storage.exists(tmp_path / "a")


def test_verify_checksums_finds_problems(tmp_path):
    build(tmp_path)
    assert storage.verify_checksums(tmp_path) == []
    shard = tmp_path / "data" / "validation-00000-of-00001.parquet"
    data = bytearray(shard.read_bytes())
    data[len(data) // 2] ^= 1
    shard.write_bytes(bytes(data))
    (tmp_path / "data" / "test-00000-of-00001.parquet").unlink()
    (tmp_path / "data" / "stray.parquet").write_bytes(b"x")
    assert storage.verify_checksums(tmp_path) == [
        "modified: data/validation-00000-of-00001.parquet (sha256 differs)",
        "missing: data/test-00000-of-00001.parquet",
        "extra: data/stray.parquet",
    ]
    (tmp_path / "dataset.json").unlink()
    assert "no readable dataset.json" in storage.verify_checksums(tmp_path)[0]


# ------------------------------------------------------------------------------------------------ reading


def test_open_dataset_round_trip(built):
    out, rows = built
    d = open_dataset(out)
    assert d.splits == ["train", "validation", "test"] and d.label_names == NAMES and d.sensors == SENSORS
    assert d.info["name"] == "tiny" and d.num_rows() == 24 and d.num_rows("validation") == 4
    assert [os.path.basename(p) for p in d.shards("train")] == ["train-00000-of-00002.parquet", "train-00001-of-00002.parquet"]
    t = d.to_table("test")
    assert t.num_rows == 6 and t.schema.field("accel").type == pa.list_(pa.float32(), N)
    ids = t["sample_id"].to_pylist()
    x = d.to_numpy("accel", split="test")
    assert x.shape == (6, N) and x.dtype == np.float32
    np.testing.assert_array_equal(x, np.stack([rows[i]["accel"] for i in ids]).astype(np.float32))
    np.testing.assert_array_equal(d.to_numpy("tacho", "test")[0], rows[ids[0]]["tacho"].astype(np.float32))
    np.testing.assert_array_equal(d.to_numpy("speed_hz", "test"), [rows[i]["speed_hz"] for i in ids])
    assert json.loads(t["params"][0].as_py()) == rows[ids[0]]["params"]
    assert d.to_table(columns=["split"])["split"].to_pylist() == ["train"] * 14 + ["validation"] * 4 + ["test"] * 6
    sel = d.to_table("train", ["sample_id"], filter=pc.field("speed_hz") > 15)
    assert sel["sample_id"].to_pylist() == [f"tiny-{i:05d}" for i in range(6, 14)]
    assert sum(g.num_rows for g in d.row_groups("train")) == 14 and len(d.row_groups("train")) == 8
    df = d.to_pandas("validation", ["sample_id", "label", "accel"])
    assert list(df.columns) == ["sample_id", "label", "accel"] and df["accel"].iloc[0].dtype == np.float32
    assert d.shards("val") == d.shards("validation") and d.num_rows("val") == 4  # the alias
    with pytest.raises(KeyError, match="no split 'dev'"):
        d.shards("dev")
    with pytest.raises(KeyError, match="no column speed"):
        d.to_table("train", ["speed"])
    # without dataset.json the layout is discovered from the file names; labels from the shard metadata
    os.rename(out / "dataset.json", out / "dataset.json.bak")
    try:
        bare = open_dataset(out)
        assert bare.splits == d.splits and bare.info == {} and bare.label_names == NAMES and bare.num_rows() == 24
    finally:
        os.rename(out / "dataset.json.bak", out / "dataset.json")


def test_inspect(built):
    out, _ = built
    text = storage.inspect(out)
    for s in ["train", "validation", "test", *NAMES, "speed 10 .. 23 Hz", "load", "size", "severity", "24 rows", "KiB"]:
        assert s in text, s
    assert [line.split() for line in text.splitlines() if line.startswith("bearing_outer_race ")] == [
        ["bearing_outer_race", "4", "2", "2", "8"]]


def test_truncated_and_corrupt_shards_name_the_file(tmp_path):
    build(tmp_path)
    shard = tmp_path / "data" / "train-00001-of-00002.parquet"
    good = shard.read_bytes()
    shard.write_bytes(good[: len(good) // 2])
    d = open_dataset(tmp_path)
    for call in (lambda: d.to_table(), lambda: d.to_numpy("accel", "train"), lambda: d.row_groups("train"),
                 lambda: d.to_pandas("train")):
        with pytest.raises(CorruptShardError, match="train-00001-of-00002.parquet") as e:
            call()
        assert e.value.path.endswith("train-00001-of-00002.parquet")
    assert d.to_numpy("accel", "test").shape == (6, N)  # the other splits still read
    # a flipped byte inside the signal data: the page checksum catches it
    meta = pq.ParquetFile(tmp_path / "data" / "train-00000-of-00002.parquet").metadata
    names = [meta.row_group(0).column(j).path_in_schema for j in range(meta.num_columns)]
    col = meta.row_group(0).column(names.index("accel.list.element"))
    shard.write_bytes(good)
    other = tmp_path / "data" / "train-00000-of-00002.parquet"
    data = bytearray(other.read_bytes())
    data[col.data_page_offset + col.total_compressed_size // 2] ^= 0x40
    other.write_bytes(bytes(data))
    with pytest.raises(CorruptShardError, match="train-00000-of-00002.parquet"):
        d.to_numpy("accel", "train")
    other.unlink()
    with pytest.raises(FileNotFoundError, match="train-00000-of-00002.parquet"):
        d.to_table("train")


def test_shards_are_checked_against_the_index_once_per_process(tmp_path, monkeypatch):
    """Each shard's sha256 is computed the first time it is read (not at every read, nor for the splits not
    read); a shard altered later (same size, a new modification time) is refused by name; checksums=False
    skips the check."""
    build(tmp_path)
    hashed, real = [], storage.sha256_file
    monkeypatch.setattr(storage.shards, "sha256_file", lambda path, fs=None: hashed.append(os.path.basename(path)) or real(path, fs))
    d = open_dataset(tmp_path)
    for ds in (d, d, open_dataset(tmp_path)):
        ds.to_table("train", ["sample_id"])
        ds.row_groups("train")
    assert sorted(hashed) == ["train-00000-of-00002.parquet", "train-00001-of-00002.parquet"]
    shard = tmp_path / "data" / "train-00001-of-00002.parquet"
    data = bytearray(shard.read_bytes())
    data[len(data) // 3] ^= 1
    shard.write_bytes(bytes(data))
    later = shard.stat().st_mtime_ns + 10**9  # altered a second later (a coarse clock could hide the write)
    os.utime(shard, ns=(later, later))
    for call in (lambda: d.to_table("train", ["sample_id"]), lambda: open_dataset(tmp_path).row_groups("train")):
        with pytest.raises(CorruptShardError, match="train-00001-of-00002.parquet: .*sha256 differs"):
            call()
    hashed.clear()
    assert open_dataset(tmp_path, checksums=False).to_table("test", ["sample_id"]).num_rows == 6 and hashed == []


def test_variable_length_signals(tmp_path):
    schema = row_schema(None, SENSORS, label_names=NAMES)
    rows = [make_row(i, "train", n=100 + 10 * i) for i in range(4)]
    write_shard(tmp_path / shard_name("train", 0, 1), rows, schema)
    storage.write_metadata(tmp_path, MANIFEST, NAMES, schema)
    d = open_dataset(tmp_path)
    values, offsets = storage.flat_signal(d.to_table("train", ["accel_x"])["accel_x"])
    assert list(np.diff(offsets)) == [100, 110, 120, 130]
    np.testing.assert_array_equal(values[offsets[2]:offsets[3]], rows[2]["accel_x"])
    with pytest.raises(ValueError, match="different lengths"):
        d.to_numpy("accel")
    assert "- name: accel\n    sequence: float32\n  -" in (tmp_path / "README.md").read_text()


def test_fsspec_url(tmp_path):
    """Any fsspec filesystem by URL (memory:// here; s3://, gs:// go the same way with their extras)."""
    require("fsspec")
    out = "memory://datagen-test/tiny"
    schema = row_schema(N, SENSORS, label_names=NAMES)
    res = write_shard(f"{out}/{shard_name('train', 0, 1)}", [make_row(i, "train") for i in range(3)], schema)
    assert res["path"] == f"{out}/data/train-00000-of-00001.parquet"
    storage.write_metadata(out, MANIFEST, NAMES, schema)
    d = open_dataset(out)
    assert d.to_numpy("accel").shape == (3, N) and d.label_names == NAMES
    assert storage.verify_checksums(out) == [] and "3 rows" in storage.inspect(out)


# ------------------------------------------------------------------------------------------------ other readers


def test_pandas_reads_shards(built):
    import pandas as pd

    out, rows = built
    df = pd.read_parquet(out / "data" / "test-00000-of-00001.parquet")
    assert len(df) == 6 and df["label"].dtype == np.int64 and df["speed_hz"].dtype == np.float64
    x = np.stack(df["accel"].to_numpy())
    assert x.shape == (6, N) and x.dtype == np.float32
    np.testing.assert_array_equal(x[0], rows[df["sample_id"][0]]["accel"].astype(np.float32))
    arrow = pd.read_parquet(out / "data", dtype_backend="pyarrow")
    assert len(arrow) == 24 and "fixed_size_list" in str(arrow["accel"].dtype)


def test_polars_reads_shards(built):
    pl = require("polars")
    out, rows = built
    df = pl.read_parquet(str(out / "data" / "*.parquet"))
    assert df.height == 24 and df.schema["accel"] == pl.Array(pl.Float32, N) and df.schema["label"] == pl.Int64
    x = df["accel"].to_numpy()
    assert x.shape == (24, N) and x.dtype == np.float32
    np.testing.assert_array_equal(x[0], rows[df["sample_id"][0]]["accel"].astype(np.float32))


def test_hf_datasets_load_dataset(built, tmp_path, monkeypatch):
    monkeypatch.setenv("HF_HUB_OFFLINE", "1")
    monkeypatch.setenv("HF_DATASETS_OFFLINE", "1")
    datasets = require("datasets")
    out, rows = built
    dd = datasets.load_dataset(str(out), cache_dir=str(tmp_path / "cache"))
    assert list(dd) == ["train", "validation", "test"] and dd["train"].num_rows == 14
    feats = dd["train"].features
    assert isinstance(feats["label"], datasets.ClassLabel) and feats["label"].names == NAMES
    for c in ["accel", "accel_x", "tacho"]:
        assert feats[c].feature == datasets.Value("float32") and feats[c].length == N
    assert feats["speed_hz"] == datasets.Value("float64") and feats["sample_id"] == datasets.Value("string")
    test = dd["test"].with_format("numpy")[:]
    assert test["accel"].shape == (6, N) and test["accel"].dtype == np.float32
    np.testing.assert_array_equal(test["accel"][0], rows[test["sample_id"][0]]["accel"].astype(np.float32))
    assert test["label"].tolist() == [rows[i]["label"] for i in test["sample_id"]]
    # a lone shard keeps the ClassLabel through the metadata embedded in the file
    one = datasets.load_dataset("parquet", data_files=str(out / "data" / "test-00000-of-00001.parquet"),
                                cache_dir=str(tmp_path / "cache"))["train"]
    assert one.features["label"].names == NAMES and one.features["accel"].length == N
