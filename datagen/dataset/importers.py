"""``datagen import``: measured recordings into the shard schema and layout of a built dataset, so that
a classifier trained on simulated data is evaluated on real data with ``training.evaluate``.

One file is one recording (one row). Readers, chosen by extension or ``format``:

- ``csv`` (also ``.txt``): numeric columns, a header row or none (columns ``0``, ``1``...); comma,
  semicolon, tab or space separated.
- ``mat``: MATLAB v4-v7.2 files (``scipy.io.loadmat``); struct fields are reached with dots, e.g. the
  MFPT layout ``--key bearing.gs --fs-key bearing.sr``. v7.3 (HDF5) files are refused.
- ``wav``: PCM or float WAV; integer samples scaled to [-1, 1); the file's rate is the sample rate.
- ``npy`` (one array), ``npz`` (named arrays).

``key`` picks the variable or column (default: the only numeric array of more than one element);
``channel`` a column of a 2-D array (samples along the longer axis). ``fs_hz`` is given or read from
the file (``fs_key`` or the WAV header; both must agree); ``speed_hz`` and ``load_nm`` are given. The
tacho column is a once-per-revolution pulse train: the file's ``tacho_key`` signal scaled to 0..1, or
synthesised at the constant ``speed_hz`` (as the simulator draws it). ``scale`` multiplies the signal
(9.80665 turns g into m/s^2, the simulator's unit). Numeric fault fields the recording does not
document are 0; ``fault_type`` defaults to ``unknown``.

Signals are variable-length ``list<float32>`` unless ``length`` cuts or zero-pads every recording to a
fixed number of samples. Importing into an existing imported dataset adds recordings (the label map is
extended, every split rewritten); a ``sample_id`` already there is refused unless ``overwrite``
replaces it, and the same file content twice (sha256) is always refused, so that one recording never
lands in two splits. Everything is read and checked before anything is written.

A listing (CSV or YAML list of mappings) gives one recording per line: ``file`` (relative to the
listing) and any of ``label split fs_hz speed_hz load_nm format key fs_key channel tacho_key fault_type
scale sample_id``; other columns are kept in ``params.metadata``. A split ``val`` is written as ``validation``. Values missing from a line come from
the command line.
"""
from __future__ import annotations

import csv
import difflib
import hashlib
import json
import math
import re
from dataclasses import dataclass, field, fields, replace
from pathlib import Path

import numpy as np

from ..inputs import YAMLProblem, read_yaml
from ..progress import progress as bar_of
from . import storage
from .spec import split_name

FORMATS = {".csv": "csv", ".txt": "csv", ".mat": "mat", ".wav": "wav", ".npy": "npy", ".npz": "npz"}
SOURCE = storage.IMPORTED


@dataclass(frozen=True)
class Source:
    """One file to import and what the user says about it."""

    file: str
    label: str | None = None
    split: str = "test"
    fs_hz: float | None = None
    speed_hz: float | None = None
    load_nm: float | None = None
    format: str | None = None
    key: str | None = None
    fs_key: str | None = None
    channel: int | None = None
    tacho_key: str | None = None
    fault_type: str = "unknown"
    scale: float = 1.0
    sample_id: str | None = None
    metadata: dict = field(default_factory=dict)


_NUMERIC = {"fs_hz": float, "speed_hz": float, "load_nm": float, "channel": int, "scale": float}


def read_listing(path, defaults: Source) -> list[Source]:
    """The sources of a CSV or YAML listing; values missing from a line come from ``defaults``."""
    path = Path(path)
    if not path.is_file():
        raise ValueError(f"{path}: no such listing")
    if path.suffix.lower() in (".yaml", ".yml"):
        try:
            items = read_yaml(path.read_text())
        except YAMLProblem as e:
            raise ValueError(f"{path}: {e}") from None
        if not isinstance(items, list) or not all(isinstance(i, dict) for i in items):
            raise ValueError(f"{path}: expected a YAML list of mappings (file, label, ...)")
    else:
        with open(path, newline="") as f:
            items = list(csv.DictReader(f))
    names = {f.name for f in fields(Source)} - {"metadata"}
    _refuse_misspelled({str(k).strip() for item in items for k in item if k is not None} - names, names, path)
    out = []
    for n, item in enumerate(items, start=1):
        where = f"{path}, recording {n}"
        given = {str(k).strip(): v for k, v in item.items() if k is not None and v not in (None, "")}
        if "file" not in given:
            raise ValueError(f"{where}: no 'file'")
        values = {}
        for k, v in given.items():
            if k in _NUMERIC:
                try:
                    values[k] = _NUMERIC[k](v)
                except (TypeError, ValueError):
                    raise ValueError(f"{where}: {k}: expected a number, got {v!r}") from None
            elif k in names:
                values[k] = str(v)
        values["file"] = str(path.parent / values["file"])
        meta = {k: v for k, v in given.items() if k not in names}
        out.append(replace(defaults, **values, metadata=defaults.metadata | meta))
    return out


