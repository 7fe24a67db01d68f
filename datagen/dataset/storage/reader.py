"""The reader: :class:`Dataset` over the shards of a dataset (local path or URL), each checked against
``dataset.json`` before it is first read, and the signals as NumPy arrays."""
from __future__ import annotations

import json
import os
from dataclasses import dataclass

import numpy as np
import pyarrow as pa
import pyarrow.compute as pc
import pyarrow.dataset as pds
import pyarrow.fs as pafs
import pyarrow.parquet as pq

from ..spec import split_name
from .errors import CorruptShardError, DatasetError, MissingShardError
from .files import exists_in, join, read_text_in, resolve, user_path
from .layout import BUILD_MANIFEST, BUILD_MARKER, scan_shards, split_key
from .schema import HF_KEY, is_signal, schema_sensors
from .shards import shard_problem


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
    """A dataset written by this package (or any folder of ``data/<split>-xxxxx-of-xxxxx.parquet``), read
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
        self._listed = {join(self.root, s["path"]): s for s in self.info.get("shards", [])}
        if self._listed:
            self._shards = [(s["split"], path) for path, s in self._listed.items()]
        else:
            found, _ = scan_shards(self.filesystem, self.root)
            self._shards = [(s["split"], join(self.root, s["path"])) for s in found]
        if not self._shards:
            raise DatasetError(f"{self.url}: not a dataset: no shards (data/<split>-xxxxx-of-xxxxx.parquet)")
        self.splits = sorted({sp for sp, _ in self._shards}, key=split_key)
        self._schema = None
        self._format = pds.ParquetFileFormat(
            default_fragment_scan_options=pds.ParquetFragmentScanOptions(page_checksum_verification=True))

    def _read_info(self) -> dict:
        path = join(self.root, "dataset.json")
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
        return user_path(self._prefix, path)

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
        manifest = read_text_in(fs, join(root, BUILD_MANIFEST)).strip() if exists_in(fs, root, BUILD_MANIFEST) else "MANIFEST"
        raise DatasetError(f"{shown}: an unfinished build (no dataset.json yet); "
                           f"run `datagen build {manifest} --out {shown}` again to finish it")
