"""One Parquet shard file: written from rows or row groups, read back, checked against its index entry.

A shard holds about ``SHARD_BYTES`` of signals (a builder's choice: see datagen.dataset.runner and the
importer). Shards are written atomically (temporary name in the same folder, then rename), byte-for-byte
deterministic for the same rows (no timestamps; the writer's ``created_by`` is fixed by the pyarrow
version), with BYTE_STREAM_SPLIT and no dictionary on the signals (about 20 % smaller than plain zstd on
noise-like float32), page CRCs (a flipped byte is an error, not a silently wrong value) and row groups of
about ``row_group_bytes`` of uncompressed data (32 MiB by default: a DataLoader worker's unit of work).
"""
from __future__ import annotations

import math
import posixpath

import pyarrow as pa
import pyarrow.fs as pafs
import pyarrow.parquet as pq

from .errors import CorruptShardError, MissingShardError
from .files import delete_quietly, resolve, sha256_file, tmp_name, user_path
from .schema import is_signal
from .table import rows_to_table

ROW_GROUP_BYTES = 32 * 2**20  # uncompressed bytes per row group (the signals dominate)
# float32 signals per shard, uncompressed: about 160 MB on disk with one accelerometer and its tacho (the
# accelerations compress to ~83 %, the tacho to almost nothing), more with more sensors; Hugging Face
# recommends 100-500 MB per Parquet file
SHARD_BYTES = 384 * 2**20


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
    tmp = tmp_name(path)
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
        delete_quietly(fs, tmp)
        raise
    return {"path": user_path(prefix, path), "rows": rows, "bytes": size, "sha256": digest}


def read_shard(path_or_uri) -> pa.Table:
    """Every row of one shard file (page checksums verified); errors name the file."""
    fs, path, prefix = resolve(path_or_uri)
    try:
        return pq.ParquetFile(fs.open_input_file(path), page_checksum_verification=True).read()
    except FileNotFoundError:
        raise MissingShardError(user_path(prefix, path)) from None
    except (pa.ArrowException, OSError) as e:
        raise CorruptShardError(user_path(prefix, path), str(e)) from None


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