def _refuse_misspelled(unknown: set[str], names: set[str], path: Path) -> None:
    """A listing column that is no field but looks like one (``lable``) is a mistake, not metadata."""
    for column in sorted(unknown):
        near = difflib.get_close_matches(column.lower(), sorted(names), n=1, cutoff=0.75)
        if near:
            raise ValueError(f"{path}: unknown column {column!r}: did you mean {near[0]!r}? (columns: "
                             f"{', '.join(sorted(names))}; others are kept as metadata)")


# ------------------------------------------------------------------------------------------------ readers


def _flatten(value, prefix: str, out: dict) -> None:
    if isinstance(value, dict):
        for k, v in value.items():
            if not k.startswith("__"):
                _flatten(v, f"{prefix}.{k}" if prefix else k, out)
    else:
        out[prefix] = value


def _read_csv(path: Path) -> dict:
    import pandas as pd

    with open(path, newline="") as f:
        head = f.readline()
    try:
        delimiter = csv.Sniffer().sniff(head, delimiters=",;\t ").delimiter
    except csv.Error:
        delimiter = ","
    tokens = [t.strip() for t in head.strip().split(delimiter) if t.strip()]
    header = None if all(_is_number(t) for t in tokens) else 0
    frame = pd.read_csv(path, sep=r"\s+" if delimiter == " " else delimiter, header=header)
    for c in frame.columns:
        _refuse_text_among_numbers(frame[c], path)
    return {str(c): frame[c].to_numpy() for c in frame.columns}


def _refuse_text_among_numbers(column, path: Path) -> None:
    """A CSV column of numbers with a value that is not one names its row and value (a column of text
    only, e.g. a comment, is left alone: it is not a signal)."""
    import pandas as pd

    if pd.api.types.is_numeric_dtype(column):
        return
    numbers = pd.to_numeric(column, errors="coerce")
    bad = numbers.isna() & column.notna()
    if bad.all():
        return
    row = int(bad.to_numpy().argmax())
    raise ValueError(f"{path}: column {str(column.name)!r}, data row {row + 1}: {column.iloc[row]!r} is not a number")


def _is_number(text: str) -> bool:
    try:
        float(text)
        return True
    except ValueError:
        return False


def _read_mat(path: Path) -> dict:
    from scipy.io import loadmat

    try:
        data = loadmat(path, simplify_cells=True)
    except NotImplementedError:
        raise ValueError(f"{path}: MATLAB v7.3 (HDF5) files are not supported; save it with -v7") from None
    out = {}
    _flatten(data, "", out)
    return out


def _read_wav(path: Path) -> tuple[dict, float]:
    from scipy.io import wavfile

    rate, data = wavfile.read(path)
    if data.dtype == np.uint8:
        x = (data.astype(np.float64) - 128.0) / 128.0
    elif np.issubdtype(data.dtype, np.integer):
        x = data.astype(np.float64) / float(-np.iinfo(data.dtype).min)
    else:
        x = data.astype(np.float64)
    return {"audio": x}, float(rate)


