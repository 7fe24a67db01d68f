"""The progress bars of the commands (tqdm, on stderr): one look for ``build``, ``verify``, ``report``,
``import``, ``realism`` and ``calibrate``; ``enabled=False`` (the commands' ``--quiet``) turns a bar
off. A bar shows only once its work has lasted ``DELAY_S`` (quick commands and early errors print
none), and one stopped by an error clears its line, so that the error stays the one line on stderr."""
from __future__ import annotations

from tqdm.auto import tqdm

DELAY_S = 0.5


class _Bar(tqdm):
    def close(self):
        if self.total is not None and self.n < self.total:  # stopped early, by an error
            self.leave = False
        super().close()


def progress(iterable=None, *, total: int | None = None, desc: str | None = None, unit: str = "rec",
             enabled: bool = True) -> tqdm:
    """A bar over ``iterable`` (or updated by hand, with ``total``); use it as a context manager, so that
    an error closes it before the error is reported."""
    return _Bar(iterable, total=total, desc=desc, unit=unit, disable=not enabled, delay=DELAY_S, smoothing=0.1,
                dynamic_ncols=True)
