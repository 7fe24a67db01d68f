"""Dataset storage: Parquet shards in the Hugging Face layout, the dataset card, the index and the reader.

Layout of a dataset ``<out>`` (a local path or any pyarrow/fsspec URL: ``s3://``, ``gs://``, ``memory://``...)::

    <out>/data/<split>-<i:05d>-of-<n:05d>.parquet   one row per recording, zstd
    <out>/README.md                                  dataset card; its YAML header declares the features
    <out>/dataset.json                               manifest, schema, label map, counts, sha256 per shard

Signals (``accel``, ``accel_<sensor>``, ``tacho``) are ``fixed_size_list<float32>[n_samples]``: every
recording of a dataset has the same duration and rate, so the fixed size is free, lets pyarrow, polars and
``datasets`` hand back 2-D float32 arrays without copying or stacking, and is declared to ``datasets`` as
``Sequence(float32, length=n)``. ``row_schema(None, ...)`` gives variable ``list<float32>`` for datasets
whose recordings differ in length; every reader here handles both.

A shard holds about ``SHARD_BYTES`` of signals (a builder's choice: see datagen.dataset.runner and the
importer). Shards are written atomically (temporary name in the same folder, then rename), byte-for-byte
deterministic for the same rows (no timestamps; the writer's ``created_by`` is fixed by the pyarrow
version), with BYTE_STREAM_SPLIT and no dictionary on the signals (about 20 % smaller than plain zstd on
noise-like float32), page CRCs (a flipped byte is an error, not a silently wrong value) and row groups of
about ``row_group_bytes`` of uncompressed data (32 MiB by default: a DataLoader worker's unit of work).
No physics here.
"""
from __future__ import annotations

import hashlib
import json
import math
import os
import posixpath
import re
import uuid
from dataclasses import dataclass

import numpy as np
import pyarrow as pa
import pyarrow.compute as pc
import pyarrow.dataset as pds
import pyarrow.fs as pafs
import pyarrow.parquet as pq
import yaml

from ..io import LABELS, SENSORS_KEY
from ..progress import progress as bar_of
from .spec import SPLITS, split_name

N_SAMPLES_KEY = b"datagen.n_samples"  # the fixed signal length ("null" for variable-length lists)
HF_KEY = b"huggingface"  # features as `datasets` embeds them, so a lone shard still loads with ClassLabel
ROW_GROUP_BYTES = 32 * 2**20  # uncompressed bytes per row group (the signals dominate)
# float32 signals per shard, uncompressed: about 160 MB on disk with one accelerometer and its tacho (the
# accelerations compress to ~83 %, the tacho to almost nothing), more with more sensors; Hugging Face
# recommends 100-500 MB per Parquet file
SHARD_BYTES = 384 * 2**20
SHARD_RE = re.compile(r"^(?P<split>\w+(?:\.\w+)*)-(?P<i>\d{5})-of-(?P<n>\d{5})\.parquet$")
FORMAT = "gearbox-datagen/2"  # 2: snr_db and fault_visibility columns
IMPORTED = "datagen import"  # manifest.source of measured recordings (their fault sizes are not known)

_BASE = [
    ("sample_id", pa.string()),
    ("index", pa.int64()),  # sample index: the random streams are SeedSequence([seed, index])
    ("split", pa.string()),
    ("label", pa.int64()),
    ("label_name", pa.string()),
    *LABELS.items(),  # fault_type ... load_nm, as in the one-recording files of datagen.io
    ("snr_db", pa.float64()),  # primary sensor: signal over everything added as noise or background
    ("fault_visibility", pa.float64()),  # the simulator's check of the label (0 healthy)
    ("fs_hz", pa.float64()),
    ("seed", pa.int64()),
    ("run_id", pa.string()),
    ("step", pa.int64()),
    ("params", pa.string()),
]
BASE_COLUMNS = tuple(name for name, _ in _BASE)
_DEFAULTS = {"run_id": "none", "step": 0, "snr_db": math.nan, "fault_visibility": math.nan}
# derived columns where NaN means unknown (a measured recording, a simulator without the check) and
# +Inf a signal without any noise; every other float column refuses NaN/Inf
NON_FINITE_OK = ("snr_db", "fault_visibility")


class DatasetError(ValueError):
    """A path that is not a readable dataset (no such folder, no shards, an interrupted build, an unreadable
    ``dataset.json``), or one of its shards that is missing, corrupt or altered: bad input, named."""


class CorruptShardError(DatasetError, OSError):
    """A shard that cannot be read (truncated, not Parquet, a page whose checksum fails) or whose bytes are
    not those ``dataset.json`` lists."""

    def __init__(self, path: str, reason: str):
        super().__init__(f"{path}: corrupt or truncated Parquet shard: {reason}")
        self.path = path


class MissingShardError(DatasetError, FileNotFoundError):
    """A shard listed by ``dataset.json`` (or read before) that is not there."""

    def __init__(self, path: str):
        super().__init__(f"{path}: shard missing")
        self.path = path


BUILD_MARKER = ".build/manifest.sha256"  # present while a build is unfinished (datagen.dataset.runner)
BUILD_MANIFEST = ".build/manifest.path"  # the manifest file of that build, to say how to finish it


# --------------------------------------------------------------------------------------------------- filesystems


def resolve(path_or_uri) -> tuple[pafs.FileSystem, str, str]:
    """``(filesystem, path in it, prefix for messages)`` of a local path or URL.

    URLs go to :meth:`pyarrow.fs.FileSystem.from_uri` (s3, gs, hdfs, file) and otherwise to fsspec (any
    scheme it knows: memory, hf, az...), wrapped as a pyarrow filesystem."""
    s = os.fspath(path_or_uri)
    if "://" not in s:
        return pafs.LocalFileSystem(), os.path.abspath(s).replace(os.sep, "/"), ""
    scheme = s.split("://", 1)[0]
    try:
        fs, path = pafs.FileSystem.from_uri(s)
    except (pa.ArrowInvalid, pa.ArrowNotImplementedError, ValueError):
        import fsspec  # a dependency of the s3/gcs extras and of datasets

        ffs, path = fsspec.core.url_to_fs(s)
        fs = pafs.PyFileSystem(pafs.FSSpecHandler(ffs))
    if isinstance(fs, pafs.LocalFileSystem):
        return fs, path, ""
    return fs, path.rstrip("/"), f"{scheme}://"


def _shown(prefix: str, path: str) -> str:
    """A path as the user would write it: the URL scheme restored."""
    return prefix + path.lstrip("/") if prefix else path


def _join(*parts: str) -> str:
    return posixpath.join(*parts)