def read_variables(path, format: str | None = None) -> tuple[dict, float | None, str]:
    """``(variables, sample rate in the file or None, format)`` of a recording file: every named array
    (CSV columns, MATLAB variables and struct fields with dotted names, npz members)."""
    path = Path(path)
    fmt = format or FORMATS.get(path.suffix.lower())
    if fmt not in FORMATS.values():
        raise ValueError(f"{path}: unknown format {fmt or path.suffix!r}; give --format "
                         f"({', '.join(sorted(set(FORMATS.values())))})")
    if not path.is_file():
        raise ValueError(f"{path}: no such file")
    try:
        if fmt == "csv":
            return _read_csv(path), None, fmt
        if fmt == "mat":
            return _read_mat(path), None, fmt
        if fmt == "wav":
            return (*_read_wav(path), fmt)
        if fmt == "npy":
            return {"array": np.load(path, allow_pickle=False)}, None, fmt
        with np.load(path, allow_pickle=False) as z:
            return {k: z[k] for k in z.files}, None, fmt
    except (OSError, ValueError, TypeError) as e:
        if isinstance(e, ValueError) and str(e).startswith(str(path)):
            raise
        raise ValueError(f"{path}: cannot read as {fmt}: {e}") from None


def _numeric(v) -> np.ndarray | None:
    a = np.asarray(v) if not isinstance(v, str) else None
    return a if a is not None and a.dtype.kind in "iuf" else None


def pick_signal(variables: dict, key: str | None, channel: int | None, where: str) -> tuple[np.ndarray, str]:
    """One 1-D float64 signal from ``variables``: ``key``, else the only numeric array of more than one
    element; a 2-D array's ``channel`` (samples along the longer axis)."""
    arrays = {k: a for k, v in variables.items() if (a := _numeric(v)) is not None and a.size > 1}
    if key is None:
        if len(arrays) != 1:
            found = ", ".join(f"{k} {arrays[k].shape}" for k in arrays) or "none"
            raise ValueError(f"{where}: {'several' if arrays else 'no'} numeric arrays ({found}); choose one with --key")
        key = next(iter(arrays))
    elif key not in variables:
        raise ValueError(f"{where}: no variable {key!r} (found: {', '.join(variables) or 'none'})")
    elif key not in arrays:
        raise ValueError(f"{where}: {key!r} is not a numeric array of more than one element")
    a = arrays[key]
    if a.ndim == 2:
        a = a if a.shape[0] >= a.shape[1] else a.T
        if a.shape[1] == 1:
            a = a[:, 0]
        elif channel is None:
            raise ValueError(f"{where}: {key!r} has {a.shape[1]} channels; choose one with --channel")
        elif not 0 <= channel < a.shape[1]:
            raise ValueError(f"{where}: channel {channel} of {key!r}, which has {a.shape[1]}")
        else:
            a = a[:, channel]
    elif a.ndim != 1:
        raise ValueError(f"{where}: {key!r} has shape {a.shape}; expected 1-D or 2-D")
    a = a.astype(np.float64)
    if not np.isfinite(a).all():
        raise ValueError(f"{where}: {key!r} holds NaN or Inf at sample {int(np.flatnonzero(~np.isfinite(a))[0])}")
    return a, key


def _scalar(variables: dict, key: str, where: str) -> float:
    a = _numeric(variables.get(key)) if key in variables else None
    if a is None or a.size != 1:
        raise ValueError(f"{where}: --fs-key {key!r} is not a number in the file")
    return float(a.reshape(-1)[0])


# ------------------------------------------------------------------------------------------------ rows


