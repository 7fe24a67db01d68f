"""On-disk cache of reduced models: computed once per geometry, mesh and reduction settings.

The key is the SHA-256 of the settings (dataclasses by their fields, in canonical JSON) and of the
source of this package, so that a change of the meshing or reduction code invalidates old entries.
Entries are ``.npz`` files of :func:`datagen.fe.matrices_io.write_superelement` (or of the
``write`` function given to :func:`cached`, e.g. :func:`datagen.fe.frf.write_modal_model`) in
``$GEARBOX_DATAGEN_CACHE`` or else ``$XDG_CACHE_HOME/gearbox-datagen/fe`` (``~/.cache/...``).
Concurrent workers are safe: the first to need an entry computes it under an exclusive file lock
while the others wait for it, and every entry is written to a temporary file and renamed.
"""
from __future__ import annotations

import dataclasses
import functools
import hashlib
import json
import os
from collections.abc import Callable
from pathlib import Path
from typing import Any

from .matrices_io import read_superelement, write_superelement
from .model import Superelement

try:
    import fcntl
except ImportError:  # Windows: no lock, entries may be computed twice but never read half-written
    fcntl = None

ENV = "GEARBOX_DATAGEN_CACHE"


def cache_dir() -> Path:
    if os.environ.get(ENV):
        return Path(os.environ[ENV])
    return Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "gearbox-datagen" / "fe"


def _canonical(obj):
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        return {"__class__": type(obj).__name__, **{f.name: _canonical(getattr(obj, f.name))
                                                     for f in dataclasses.fields(obj)}}
    if isinstance(obj, dict):
        return {str(k): _canonical(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_canonical(v) for v in obj]
    if isinstance(obj, float):
        return repr(obj)
    if obj is None or isinstance(obj, (bool, int, str)):
        return obj
    raise TypeError(f"cache key: cannot hash a {type(obj).__name__}")


@functools.cache
def _code_digest() -> str:
    h = hashlib.sha256()
    for path in sorted(Path(__file__).parent.glob("*.py")):
        h.update(path.name.encode())
        h.update(path.read_bytes())
    return h.hexdigest()


def cache_key(settings) -> str:
    """SHA-256 hex digest of ``settings`` (nested dataclasses, dicts, sequences, numbers, strings)
    and of this package's code."""
    text = json.dumps({"settings": _canonical(settings), "code": _code_digest()}, sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()


def cached(settings, build: Callable[[], Superelement | Any], directory=None, *,
           write: Callable[[Path, Any], None] = write_superelement,
           read: Callable[[Path], Any] = read_superelement) -> Superelement | Any:
    """The superelement stored under ``settings``, built by ``build()`` and stored if absent.

    ``write(path, obj)`` and ``read(path)`` store and load other payloads (an ``.npz`` file each,
    as :func:`datagen.fe.frf.write_modal_model` and ``read_modal_model``); ``read`` returns
    what is stored."""
    root = Path(directory) if directory is not None else cache_dir()
    root.mkdir(parents=True, exist_ok=True)
    key = cache_key(settings)
    path = root / f"{key}.npz"
    if not path.exists():
        with open(root / f"{key}.lock", "w") as lock:
            if fcntl is not None:
                fcntl.flock(lock, fcntl.LOCK_EX)
            if not path.exists():
                write(path, build())
    return read(path)
