"""Rows to an Arrow table of the schema: the row of one recording, and the checks of every row (missing or
unknown columns, nulls, signal lengths, NaN/Inf) before anything is written."""
from __future__ import annotations

import json
import math

import numpy as np
import pyarrow as pa

from ...io import LABELS
from .schema import is_signal, signal_columns

_DEFAULTS = {"run_id": "none", "step": 0, "snr_db": math.nan, "fault_visibility": math.nan}
# derived columns where NaN means unknown (a measured recording, a simulator without the check) and
# +Inf a signal without any noise; every other float column refuses NaN/Inf
NON_FINITE_OK = ("snr_db", "fault_visibility")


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