def _write_bytes(fs: pafs.FileSystem, path: str, data: bytes) -> None:
    """Atomically: a temporary name in the same folder, then a rename."""
    fs.create_dir(posixpath.dirname(path) or ".", recursive=True)
    tmp = _tmp_name(path)
    try:
        with fs.open_output_stream(tmp) as f:
            f.write(data)
        fs.move(tmp, path)
    except BaseException:
        _delete_quietly(fs, tmp)
        raise


def _tmp_name(path: str) -> str:
    head, name = posixpath.split(path)
    return posixpath.join(head, f".{name}.{uuid.uuid4().hex}.tmp")  # hidden: no reader or glob picks it up


def _delete_quietly(fs: pafs.FileSystem, path: str) -> None:
    try:
        fs.delete_file(path)
    except (OSError, pa.ArrowException):
        pass


def write_text(path_or_uri, text: str) -> None:
    """Write a small text file atomically (temporary name, then rename), creating folders."""
    fs, path, _ = resolve(path_or_uri)
    _write_bytes(fs, path, text.encode())


def read_text(path_or_uri) -> str:
    fs, path, prefix = resolve(path_or_uri)
    try:
        return _read(fs, path)
    except FileNotFoundError:
        raise FileNotFoundError(f"{_shown(prefix, path)}: no such file") from None


def _read(fs: pafs.FileSystem, path: str) -> str:
    with fs.open_input_stream(path) as f:
        return f.read().decode()


def exists(path_or_uri) -> bool:
    fs, path, _ = resolve(path_or_uri)
    return exists_in(fs, path)


def exists_in(fs: pafs.FileSystem, *parts: str) -> bool:
    return fs.get_file_info(_join(*parts)).type != pafs.FileType.NotFound


def is_file(path_or_uri) -> bool:
    fs, path, _ = resolve(path_or_uri)
    return fs.get_file_info(path).type == pafs.FileType.File


def listdir(path_or_uri) -> list[str]:
    """Sorted names in a folder ([] if it does not exist)."""
    fs, path, _ = resolve(path_or_uri)
    return sorted(i.base_name for i in fs.get_file_info(pafs.FileSelector(path, allow_not_found=True)))


def remove_tree(path_or_uri) -> None:
    """Delete a folder and everything in it, or a file; nothing if it does not exist."""
    fs, path, _ = resolve(path_or_uri)
    kind = fs.get_file_info(path).type
    if kind == pafs.FileType.Directory:
        fs.delete_dir(path)
    elif kind != pafs.FileType.NotFound:
        fs.delete_file(path)


def sha256_file(path_or_uri, filesystem: pafs.FileSystem | None = None) -> str:
    """Hex sha256 of a file's bytes (local path, URL, or a path in ``filesystem``)."""
    if filesystem is None:
        filesystem, path_or_uri, _ = resolve(path_or_uri)
    h = hashlib.sha256()
    with filesystem.open_input_stream(path_or_uri) as f:
        while chunk := f.read(8 * 2**20):
            h.update(chunk)
    return h.hexdigest()


def remove_temporaries(out) -> list[str]:
    """Delete the temporary files an interrupted build left in ``out``, ``out/data`` and ``out/.build``
    (a SIGKILL skips the writers' cleanup); returns their paths."""
    fs, root, prefix = resolve(out)
    removed = []
    for folder in (root, _join(root, "data"), _join(root, ".build")):
        for info in _list(fs, folder):
            if info.base_name.startswith(".") and info.base_name.endswith(".tmp"):
                _delete_quietly(fs, info.path)
                removed.append(_shown(prefix, info.path))
    return removed


def _list(fs: pafs.FileSystem, folder: str) -> list[pafs.FileInfo]:
    infos = fs.get_file_info(pafs.FileSelector(folder, allow_not_found=True))
    return sorted((i for i in infos if i.type == pafs.FileType.File), key=lambda i: i.base_name)


# --------------------------------------------------------------------------------------------------- schema


def shard_name(split: str, i: int, n: int) -> str:
    """``data/<split>-<i:05d>-of-<n:05d>.parquet``, relative to the dataset root."""
    if not re.fullmatch(r"\w+(?:\.\w+)*", split):
        raise ValueError(f"split name {split!r}: letters, digits, '_' and '.' only (the Hugging Face rule)")
    if not 0 <= i < n <= 99999:
        raise ValueError(f"shard {i} of {n}: need 0 <= i < n <= 99999")
    return f"data/{split}-{i:05d}-of-{n:05d}.parquet"


def signal_columns(sensors: list[str]) -> list[str]:
    """``accel`` for the first sensor, ``accel_<name>`` for the others, then ``tacho``."""
    return ["accel", *(f"accel_{s}" for s in sensors[1:]), "tacho"]


def row_schema(n_samples: int | None, sensors: list[str], extra_columns=None, label_names=None) -> pa.Schema:
    """The schema of one row per recording.

    ``n_samples`` fixes the signal length (``fixed_size_list<float32>[n]``; ``None``: ``list<float32>``);
    ``sensors`` are the machine's sensor names, primary first (kept in the schema metadata);
    ``extra_columns`` a mapping name -> pyarrow type (or a list of fields) added after the standard
    scalar columns; ``label_names`` (index = label) embeds the ``datasets`` features in every shard so that
    a lone shard loads with a ClassLabel too.
    """
    if not sensors:
        raise ValueError("row_schema: at least one sensor")
    if n_samples is not None and (int(n_samples) != n_samples or n_samples < 1):
        raise ValueError(f"row_schema: n_samples must be a positive integer or None, not {n_samples!r}")
    signal = pa.list_(pa.float32()) if n_samples is None else pa.list_(pa.float32(), int(n_samples))
    fields = [pa.field(name, kind) for name, kind in _BASE]
    if extra_columns:
        items = extra_columns.items() if isinstance(extra_columns, dict) else ((f.name, f.type) for f in extra_columns)
        fields += [pa.field(name, kind) for name, kind in items]
    fields += [pa.field(name, signal) for name in signal_columns(list(sensors))]
    names = [f.name for f in fields]
    dup = sorted({n for n in names if names.count(n) > 1})
    if dup:
        raise ValueError(f"row_schema: duplicate columns {', '.join(dup)}")
    meta = {SENSORS_KEY: json.dumps(list(sensors)).encode(), N_SAMPLES_KEY: json.dumps(n_samples).encode()}
    schema = pa.schema(fields, metadata=meta)
    if label_names is not None:
        hf = {"info": {"features": _hf_features_json(schema, list(label_names))}}
        schema = schema.with_metadata(meta | {HF_KEY: json.dumps(hf).encode()})
    return schema


def schema_sensors(schema: pa.Schema) -> list[str]:
    return json.loads((schema.metadata or {}).get(SENSORS_KEY, b"[]"))


def is_signal(kind: pa.DataType) -> bool:
    return (pa.types.is_list(kind) or pa.types.is_fixed_size_list(kind)) and pa.types.is_floating(kind.value_type)


