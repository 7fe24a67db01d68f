"""``README.md``, the Hugging Face dataset card: features and split sizes in its YAML header, then the
classes, the columns and how to load the dataset."""
from __future__ import annotations

import json

import pyarrow as pa
import pyarrow.parquet as pq
import yaml

from .files import join, resolve, write_bytes
from .index import write_index
from .layout import scan_shards, split_key
from .reader import open_dataset
from .schema import BASE_COLUMNS, N_SAMPLES_KEY, hf_features_yaml, is_signal, schema_sensors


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
    splits = sorted(counts, key=split_key)
    raw, disk = {s: 0 for s in splits}, {s: 0 for s in splits}
    for s in scan_shards(fs, root)[0]:
        if s["split"] in raw:
            meta = pq.ParquetFile(fs.open_input_file(join(root, s["path"]))).metadata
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
            "features": hf_features_yaml(schema, list(label_names)),
            "splits": [{"name": s, "num_bytes": raw[s], "num_examples": int(sum(counts[s].values()))} for s in splits],
            "download_size": sum(disk.values()),
            "dataset_size": sum(raw.values()),
        },
    }
    meta = schema.metadata or {}
    n = json.loads(meta.get(N_SAMPLES_KEY, b"null"))
    sensors = schema_sensors(schema)
    from ... import __version__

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
    write_bytes(fs, join(root, "README.md"), text.encode())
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
