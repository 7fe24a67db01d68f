"""Loading a manifest: its file read as text, the text as YAML by the safe loader that refuses
duplicate keys and Python tags (:func:`datagen.inputs.read_yaml`), the data parsed and checked into a
:class:`~.model.Manifest`. Also reads the resolved manifest a dataset's ``dataset.json`` stores."""
from __future__ import annotations

from pathlib import Path

from ...inputs import YAMLProblem, read_yaml as _read_yaml
from .errors import ManifestError
from .model import Manifest
from .parser import Parser
from .values import type_name


def read_yaml(text: str, source: str = "manifest"):
    """Parse YAML text safely; ManifestError on invalid YAML, unsafe tags or duplicate keys."""
    try:
        return _read_yaml(text)
    except YAMLProblem as e:
        raise ManifestError([f"(yaml): {e}"], source) from None


def load_manifest(path) -> Manifest:
    """Read and validate the manifest at ``path``; :class:`ManifestError` lists every problem."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as e:
        raise ManifestError([f"(file): cannot read {path}: {getattr(e, 'strerror', None) or e}"], str(path)) from None
    return manifest_from_dict(read_yaml(text, str(path)), source=str(path), base_dir=path.parent)


def manifest_from_dict(data, source: str = "manifest", base_dir=None) -> Manifest:
    """Validate a manifest given as parsed YAML data (relative machine paths resolve from ``base_dir``),
    or as the output of :meth:`Manifest.to_dict` (as stored in a dataset's ``dataset.json``)."""
    if isinstance(data, dict) and isinstance(data.get("source_manifest"), dict) and "label_map" in data:
        data = data["source_manifest"]
    if data is None:
        raise ManifestError(["(top level): the manifest is empty"], source)
    if not isinstance(data, dict):
        raise ManifestError([f"(top level): expected a mapping of manifest keys, got {type_name(data)}"], source)
    return Parser(data, source, Path(base_dir) if base_dir is not None else Path.cwd()).parse()
