"""The text report of ``datagen inspect``: classes by split, parameter ranges, sizes on disk."""
from __future__ import annotations

import json

import numpy as np
import pyarrow.compute as pc

from .index import IMPORTED
from .reader import open_dataset
from .schema import N_SAMPLES_KEY, is_signal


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