def _hf_dtype(kind: pa.DataType) -> str:
    """The `datasets` Value dtype of an Arrow type."""
    named = {pa.string(): "string", pa.large_string(): "large_string", pa.bool_(): "bool",
             pa.float16(): "float16", pa.float32(): "float32", pa.float64(): "float64"}
    return named.get(kind, str(kind))  # int8..int64, uint8..uint64, timestamp[...] are spelled alike


def _hf_features_yaml(schema: pa.Schema, label_names: list[str]) -> list[dict]:
    """``dataset_info.features`` of the card, in the YAML form `datasets` reads (2.x to 5.x: ``sequence``)."""
    out = []
    for f in schema:
        if f.name == "label":
            out.append({"name": "label", "dtype": {"class_label": {"names": {str(i): n for i, n in enumerate(label_names)}}}})
        elif pa.types.is_fixed_size_list(f.type):
            out.append({"name": f.name, "sequence": _hf_dtype(f.type.value_type), "length": f.type.list_size})
        elif pa.types.is_list(f.type):
            out.append({"name": f.name, "sequence": _hf_dtype(f.type.value_type)})
        else:
            out.append({"name": f.name, "dtype": _hf_dtype(f.type)})
    return out


def _hf_features_json(schema: pa.Schema, label_names: list[str]) -> dict:
    """The same features in the form `datasets` embeds in Parquet metadata."""
    out = {}
    for f in schema:
        if f.name == "label":
            out["label"] = {"names": label_names, "_type": "ClassLabel"}
        elif pa.types.is_list(f.type) or pa.types.is_fixed_size_list(f.type):
            length = f.type.list_size if pa.types.is_fixed_size_list(f.type) else -1
            out[f.name] = {"feature": {"dtype": _hf_dtype(f.type.value_type), "_type": "Value"},
                           "length": length, "_type": "Sequence"}
        else:
            out[f.name] = {"dtype": _hf_dtype(f.type), "_type": "Value"}
    return out


# --------------------------------------------------------------------------------------------------- rows


def row_from_recording(spec, rec, extra: dict | None = None) -> dict:
    """The row of one recording: ``spec`` a :class:`datagen.dataset.spec.SampleSpec`, ``rec`` a
    :class:`datagen.sim.recording.Recording` (sensor order kept: the first is ``accel``)."""
    names = list(rec.accel)
    row = {"sample_id": spec.sample_id, "index": spec.index, "split": spec.split, "label": spec.label,
           "label_name": spec.label_name, **{k: rec.labels[k] for k in LABELS}, "fs_hz": rec.fs,
           "seed": spec.seed, "run_id": spec.run_id, "step": spec.step, "params": rec.params}
    row |= dict(zip(signal_columns(names), [rec.accel[n] for n in names] + [rec.tacho]))
    return row | (extra or {})


def rows_to_table(rows: list[dict], schema: pa.Schema) -> pa.Table:
    """Rows (dicts keyed by column) as a table of ``schema``, refusing missing or unknown columns, nulls,
    signals of the wrong length and NaN/Inf in any float column but ``NON_FINITE_OK`` (the error names the
    sample and column).
    ``None`` in a string column becomes ``"none"``; ``params`` may be a dict (stored as JSON)."""
    if not rows:
        return schema.empty_table()  # a shard whose samples all failed keeps the n-of-m naming whole
    names = schema.names
    ids = [str(r.get("sample_id", f"row {i}")) for i, r in enumerate(rows)]
    for i, r in enumerate(rows):
        missing = [n for n in names if n not in r and n not in _DEFAULTS]
        unknown = [k for k in r if k not in schema.names]
        if missing or unknown:
            what = ([f"missing {', '.join(missing)}"] if missing else []) + ([f"unknown {', '.join(unknown)}"] if unknown else [])
            raise ValueError(f"sample {ids[i]}: {'; '.join(what)}")
    arrays = [_column(f, [r.get(f.name, _DEFAULTS.get(f.name)) for r in rows], ids) for f in schema]
    return pa.Table.from_arrays(arrays, schema=schema)


def _column(f: pa.Field, values: list, ids: list[str]) -> pa.Array:
    kind = f.type

    def bad(i, why):
        return ValueError(f"sample {ids[i]}, column {f.name}: {why}")

    if is_signal(kind):
        dt = kind.value_type.to_pandas_dtype()  # float32 for the standard signals
        for i, v in enumerate(values):
            if v is None:
                raise bad(i, "null signal")
        if pa.types.is_fixed_size_list(kind):
            n = kind.list_size
            for i, v in enumerate(values):
                if np.shape(v) != (n,):
                    raise bad(i, f"signal of shape {np.shape(v)}, the schema wants ({n},)")
            with np.errstate(over="ignore"):  # an overflow to Inf is refused just below
                flat = np.stack([np.asarray(v, dtype=dt) for v in values])
            _check_finite(flat.reshape(len(values), n), bad)
            return pa.FixedSizeListArray.from_arrays(pa.array(flat.reshape(-1)), n)
        with np.errstate(over="ignore"):
            parts = [np.asarray(v, dtype=dt).reshape(-1) for v in values]
        for i, p in enumerate(parts):
            if not np.all(np.isfinite(p)):
                raise bad(i, f"NaN or Inf at sample {int(np.flatnonzero(~np.isfinite(p))[0])} of the signal")
        offsets = np.concatenate([[0], np.cumsum([len(p) for p in parts])]).astype(np.int32)
        return pa.ListArray.from_arrays(pa.array(offsets), pa.array(np.concatenate(parts)))
    if f.name == "params":
        out = []
        for i, v in enumerate(values):
            if v is None:
                v = {}
            try:
                if isinstance(v, str):
                    json.loads(v, parse_constant=_no_constant)
                    out.append(v)
                else:
                    out.append(json.dumps(v, allow_nan=False))
            except (ValueError, TypeError) as e:
                raise bad(i, f"not valid JSON without NaN/Inf ({e})") from None
        return pa.array(out, pa.string())
    if pa.types.is_string(kind):
        return pa.array(["none" if v is None else str(v) for v in values], pa.string())
    for i, v in enumerate(values):
        if v is None:
            raise bad(i, "null (numbers cannot be null; categorical columns use 'none')")
    try:
        arr = pa.array(values, kind)
    except (pa.ArrowInvalid, pa.ArrowTypeError, OverflowError) as e:
        raise ValueError(f"column {f.name}: {e}") from None
    if pa.types.is_floating(kind) and f.name not in NON_FINITE_OK:
        x = arr.to_numpy(zero_copy_only=False)
        _check_finite(x.reshape(-1, 1), bad)
    return arr


def _no_constant(name):
    raise ValueError(f"{name} is not allowed")


