"""The names of a dataset's files: shards ``data/<split>-<i:05d>-of-<n:05d>.parquet`` (and the scan that
finds them), the markers of an unfinished build, the order of splits."""
from __future__ import annotations

import re

from ..spec import SPLITS, split_name
from .files import join, list_files

SHARD_RE = re.compile(r"^(?P<split>\w+(?:\.\w+)*)-(?P<i>\d{5})-of-(?P<n>\d{5})\.parquet$")
BUILD_MARKER = ".build/manifest.sha256"  # present while a build is unfinished (datagen.dataset.runner)
BUILD_MANIFEST = ".build/manifest.path"  # the manifest file of that build, to say how to finish it


def shard_name(split: str, i: int, n: int) -> str:
    """``data/<split>-<i:05d>-of-<n:05d>.parquet``, relative to the dataset root."""
    if not re.fullmatch(r"\w+(?:\.\w+)*", split):
        raise ValueError(f"split name {split!r}: letters, digits, '_' and '.' only (the Hugging Face rule)")
    if not 0 <= i < n <= 99999:
        raise ValueError(f"shard {i} of {n}: need 0 <= i < n <= 99999")
    return f"data/{split}-{i:05d}-of-{n:05d}.parquet"


def split_key(split: str):
    """train, validation (or its alias val), test, then any other split by name."""
    name = split_name(split)
    return (SPLITS.index(name), split) if name in SPLITS else (len(SPLITS), split)


def scan_shards(fs, root) -> tuple[list[dict], list[str]]:
    """Shard files under data/ (hidden files ignored) and the problems of the naming (missing, mixed n)."""
    shards, problems, by_split = [], [], {}
    for info in list_files(fs, join(root, "data")):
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
    shards.sort(key=lambda s: (split_key(s["split"]), s["path"]))
    return shards, problems
