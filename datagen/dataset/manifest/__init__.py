"""Dataset manifests: the YAML that says what a dataset contains, loaded safely and validated at once.

``load_manifest(path) -> Manifest`` raises :class:`ManifestError` listing every problem as
``<field path>: <reason>`` (``classes[2].faults[0].size_mm: 40 mm is longer than ...``). The YAML is
read by PyYAML's safe loader (no tags that build Python objects: a manifest can never execute code),
subclassed only to refuse duplicate keys. The schema, every field with its unit and meaning, is
documented in ``docs/manifest.md``.

One job per module; import the names from here, the package's public face:

- ``errors``: :class:`ManifestError`, and a machine error's problem lines
- ``fields``: how a value is read (type, unit, factor to SI), the fault fields of each fault type
- ``model``: the frozen data model, from :class:`FaultSpec` to :class:`Manifest`, and :func:`manifest_hash`
- ``values``: reading one value or distribution, collecting ``"path: reason"`` problems
- ``checks``: the physical and consistency checks (output rate, fault rules, randomized machine, plan)
- ``parser``: the sections of the YAML data into the model
- ``loading``: :func:`load_manifest`, :func:`manifest_from_dict`, :func:`read_yaml`

The distributions are :mod:`datagen.dataset.sampling`'s, which draws the samples of a manifest.
"""
from .errors import ManifestError
from .fields import applicable_fields
from .loading import load_manifest, manifest_from_dict, read_yaml
from .model import (ClassSpec, Conditions, FaultSpec, HeldOut, Manifest, NoiseConfig, Progression, Randomized, Signal,
                    Splits, manifest_hash)
from .parser import SCHEMA_VERSION

__all__ = ["Manifest", "ManifestError", "Signal", "Progression", "ClassSpec", "FaultSpec", "Conditions", "NoiseConfig",
           "Randomized", "HeldOut", "Splits", "load_manifest", "manifest_from_dict", "manifest_hash", "read_yaml",
           "applicable_fields", "SCHEMA_VERSION"]