def _check_finite(x: np.ndarray, bad) -> None:
    ok = np.isfinite(x).all(axis=1)
    if not ok.all():
        i = int(np.flatnonzero(~ok)[0])
        j = int(np.flatnonzero(~np.isfinite(x[i]))[0])
        raise bad(i, f"{x[i, j]} (NaN/Inf is refused)" if x.shape[1] == 1 else f"{x[i, j]} at sample {j} of the signal (NaN/Inf is refused)")


# --------------------------------------------------------------------------------------------------- shards


def write_shard(path_or_uri, rows: list[dict], schema: pa.Schema, *, row_group_bytes: int = ROW_GROUP_BYTES,
                row_group_rows: int | None = None, compression_level: int | None = None) -> dict:
    """Write ``rows`` as one Parquet shard, atomically; returns ``{"path", "rows", "bytes", "sha256"}``.

    Validation (see :func:`rows_to_table`) happens before anything touches the filesystem. Row groups hold
    ``row_group_rows`` rows, or as many as fit in ``row_group_bytes`` of uncompressed data (at least one).
    The same rows and schema give the same bytes.
    """
    table = rows_to_table(rows, schema)
    if row_group_rows is None:
        row_bytes = math.ceil(table.nbytes / table.num_rows) if table.num_rows else 1
        row_group_rows = max(1, int(row_group_bytes // max(1, row_bytes)))
    groups = [table.slice(i, row_group_rows) for i in range(0, table.num_rows, row_group_rows)]
    return write_row_groups(path_or_uri, groups, schema, compression_level=compression_level)


def write_row_groups(path_or_uri, tables, schema: pa.Schema, *, compression_level: int | None = None) -> dict:
    """Write each of ``tables`` (tables of ``schema``, an iterable: they are taken one at a time) as one row
    group of one Parquet shard, atomically, skipping empty ones; returns ``{"path", "rows", "bytes",
    "sha256"}``. The same tables give the same bytes."""
    fs, path, prefix = resolve(path_or_uri)
    signals = [f.name for f in schema if is_signal(f.type)]
    scalars = [n for n in schema.names if n not in signals]
    leaf = "element"  # pyarrow writes compliant nested types: <col>.list.element
    fs.create_dir(posixpath.dirname(path), recursive=True)
    tmp = _tmp_name(path)
    rows = 0
    try:
        with fs.open_output_stream(tmp) as sink:
            with pq.ParquetWriter(
                sink,
                schema,
                compression="zstd",
                compression_level=compression_level,
                use_dictionary=scalars,
                use_byte_stream_split=[f"{n}.list.{leaf}" for n in signals],
                write_statistics=scalars,
                write_page_checksum=True,
                write_page_index=True,
                store_schema=True,
            ) as writer:
                for table in tables:
                    if table.num_rows:
                        writer.write_table(table, row_group_size=table.num_rows)
                        rows += table.num_rows
        digest = sha256_file(tmp, fs)
        size = fs.get_file_info(tmp).size
        fs.move(tmp, path)
    except BaseException:
        _delete_quietly(fs, tmp)
        raise
    return {"path": _shown(prefix, path), "rows": rows, "bytes": size, "sha256": digest}


def read_shard(path_or_uri) -> pa.Table:
    """Every row of one shard file (page checksums verified); errors name the file."""
    fs, path, prefix = resolve(path_or_uri)
    try:
        return pq.ParquetFile(fs.open_input_file(path), page_checksum_verification=True).read()
    except FileNotFoundError:
        raise MissingShardError(_shown(prefix, path)) from None
    except (pa.ArrowException, OSError) as e:
        raise CorruptShardError(_shown(prefix, path), str(e)) from None


# --------------------------------------------------------------------------------------------------- index, card


def _split_key(split: str):
    """train, validation (or its alias val), test, then any other split by name."""
    name = split_name(split)
    return (SPLITS.index(name), split) if name in SPLITS else (len(SPLITS), split)


def _scan_shards(fs, root) -> tuple[list[dict], list[str]]:
    """Shard files under data/ (hidden files ignored) and the problems of the naming (missing, mixed n)."""
    shards, problems, by_split = [], [], {}
    for info in _list(fs, _join(root, "data")):
        if info.base_name.startswith((".", "_")):
            continue
        m = SHARD_RE.match(info.base_name)
        if not m:
            problems.append(f"unexpected file data/{info.base_name}")
            continue
        by_split.setdefault(m["split"], []).append((int(m["i"]), int(m["n"])))
        shards.append({"path": f"data/{info.base_name}", "split": m["split"], "bytes": info.size})
    for split, items in by_split.items():
        ns = {n for _, n in items}
        if len(ns) > 1:
            problems.append(f"split {split}: shards disagree on their count ({sorted(ns)})")
            continue
        (n,) = ns
        missing = sorted(set(range(n)) - {i for i, _ in items})
        if missing:
            problems.append(f"split {split}: missing " + ", ".join(shard_name(split, i, n) for i in missing))
    shards.sort(key=lambda s: (_split_key(s["split"]), s["path"]))
    return shards, problems


def class_counts(out) -> dict[str, dict[str, int]]:
    """``{split: {label_name: rows}}`` read from the shards (two small columns)."""
    return open_dataset(out, _index=False).counts()


def write_index(out, manifest: dict, label_names: list[str], schema: pa.Schema | None = None, counts=None,
                shards: list[str] | None = None, *, summary: dict | None = None, code_version: str | None = None,
                **fields) -> dict:
    """Write ``<out>/dataset.json``: manifest, schema, label map, counts per split (read from the shards if
    not given), code version, sha256/rows/bytes of every shard (computed from the files), the build
    ``summary`` and any further top-level ``fields`` (e.g. ``manifest_sha256``, ``n_errors``).

    ``shards`` (paths relative to ``out``, e.g. ``data/train-00000-of-00008.parquet``) are the expected
    shards; without it every shard file under ``data/`` is taken. An incomplete set is refused. Keep
    ``summary`` and ``fields`` deterministic (no timings) for a dataset reproducible byte for byte."""
    fs, root, prefix = resolve(out)
    shards_found, problems = _scan_shards(fs, root)
    if shards is not None:
        found = {s["path"]: s for s in shards_found}
        missing = [p for p in shards if p not in found]
        if missing:
            problems.append("missing " + ", ".join(missing))
        shards_found = [found[p] for p in shards if p in found]
        shards_found.sort(key=lambda s: (_split_key(s["split"]), s["path"]))
    shards = shards_found
    if problems:
        raise ValueError(f"{_shown(prefix, root)}: " + "; ".join(problems))
    if not shards:
        raise ValueError(f"{_shown(prefix, root)}: no shards in data/")
    for s in shards:
        full = _join(root, s["path"])
        try:
            s["rows"] = pq.ParquetFile(fs.open_input_file(full)).metadata.num_rows
        except (pa.ArrowException, OSError) as e:
            raise CorruptShardError(_shown(prefix, full), str(e)) from None
        s["sha256"] = sha256_file(full, fs)
    if schema is None:
        schema = pq.read_schema(fs.open_input_file(_join(root, shards[0]["path"])))
    if counts is None:
        counts = open_dataset(out, _index=False).counts()
    if code_version is None:
        from .. import __version__ as code_version
    splits = sorted({s["split"] for s in shards}, key=_split_key)
    meta = schema.metadata or {}
    index = {
        "format": FORMAT,
        "name": manifest.get("name"),
        "version": manifest.get("version"),
        "code_version": code_version,
        "label_names": list(label_names),
        "label_map": {n: i for i, n in enumerate(label_names)},
        "n_samples": json.loads(meta.get(N_SAMPLES_KEY, b"null")),
        "sensors": schema_sensors(schema),
        "schema": [{"name": f.name, "type": str(f.type)} for f in schema],
        "splits": {sp: {"rows": sum(s["rows"] for s in shards if s["split"] == sp),
                        "shards": sum(1 for s in shards if s["split"] == sp),
                        "bytes": sum(s["bytes"] for s in shards if s["split"] == sp)} for sp in splits},
        "counts": {sp: {n: int(counts.get(sp, {}).get(n, 0)) for n in label_names} for sp in splits},
        "shards": [{k: s[k] for k in ("path", "split", "rows", "bytes", "sha256")} for s in shards],
        "summary": summary or {},
        **fields,
        "manifest": manifest,
    }
    _write_bytes(fs, _join(root, "dataset.json"), (json.dumps(index, indent=2, default=str) + "\n").encode())
    return index


def _size_category(n: int) -> str:
    for limit, name in ((1_000, "n<1K"), (10_000, "1K<n<10K"), (100_000, "10K<n<100K"), (1_000_000, "100K<n<1M")):
        if n < limit:
            return name
    return "1M<n<10M"


def write_card(out, manifest: dict, label_names: list[str], schema: pa.Schema, counts: dict, *,
               summary: dict | None = None, n_errors: int | None = None) -> str:
    """Write ``<out>/README.md``, a Hugging Face dataset card: YAML header with ``configs`` (data files per
    split) and ``dataset_info`` (features: ClassLabel ``label``, fixed-length float32 sequences; split sizes,
    with ``num_bytes`` the uncompressed size from the shard footers), then a description, the class x split
    table, the columns and how to load it. Returns the text."""
    fs, root, _ = resolve(out)
    splits = sorted(counts, key=_split_key)
    raw, disk = {s: 0 for s in splits}, {s: 0 for s in splits}
    for s in _scan_shards(fs, root)[0]:
        if s["split"] in raw:
            meta = pq.ParquetFile(fs.open_input_file(_join(root, s["path"]))).metadata
            raw[s["split"]] += sum(meta.row_group(i).total_byte_size for i in range(meta.num_row_groups))
            disk[s["split"]] += s["bytes"]
    total = sum(sum(c.values()) for c in counts.values())
    header = {"pretty_name": manifest.get("name") or "gearbox-datagen dataset"}
    if manifest.get("license"):
        header["license"] = manifest["license"]
    header |= {
        "tags": ["vibration", "fault-diagnosis", "bearing", "gearbox", "synthetic", "time-series", "gearbox-datagen"],
        "size_categories": [_size_category(total)],
        "configs": [{"config_name": "default", "data_files": [{"split": s, "path": f"data/{s}-*"} for s in splits]}],
        "dataset_info": {
            "features": _hf_features_yaml(schema, list(label_names)),
            "splits": [{"name": s, "num_bytes": raw[s], "num_examples": int(sum(counts[s].values()))} for s in splits],
            "download_size": sum(disk.values()),
            "dataset_size": sum(raw.values()),
        },
    }
    meta = schema.metadata or {}
    n = json.loads(meta.get(N_SAMPLES_KEY, b"null"))
    sensors = schema_sensors(schema)
    from .. import __version__

    table = ["| class | label | " + " | ".join(splits) + " | total |", "|---|---:|" + "---:|" * (len(splits) + 1)]
    for i, name in enumerate(label_names):
        row = [int(counts[s].get(name, 0)) for s in splits]
        table.append(f"| {name} | {i} | " + " | ".join(map(str, row)) + f" | {sum(row)} |")
    table.append("| **total** | | " + " | ".join(str(int(sum(counts[s].values()))) for s in splits) + f" | {total} |")
    signal_cols = [f.name for f in schema if is_signal(f.type)]
    length = f"{n} float32 samples" if n else "a variable number of float32 samples"
    columns = [
        "- `sample_id`, `index`, `split`: the recording, its index in the build plan, its split (assigned per recording: "
        "windows of one recording never land in two splits).",
        "- `label` (class index, names below), `label_name`, `fault_type`, `fault_component`, `fault_extent` "
        "(`none`, `localized`, `extended`): categorical values are `none` when they do not apply, never null.",
        "- `fault_size_mm`, `fault_depth_mm`, `fault_severity`, `speed_hz`, `load_nm`, `fs_hz` (sample rate of the signals).",
        "- `snr_db`: 20 log10 of the primary accelerometer's signal rms over the rms of everything added to it as "
        "noise or background (absolute levels, the same for every class, so the SNR falls out of the physics); "
        "`fault_visibility`: the simulator's check of the label, the rms of the faulty element's force change "
        "caused by the defect over the rms of that element's dynamic force (0 when healthy, NaN when unknown).",
        f"- {', '.join(f'`{c}`' for c in signal_cols)}: {length} each; `accel` is the primary accelerometer "
        f"(`{sensors[0] if sensors else '?'}`)"
        + (", " + ", ".join(f"`accel_{s}`" for s in sensors[1:]) + " the others" if len(sensors) > 1 else "")
        + " (m/s^2); `tacho` a once-per-revolution pulse train (1 during the pulse, else 0).",
        "- `params`: JSON of every resolved machine and scenario parameter; `seed`: the manifest seed (the sample's "
        "random streams are `numpy.random.SeedSequence([seed, index])`); `run_id`, `step`: degradation run and position.",
    ]
    extra = [f.name for f in schema if f.name not in BASE_COLUMNS and f.name not in signal_cols]
    if extra:
        columns.append("- further columns: " + ", ".join(f"`{c}`" for c in extra) + ".")
    summary = summary or {}
    failed = n_errors if n_errors is not None else summary.get("failed", summary.get("errors"))
    body = [
        f"# {header['pretty_name']}",
        "",
        (manifest.get("description") or "").strip() or "Simulated gearbox and bearing vibration recordings.",
        "",
        f"Generated by gearbox-datagen {__version__} from the manifest `{manifest.get('name')}` "
        f"(version {manifest.get('version')}, seed {manifest.get('seed')}): one row per recording, "
        f"{total} recordings. `dataset.json` holds the full manifest, the schema, the label map, the class counts "
        "and the sha256 of every shard (`datagen verify` checks them and re-simulates random rows).",
        *_model_sentence(manifest),
        "",
        "## Classes and splits",
        "",
        *table,
        "",
        "## Columns",
        "",
        *columns,
        "",
        "## Loading",
        "",
        "```python",
        "from datasets import load_dataset",
        'ds = load_dataset("path/to/this/folder").with_format("numpy")   # label is a ClassLabel',
        'x = ds["train"][:]["accel"]   # (n_recordings, n_samples) float32',
        "",
        "import datagen.dataset.storage as storage   # pyarrow, pandas, numpy",
        'd = storage.open_dataset("path/or/url")',
        'x, y = d.to_numpy("accel", split="train"), d.to_table("train", ["label"])["label"].to_numpy()',
        "",
        "from training.data import WindowDataset, StreamingDataset   # PyTorch: windows of one split",
        'train = WindowDataset("path/or/url", "train", window=2048)',
        "```",
        "",
        "Any Parquet reader works too (`pandas.read_parquet`, `polars.read_parquet(...)` gives `Array(Float32)` columns).",
    ]
    if failed:
        body += ["", f"{failed} sample(s) failed to simulate and are not in the dataset: see `errors.jsonl`."]
    text = "---\n" + yaml.safe_dump(header, sort_keys=False, allow_unicode=True, width=1000) + "---\n\n" + "\n".join(body) + "\n"
    _write_bytes(fs, _join(root, "README.md"), text.encode())
    return text


def _model_sentence(manifest: dict) -> list[str]:
    """The card's line on the simulator model (none for imported recordings)."""
    fidelity = manifest.get("fidelity")
    machine = (manifest.get("machine") or {}).get("preset")
    if fidelity == "lpm":
        return ["", f"Simulator: the lumped-parameter model (`fidelity: lpm`) of the machine `{machine}`."]
    if fidelity == "cms":
        return ["", f"Simulator: the machine `{machine}` with its casing and shafts as Craig-Bampton reduced "
                f"finite-element superelements (`fidelity: cms`), accelerometers by "
                f"`{manifest.get('virtual_sensor', 'recovery')}`."]
    return []


def write_metadata(out, manifest: dict, label_names: list[str], schema: pa.Schema | None = None, *,
                   summary: dict | None = None) -> dict:
    """:func:`write_index` then :func:`write_card` from it: the last step of a build. Returns the index."""
    index = write_index(out, manifest, label_names, schema, summary=summary)
    if schema is None:
        schema = open_dataset(out).schema
    write_card(out, manifest, label_names, schema, index["counts"], summary=summary)
    return index


def verify_checksums(out, progress: bool = False) -> list[str]:
    """Problems of the shards against ``dataset.json``: missing, extra, modified (size or sha256);
    ``progress``: a bar over the shards hashed."""
    fs, root, prefix = resolve(out)
    try:
        with fs.open_input_stream(_join(root, "dataset.json")) as f:
            index = json.loads(f.read())
    except (OSError, pa.ArrowException, FileNotFoundError):
        return [f"{_shown(prefix, root)}: no readable dataset.json"]
    except ValueError as e:
        return [f"{_shown(prefix, root)}/dataset.json: not JSON ({e})"]
    problems = []
    listed = {s["path"]: s for s in index.get("shards", [])}
    present = {f"data/{i.base_name}": i for i in _list(fs, _join(root, "data"))}
    with bar_of(listed.items(), total=len(listed), desc="checksums", unit="shard", enabled=progress) as bar:
        for rel, s in bar:
            problem = shard_problem(fs, present.get(rel) or fs.get_file_info(_join(root, rel)), s)
            if problem:
                problems.append(f"missing: {rel}" if problem == "missing" else f"modified: {rel} ({problem})")
    for rel in sorted(set(present) - set(listed)):
        problems.append(f"extra: {rel}")
    return problems


def shard_problem(fs: pafs.FileSystem, info: pafs.FileInfo, entry: dict) -> str | None:
    """What differs between the shard file ``info`` and its ``dataset.json`` entry: ``"missing"``, the
    size, ``"sha256 differs"``; None when it is intact."""
    if info.type == pafs.FileType.NotFound:
        return "missing"
    if info.size != entry["bytes"]:
        return f"{info.size} bytes, expected {entry['bytes']}"
    if sha256_file(info.path, fs) != entry["sha256"]:
        return "sha256 differs"
    return None


# --------------------------------------------------------------------------------------------------- reading


def flat_signal(column) -> tuple[np.ndarray, np.ndarray]:
    """``(values, offsets)`` of a (chunked) list or fixed-size-list float column: recording ``r`` is
    ``values[offsets[r]:offsets[r+1]]``, float32. Zero-copy for a single chunk without nulls."""
    chunks = column.chunks if isinstance(column, pa.ChunkedArray) else [column]
    chunks = [c for c in chunks if len(c)] or chunks[:1]
    if not chunks:
        return np.zeros(0, np.float32), np.zeros(1, np.int64)
    values = [c.flatten().to_numpy(zero_copy_only=False) for c in chunks]
    lengths = [pc.list_value_length(c).to_numpy(zero_copy_only=False) for c in chunks]
    values = values[0] if len(values) == 1 else np.concatenate(values)
    lengths = np.concatenate(lengths).astype(np.int64)
    return values.astype(np.float32, copy=False), np.concatenate([[0], np.cumsum(lengths)])


@dataclass(frozen=True)
class RowGroup:
    """A DataLoader worker's unit of work."""

    path: str  # in the dataset's filesystem
    index: int
    num_rows: int


_INTACT: set[tuple] = set()  # (shard, mtime, size, sha256) of the shards found intact in this process


class Dataset:
    """A dataset written by this module (or any folder of ``data/<split>-xxxxx-of-xxxxx.parquet``), read
    through :mod:`pyarrow.dataset`. Open with :func:`open_dataset`.

    With ``checksums`` (the default), each shard's size and sha256 are checked against ``dataset.json``
    before it is first read in this process (again only if its modification time or size changes): an
    altered shard is a :class:`CorruptShardError`, not silently wrong data."""

    def __init__(self, path_or_url, _index: bool = True, checksums: bool = True):
        self.url = os.fspath(path_or_url)
        self.filesystem, self.root, self._prefix = resolve(path_or_url)
        self.checksums = checksums
        if _index:
            _refuse_non_dataset(self.filesystem, self.root, self.url)
        self.info = self._read_info() if _index else {}
        self._listed = {_join(self.root, s["path"]): s for s in self.info.get("shards", [])}
        if self._listed:
            self._shards = [(s["split"], path) for path, s in self._listed.items()]
        else:
            found, _ = _scan_shards(self.filesystem, self.root)
            self._shards = [(s["split"], _join(self.root, s["path"])) for s in found]
        if not self._shards:
            raise DatasetError(f"{self.url}: not a dataset: no shards (data/<split>-xxxxx-of-xxxxx.parquet)")
        self.splits = sorted({sp for sp, _ in self._shards}, key=_split_key)
        self._schema = None
        self._format = pds.ParquetFileFormat(
            default_fragment_scan_options=pds.ParquetFragmentScanOptions(page_checksum_verification=True))

    def _read_info(self) -> dict:
        path = _join(self.root, "dataset.json")
        try:
            with self.filesystem.open_input_stream(path) as f:
                info = json.loads(f.read())
        except (FileNotFoundError, pa.ArrowException, OSError):
            return {}
        except ValueError as e:
            raise DatasetError(f"{self.name(path)}: not JSON ({e})") from None
        if not isinstance(info, dict):
            raise DatasetError(f"{self.name(path)}: not a dataset index (a JSON object)")
        return info

    def _check(self, paths: list[str]) -> None:
        """Each of ``paths`` listed by ``dataset.json`` against its size and sha256 there, once per process."""
        if not self.checksums:
            return
        listed = [p for p in paths if p in self._listed]
        for path, info in zip(listed, self.filesystem.get_file_info(listed)):
            entry = self._listed[path]
            key = (self.name(path), info.mtime_ns, info.size, entry["sha256"])
            if key in _INTACT:
                continue
            problem = shard_problem(self.filesystem, info, entry)
            if problem == "missing":
                raise MissingShardError(self.name(path))
            if problem:
                raise CorruptShardError(self.name(path), f"not the shard dataset.json lists ({problem}); "
                                        "`datagen verify` lists every problem")
            _INTACT.add(key)

    def __repr__(self):
        return f"<Dataset {self.url}: splits {', '.join(self.splits)}>"

    def name(self, path: str) -> str:
        """A shard path as the user would write it (URL scheme restored)."""
        return _shown(self._prefix, path)

    def find_split(self, split: str) -> str | None:
        """The split of this dataset that ``split`` names, directly or by an alias (``val`` and
        ``validation`` name the same split, in datasets written before the rename too); None if none."""
        return next((s for s in self.splits if s == split), None) or next(
            (s for s in self.splits if split_name(s) == split_name(split)), None)

    def shards(self, split: str | None = None) -> list[str]:
        """Shard paths of ``split`` (all splits if None; an alias names its split), in the dataset's filesystem."""
        if split is not None:
            found = self.find_split(split)
            if found is None:
                raise KeyError(f"{self.url}: no split {split!r} (splits: {', '.join(self.splits)})")
            split = found
        return [p for sp, p in self._shards if split is None or sp == split]

    def _parquet_file(self, path: str) -> pq.ParquetFile:
        self._check([path])
        try:
            return pq.ParquetFile(self.filesystem.open_input_file(path), page_checksum_verification=True)
        except FileNotFoundError:
            raise MissingShardError(self.name(path)) from None
        except (pa.ArrowException, OSError) as e:
            raise CorruptShardError(self.name(path), str(e)) from None

    @property
    def schema(self) -> pa.Schema:
        if self._schema is None:
            self._schema = self._parquet_file(self._shards[0][1]).schema_arrow
        return self._schema

    @property
    def label_names(self) -> list[str]:
        if self.info.get("label_names"):
            return list(self.info["label_names"])
        hf = json.loads((self.schema.metadata or {}).get(HF_KEY, b"{}"))
        names = hf.get("info", {}).get("features", {}).get("label", {}).get("names")
        if names:
            return list(names)
        t = self.to_table(columns=["label", "label_name"])
        pairs = dict(zip(t["label"].to_pylist(), t["label_name"].to_pylist()))
        return [pairs.get(i, f"class_{i}") for i in range(max(pairs, default=-1) + 1)]

    @property
    def sensors(self) -> list[str]:
        return schema_sensors(self.schema)

    def row_groups(self, split: str | None = None) -> list[RowGroup]:
        """Every (shard, row group) of ``split``, in a fixed order (reads the footers)."""
        out = []
        for path in self.shards(split):
            meta = self._parquet_file(path).metadata
            out += [RowGroup(path, i, meta.row_group(i).num_rows) for i in range(meta.num_row_groups)]
        return out

    def num_rows(self, split: str | None = None) -> int:
        names = self.splits if split is None else [self.find_split(split) or split]
        if self.info.get("splits") and all(s in self.info["splits"] for s in names):
            return sum(self.info["splits"][s]["rows"] for s in names)
        return sum(self._parquet_file(p).metadata.num_rows for p in self.shards(split))

    def dataset(self, split: str | None = None) -> pds.Dataset:
        """The :class:`pyarrow.dataset.Dataset` of ``split`` (all splits if None); page checksums verified."""
        self._check(self.shards(split))
        return pds.dataset(self.shards(split), schema=self.schema, format=self._format, filesystem=self.filesystem)

    def to_table(self, split: str | None = None, columns=None, filter=None) -> pa.Table:
        """Rows of ``split`` (all if None), in shard order, with ``columns`` (all if None)."""
        columns = list(columns) if columns is not None else None
        unknown = [c for c in columns or [] if c not in self.schema.names]
        if unknown:
            raise KeyError(f"{self.url}: no column {', '.join(unknown)} (columns: {', '.join(self.schema.names)})")
        try:
            return self.dataset(split).to_table(columns=columns, filter=filter)
        except (pa.ArrowException, OSError) as e:
            self._blame(split, columns, e)
            raise

    def _blame(self, split, columns, err) -> None:
        """Raise the error of the first shard that fails on its own (naming it)."""
        for path in self.shards(split):
            pf = self._parquet_file(path)
            try:
                pf.read(columns=columns)
            except (pa.ArrowException, OSError) as e:
                raise CorruptShardError(self.name(path), str(e)) from None

    def read_row_group(self, group: RowGroup, columns=None) -> pa.Table:
        """One row group (see :meth:`row_groups`); errors name the shard."""
        pf = self._parquet_file(group.path)
        try:
            return pf.read_row_group(group.index, columns=list(columns) if columns is not None else None)
        except (pa.ArrowException, OSError) as e:
            raise CorruptShardError(self.name(group.path), str(e)) from None

    def to_pandas(self, split: str | None = None, columns=None, **kwargs):
        """As pandas (signals become object columns of float32 arrays; pass ``types_mapper=pd.ArrowDtype``
        to keep them as Arrow lists)."""
        return self.to_table(split, columns).to_pandas(**kwargs)

    def to_numpy(self, column: str = "accel", split: str | None = None) -> np.ndarray:
        """A signal column as a 2-D float32 array ``(rows, n_samples)``; a scalar column as 1-D."""
        col = self.to_table(split, [column])[column]
        if not is_signal(col.type):
            return col.to_numpy()
        values, offsets = flat_signal(col)
        if pa.types.is_fixed_size_list(col.type):
            return values.reshape(-1, col.type.list_size)
        lengths = np.diff(offsets)
        if len(lengths) and (lengths != lengths[0]).any():
            raise ValueError(f"{column}: recordings of different lengths; use flat_signal(to_table(...)[{column!r}])")
        return values.reshape(len(lengths), int(lengths[0]) if len(lengths) else 0)

    def row(self, sample_id: str, split: str | None = None) -> dict:
        """The stored row of ``sample_id`` as a dict: signals as float32 arrays, the rest as Python values
        (``params`` the stored JSON string)."""
        t = self.to_table(split, filter=pc.field("sample_id") == sample_id)
        if t.num_rows != 1:
            raise KeyError(f"{self.url}: {t.num_rows} rows with sample_id {sample_id!r}")
        out = {}
        for name in t.column_names:
            col = t[name]
            out[name] = flat_signal(col)[0] if is_signal(col.type) else col[0].as_py()
        return out

    def counts(self) -> dict[str, dict[str, int]]:
        """``{split: {label_name: rows}}``."""
        out = {}
        for split in self.splits:
            t = self.to_table(split, ["label_name"])
            vc = pc.value_counts(t["label_name"]).to_pylist() if t.num_rows else []
            out[split] = {d["values"]: d["counts"] for d in sorted(vc, key=lambda d: d["values"])}
        return out


def open_dataset(path_or_url, _index: bool = True, checksums: bool = True) -> Dataset:
    """Open a dataset folder (local path or URL); see :class:`Dataset`. ``checksums=False`` skips the check
    of each shard against ``dataset.json`` (a hash of every byte, once per process) for speed."""
    return Dataset(path_or_url, _index=_index, checksums=checksums)


def _refuse_non_dataset(fs: pafs.FileSystem, root: str, shown: str) -> None:
    """:class:`DatasetError` when ``root`` is not a folder, or holds a build that has not finished."""
    kind = fs.get_file_info(root).type
    if kind == pafs.FileType.NotFound:
        raise DatasetError(f"{shown}: no such dataset folder")
    if kind != pafs.FileType.Directory:
        raise DatasetError(f"{shown}: a file, not a dataset folder")
    if exists_in(fs, root, BUILD_MARKER) and not exists_in(fs, root, "dataset.json"):
        manifest = _read(fs, _join(root, BUILD_MANIFEST)).strip() if exists_in(fs, root, BUILD_MANIFEST) else "MANIFEST"
        raise DatasetError(f"{shown}: an unfinished build (no dataset.json yet); "
                           f"run `datagen build {manifest} --out {shown}` again to finish it")


def inspect(path_or_url) -> str:
    """A text report: class x split table, parameter ranges, rows and sizes on disk."""
    d = open_dataset(path_or_url)
    cols = ["split", "label_name", "speed_hz", "load_nm", "fault_size_mm", "fault_severity"]
    t = d.to_table(columns=cols)
    names = d.label_names
    lines = [f"{d.url}  ({_provenance(d.info)})"]
    n = json.loads((d.schema.metadata or {}).get(N_SAMPLES_KEY, b"null"))
    fs = pc.unique(d.to_table(columns=["fs_hz"])["fs_hz"]).to_pylist()
    sig = [f.name for f in d.schema if is_signal(f.type)]
    lines.append(f"signals: {', '.join(sig)}; {n if n else 'variable'} samples at "
                 f"{', '.join(f'{x:g}' for x in sorted(fs))} Hz; sensors: {', '.join(d.sensors) or '?'}")
    split = t["split"].to_numpy(zero_copy_only=False)
    label = t["label_name"].to_numpy(zero_copy_only=False)
    extra = sorted(set(label) - set(names))
    classes = list(names) + extra
    w = max([len("class")] + [len(c) for c in classes] + [len("total")])
    cw = [max(7, len(s)) for s in d.splits]
    lines += ["", "class".ljust(w) + "".join(f"  {s:>{c}}" for s, c in zip(d.splits, cw)) + "    total"]
    for c in classes:
        row = [int(np.sum((split == s) & (label == c))) for s in d.splits]
        lines.append(c.ljust(w) + "".join(f"  {v:>{k}}" for v, k in zip(row, cw)) + f"  {sum(row):>7}")
    tot = [int(np.sum(split == s)) for s in d.splits]
    lines.append("total".ljust(w) + "".join(f"  {v:>{k}}" for v, k in zip(tot, cw)) + f"  {sum(tot):>7}")

    def rng(x):
        x = np.asarray(x, dtype=float)
        return "-" if not len(x) else (f"{x.min():g}" if x.min() == x.max() else f"{x.min():g} .. {x.max():g}")

    lines += ["", "parameter ranges (min .. max)"]
    lines.append("  by split: " + "; ".join(
        f"{s}: speed {rng(t['speed_hz'].to_numpy()[split == s])} Hz, load {rng(t['load_nm'].to_numpy()[split == s])} N·m"
        for s in d.splits))
    imported = (d.info.get("manifest") or {}).get("source") == IMPORTED
    for c in classes:
        m = label == c
        fault = ("size unknown, severity unknown" if imported else
                 f"size {rng(t['fault_size_mm'].to_numpy()[m])} mm, severity {rng(t['fault_severity'].to_numpy()[m])}")
        lines.append(f"  {c.ljust(w)}  {fault}, speed {rng(t['speed_hz'].to_numpy()[m])} Hz, "
                     f"load {rng(t['load_nm'].to_numpy()[m])} N·m")
    lines += ["", "on disk"]
    total = 0
    for s in d.splits:
        sizes = [i.size for i in d.filesystem.get_file_info(d.shards(s))]
        total += sum(sizes)
        lines.append(f"  {s}: {int(np.sum(split == s))} rows in {len(sizes)} shard(s), {_human(sum(sizes))}")
    lines.append(f"  total: {t.num_rows} rows, {_human(total)}")
    return "\n".join(lines)


def _provenance(info: dict) -> str:
    """What ``dataset.json`` says of a dataset's origin, "unknown" for what it does not."""
    if not info:
        return "no dataset.json: splits from the shard names, nothing to check the shards against"
    version = "version unknown" if info.get("version") is None else f"v{info['version']}"
    made = "imported by" if (info.get("manifest") or {}).get("source") == IMPORTED else "built by"
    return f"{info.get('name') or 'unnamed'} {version}, {made} gearbox-datagen {info.get('code_version') or 'unknown'}"


def _human(n: float) -> str:
    for unit in ("B", "KiB", "MiB", "GiB"):
        if n < 1024 or unit == "GiB":
            return f"{n:.0f} {unit}" if unit == "B" else f"{n:.1f} {unit}"
        n /= 1024
    return f"{n:.1f} TiB"