def recording_row(src: Source, length: int | None = None) -> dict:
    """The row of one source (without ``index`` and ``label``, set when the dataset is assembled)."""
    path = Path(src.file)
    variables, file_fs, fmt = read_variables(path, src.format)
    where = str(path)
    x, key = pick_signal(variables, src.key, src.channel, where)
    if src.fs_key is not None:
        file_fs = _scalar(variables, src.fs_key, where)
    if src.fs_hz is not None and file_fs is not None and not math.isclose(src.fs_hz, file_fs, rel_tol=1e-9):
        raise ValueError(f"{where}: --fs {src.fs_hz:g} Hz contradicts the file's {file_fs:g} Hz")
    fs = src.fs_hz if src.fs_hz is not None else file_fs
    for name, value in (("sample rate (--fs or --fs-key)", fs), ("speed (--speed-hz)", src.speed_hz),
                        ("load (--load-nm)", src.load_nm), ("label (--label)", src.label)):
        if value is None:
            raise ValueError(f"{where}: no {name}")
    if not fs > 0 or not src.speed_hz > 0:
        raise ValueError(f"{where}: the sample rate and the speed must be positive")
    x = x * src.scale
    if src.tacho_key is not None:
        t, _ = pick_signal(variables, src.tacho_key, src.channel, where)
        if len(t) != len(x):
            raise ValueError(f"{where}: tacho {src.tacho_key!r} has {len(t)} samples, the signal {len(x)}")
        span = t.max() - t.min()
        tacho = (t - t.min()) / span if span > 0 else np.zeros_like(t)
    else:
        from ..sim.sensors import tacho_pulses

        tacho = tacho_pulses(lambda tt: src.speed_hz * tt, np.arange(len(x)) / fs, fs)
    n = len(x)
    if length is not None:
        x, tacho = (np.pad(s[:length], (0, max(0, length - n))) for s in (x, tacho))
    healthy = src.fault_type == "healthy"
    digest = hashlib.sha256(path.read_bytes()).hexdigest()
    params = {"source": {"file": str(path), "sha256": digest, "format": fmt, "key": key, "channel": src.channel,
                         "fs_key": src.fs_key, "scale": src.scale, "samples": n},
              "tacho": f"measured ({src.tacho_key})" if src.tacho_key else f"synthesised at {src.speed_hz:g} Hz",
              "imported_by": SOURCE, "metadata": src.metadata}
    if length is not None:
        params["source"]["length"] = {"cut": max(0, n - length), "padded": max(0, length - n)}
    return {"sample_id": src.sample_id or path.stem, "split": split_name(src.split), "label_name": src.label,
            "fault_type": src.fault_type, "fault_component": "none" if healthy else "unknown",
            "fault_extent": "none" if healthy else "unknown",
            **{k: 0.0 for k in ("fault_size_mm", "fault_depth_mm", "fault_severity")},
            "speed_hz": float(src.speed_hz), "load_nm": float(src.load_nm), "fs_hz": float(fs), "seed": 0,
            "run_id": "none", "step": 0, "params": params, "accel": x.astype(np.float32),
            "tacho": tacho.astype(np.float32)}


def _existing(out) -> tuple[list[dict], dict, object]:
    """Rows, index (``dataset.json``) and schema of the imported dataset at ``out`` ([], {} and None if
    there is none)."""
    if not storage.listdir(f"{out}/data"):
        return [], {}, None
    ds = storage.open_dataset(out)
    if (ds.info.get("manifest") or {}).get("source") != SOURCE:
        raise ValueError(f"{out}: holds a dataset that was not made by datagen import; import elsewhere")
    table = ds.to_table()
    signals = [f.name for f in ds.schema if storage.is_signal(f.type)]
    columns = {c: (storage.flat_signal(table[c]) if c in signals else table[c].to_pylist()) for c in table.column_names}
    rows = []
    for i in range(table.num_rows):
        rows.append({c: (v[0][v[1][i]:v[1][i + 1]] if c in signals else v[i]) for c, v in columns.items()})
        rows[-1]["split"] = split_name(rows[-1]["split"])  # a dataset imported as "val" is rewritten as "validation"
    return rows, ds.info, ds.schema


