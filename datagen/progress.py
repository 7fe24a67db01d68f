"""The progress bars of the commands (tqdm, on stderr): one look for ``build``, ``verify``, ``report`` and
``import``; ``enabled=False`` (the commands' ``--quiet``) turns a bar off."""
from __future__ import annotations


def progress(iterable=None, *, total: int | None = None, desc: str | None = None, unit: str = "rec",
             enabled: bool = True):
    """A tqdm bar over ``iterable`` (or updated by hand, with ``total``), closed when it is exhausted or
    used as a context manager."""
    from tqdm.auto import tqdm

    return tqdm(iterable, total=total, desc=desc, unit=unit, disable=not enabled, smoothing=0.1, dynamic_ncols=True)
