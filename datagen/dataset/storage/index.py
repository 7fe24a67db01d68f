"""``dataset.json``, the index: manifest, schema, label map, counts, and the size and sha256 of every shard;
and the check of the shards against it."""
from __future__ import annotations

import json

import pyarrow as pa
import pyarrow.parquet as pq

from ...progress import progress as bar_of
from .errors import CorruptShardError
from .files import join, list_files, resolve, sha256_file, user_path, write_bytes
from .layout import scan_shards, split_key
from .reader import open_dataset
from .schema import N_SAMPLES_KEY, schema_sensors
from .shards import shard_problem

FORMAT = "gearbox-datagen/2"  # 2: snr_db and fault_visibility columns
IMPORTED = "datagen import"  # manifest.source of measured recordings (their fault sizes are not known)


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
    shards_found, problems = scan_shards(fs, root)
    if shards is not None:
        found = {s["path"]: s for s in shards_found}
        missing = [p for p in shards if p not in found]
        if missing:
            problems.append("missing " + ", ".join(missing))
        shards_found = [found[p] for p in shards if p in found]
        shards_found.sort(key=lambda s: (split_key(s["split"]), s["path"]))
    shards = shards_found
    if problems:
        raise ValueError(f"{user_path(prefix, root)}: " + "; ".join(problems))
    if not shards:
        raise ValueError(f"{user_path(prefix, root)}: no shards in data/")
    for s in shards:
        full = join(root, s["path"])
        try:
            s["rows"] = pq.ParquetFile(fs.open_input_file(full)).metadata.num_rows
        except (pa.ArrowException, OSError) as e:
            raise CorruptShardError(user_path(prefix, full), str(e)) from None
        s["sha256"] = sha256_file(full, fs)
    if schema is None:
        schema = pq.read_schema(fs.open_input_file(join(root, shards[0]["path"])))
    if counts is None:
        counts = open_dataset(out, _index=False).counts()
    if code_version is None:
        from ... import __version__ as code_version
    splits = sorted({s["split"] for s in shards}, key=split_key)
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
    write_bytes(fs, join(root, "dataset.json"), (json.dumps(index, indent=2, default=str) + "\n").encode())
    return index


def verify_checksums(out, progress: bool = False) -> list[str]:
    """Problems of the shards against ``dataset.json``: missing, extra, modified (size or sha256);
    ``progress``: a bar over the shards hashed."""
    fs, root, prefix = resolve(out)
    try:
        with fs.open_input_stream(join(root, "dataset.json")) as f:
            index = json.loads(f.read())
    except (OSError, pa.ArrowException, FileNotFoundError):
        return [f"{user_path(prefix, root)}: no readable dataset.json"]
    except ValueError as e:
        return [f"{user_path(prefix, root)}/dataset.json: not JSON ({e})"]
    problems = []
    listed = {s["path"]: s for s in index.get("shards", [])}
    present = {f"data/{i.base_name}": i for i in list_files(fs, join(root, "data"))}
    with bar_of(listed.items(), total=len(listed), desc="checksums", unit="shard", enabled=progress) as bar:
        for rel, s in bar:
            problem = shard_problem(fs, present.get(rel) or fs.get_file_info(join(root, rel)), s)
            if problem:
                problems.append(f"missing: {rel}" if problem == "missing" else f"modified: {rel} ({problem})")
    for rel in sorted(set(present) - set(listed)):
        problems.append(f"extra: {rel}")
    return problems