def import_recordings(sources: list[Source], out, *, name: str | None = None, length: int | None = None,
                      sensor: str = "measured", overwrite: bool = False, progress: bool = True) -> dict:
    """Convert ``sources`` into (or add them to) the dataset at ``out``; returns a summary
    ``{"out", "imported", "replaced", "rows", "splits", "label_names", "metadata_columns"}``.
    ``progress``: a bar over the files read."""
    if not sources:
        raise ValueError("import: no files")
    if length is not None and length < 1:
        raise ValueError(f"import: --length must be positive, not {length}")
    for s in sources:
        storage.shard_name(s.split, 0, 1)  # the split name rule
    with bar_of(sources, desc="reading", unit="file", enabled=progress) as bar:
        new = [recording_row(s, length) for s in bar]
    ids = [r["sample_id"] for r in new]
    dup = sorted({i for i in ids if ids.count(i) > 1})
    if dup:
        raise ValueError(f"import: several files give sample_id {', '.join(dup)}; set sample_id in a listing")
    old, info, schema = _existing(out)
    wanted = storage.row_schema(length, [sensor])
    if schema is not None and (storage.schema_sensors(schema) != [sensor] or schema.field("accel").type != wanted.field("accel").type):
        raise ValueError(f"{out}: its recordings are {schema.field('accel').type} of sensor "
                         f"{storage.schema_sensors(schema)}; import with the same --length and --sensor")
    clash = [r["sample_id"] for r in old if r["sample_id"] in set(ids)]
    if clash and not overwrite:
        raise ValueError(f"{out}: already holds {', '.join(clash[:5])}; --overwrite replaces them")
    old = [r for r in old if r["sample_id"] not in set(ids)]
    seen = {json.loads(r["params"])["source"]["sha256"]: r["sample_id"] for r in old}
    for r in new:
        sha = r["params"]["source"]["sha256"]
        if sha in seen:
            raise ValueError(f"{r['params']['source']['file']}: the same content as {seen[sha]}: "
                             "one recording must not be imported twice")
        seen[sha] = r["sample_id"]
    names = list(info.get("label_names", []))
    names += [n for n in dict.fromkeys(r["label_name"] for r in new) if n not in names]
    rows = old + new
    next_index = max((r["index"] for r in old), default=-1) + 1
    for r in new:
        r["index"], next_index = next_index, next_index + 1
    for r in rows:
        r["label"] = names.index(r["label_name"])
    schema = storage.row_schema(length, [sensor], label_names=names)
    name = name or info.get("name") or Path(str(out).rstrip("/")).name
    if not re.fullmatch(r"[A-Za-z0-9_.-]+", name):
        raise ValueError(f"import: dataset name {name!r}: letters, digits, '_', '.' and '-' only")
    written = _write_splits(out, rows, schema)
    entries = [{"sample_id": r["sample_id"], "split": r["split"], "label": r["label_name"],
                **{k: r["params"]["source"][k] for k in ("file", "sha256", "format", "key")},
                "fs_hz": r["fs_hz"], "speed_hz": r["speed_hz"], "load_nm": r["load_nm"]} for r in new]
    kept = [e for e in info.get("manifest", {}).get("imports", []) if e["sample_id"] not in set(ids)]
    manifest = {"name": name, "version": None, "source": SOURCE,
                "description": "Measured recordings converted by datagen import (one row per file).",
                "imports": kept + entries}
    storage.write_metadata(out, manifest, names, schema, summary={"recordings": len(rows)})
    meta = sorted({k for s in sources for k in s.metadata})
    return {"out": str(out), "imported": len(new), "replaced": len(clash), "rows": len(rows),
            "splits": {s: sum(1 for r in rows if r["split"] == s) for s in written}, "label_names": names,
            "metadata_columns": meta}


def _write_splits(out, rows: list[dict], schema) -> list[str]:
    """Write every split's rows as shards of at most ``storage.SHARD_BYTES`` of signal, delete the other shard
    files of ``out/data``; returns the splits."""
    splits = list(dict.fromkeys(r["split"] for r in rows))
    paths = []
    for split in splits:
        part = [r for r in rows if r["split"] == split]
        chunks, size = [[]], 0
        for r in part:
            b = 4 * (len(r["accel"]) + len(r["tacho"]))
            if chunks[-1] and size + b > storage.SHARD_BYTES:
                chunks.append([])
                size = 0
            chunks[-1].append(r)
            size += b
        for i, chunk in enumerate(chunks):
            rel = storage.shard_name(split, i, len(chunks))
            storage.write_shard(f"{out}/{rel}", chunk, schema)
            paths.append(rel)
    for f in storage.listdir(f"{out}/data"):
        if f"data/{f}" not in paths and storage.SHARD_RE.match(f):
            storage.remove_tree(f"{out}/data/{f}")
    return splits


def sources_from(files: list[str], listing: str | None, defaults: Source) -> list[Source]:
    """The sources of a command line: ``files`` with the ``defaults``, then the lines of ``listing``."""
    out = [replace(defaults, file=f) for f in files]
    if listing is not None:
        out += read_listing(listing, defaults)
    return out
