"""Dataset storage: Parquet shards in the Hugging Face layout, the dataset card, the index and the reader.

Layout of a dataset ``<out>`` (a local path or any pyarrow/fsspec URL: ``s3://``, ``gs://``, ``memory://``...)::

    <out>/data/<split>-<i:05d>-of-<n:05d>.parquet   one row per recording, zstd
    <out>/README.md                                  dataset card; its YAML header declares the features
    <out>/dataset.json                               manifest, schema, label map, counts, sha256 per shard

One job per module; import the names from here, the package's public face:

- ``files``: local paths and URLs as pyarrow filesystems, atomic writes, small text files, hashes
- ``errors``: a path that is not a readable dataset, a missing or corrupt shard
- ``layout``: the shard names and their scan, the markers of an unfinished build, the order of splits
- ``schema``: the Arrow schema of a row and its Hugging Face features
- ``table``: the row of a recording, rows to a checked Arrow table
- ``shards``: writing and reading one shard file, a shard against its index entry
- ``index``: ``dataset.json`` and the check of the shards against it
- ``card``: ``README.md``, the dataset card
- ``reader``: :class:`Dataset`, :func:`open_dataset`
- ``overview``: the text report of ``datagen inspect``

No physics here.
"""
from ...io import LABELS, SENSORS_KEY
from ..spec import SPLITS, split_name
from .card import write_card, write_metadata
from .errors import CorruptShardError, DatasetError, MissingShardError
from .files import (exists, exists_in, is_file, listdir, read_text, remove_temporaries, remove_tree, resolve,
                    sha256_file, write_text)
from .index import FORMAT, IMPORTED, class_counts, verify_checksums, write_index
from .layout import BUILD_MANIFEST, BUILD_MARKER, SHARD_RE, shard_name
from .overview import inspect
from .reader import Dataset, RowGroup, flat_signal, open_dataset
from .schema import BASE_COLUMNS, HF_KEY, N_SAMPLES_KEY, is_signal, row_schema, schema_sensors, signal_columns
from .shards import ROW_GROUP_BYTES, SHARD_BYTES, read_shard, shard_problem, write_row_groups, write_shard
from .table import NON_FINITE_OK, row_from_recording, rows_to_table

__all__ = [
    "LABELS", "SENSORS_KEY", "SPLITS", "split_name",
    "write_card", "write_metadata",
    "CorruptShardError", "DatasetError", "MissingShardError",
    "exists", "exists_in", "is_file", "listdir", "read_text", "remove_temporaries", "remove_tree", "resolve",
    "sha256_file", "write_text",
    "FORMAT", "IMPORTED", "class_counts", "verify_checksums", "write_index",
    "BUILD_MANIFEST", "BUILD_MARKER", "SHARD_RE", "shard_name",
    "inspect",
    "Dataset", "RowGroup", "flat_signal", "open_dataset",
    "BASE_COLUMNS", "HF_KEY", "N_SAMPLES_KEY", "is_signal", "row_schema", "schema_sensors", "signal_columns",
    "ROW_GROUP_BYTES", "SHARD_BYTES", "read_shard", "shard_problem", "write_row_groups", "write_shard",
    "NON_FINITE_OK", "row_from_recording", "rows_to_table",
]
