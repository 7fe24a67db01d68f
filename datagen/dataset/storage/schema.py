"""The Arrow schema of one row per recording, and the same columns as Hugging Face ``datasets`` features.

Signals (``accel``, ``accel_<sensor>``, ``tacho``) are ``fixed_size_list<float32>[n_samples]``: every
recording of a dataset has the same duration and rate, so the fixed size is free, lets pyarrow, polars and
``datasets`` hand back 2-D float32 arrays without copying or stacking, and is declared to ``datasets`` as
``Sequence(float32, length=n)``. ``row_schema(None, ...)`` gives variable ``list<float32>`` for datasets
whose recordings differ in length; every reader of this package handles both.
"""
from __future__ import annotations

import json

import pyarrow as pa

from ...io import LABELS, SENSORS_KEY

N_SAMPLES_KEY = b"datagen.n_samples"  # the fixed signal length ("null" for variable-length lists)
HF_KEY = b"huggingface"  # features as `datasets` embeds them, so a lone shard still loads with ClassLabel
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


def hf_features_yaml(schema: pa.Schema, label_names: list[str]) -> list[dict]:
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
