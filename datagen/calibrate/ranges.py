r"""Randomization ranges that cover what several recordings showed, with a margin."""
from __future__ import annotations

import numpy as np

MARGIN = 0.1  # default widening, a fraction of the value (positive quantities) or of the range


def cover(values, margin=MARGIN, positive=True):
    r"""The range of ``values`` widened by ``margin``.

    Parameters
    ----------
    values : array_like
        One value per recording, at least one.
    margin : float, optional
        Widening (default 0.1), >= 0.
    positive : bool, optional
        True: the values are positive and vary by factors, and the range is
        :math:`[\min / (1 + m), \max (1 + m)]` (the scale of a log-uniform draw). False: additive,
        :math:`[\min - m w, \max + m w]` with :math:`w = \max(\max - \min, 1)`.

    Returns
    -------
    (float, float)
        Low and high end, ``low < high``: a single value (or equal ones) still spans the margin.

    Examples
    --------
    >>> cover([2.0, 4.0], 0.25)
    (1.6, 5.0)
    >>> cover([0.5, 1.0], 0.1, positive=False)
    (0.4, 1.1)
    """
    v = np.asarray(values, dtype=float)
    if v.size == 0 or not np.all(np.isfinite(v)):
        raise ValueError(f"values: at least one finite value is needed, got {v.tolist()}")
    if not margin >= 0:
        raise ValueError(f"margin: must be >= 0, got {margin}")
    lo, hi = float(v.min()), float(v.max())
    if positive:
        if not lo > 0:
            raise ValueError(f"values: must be > 0 for a positive range, got {lo:g}")
        lo, hi = lo / (1 + margin), hi * (1 + margin)
    else:
        w = max(hi - lo, 1.0) * margin
        lo, hi = lo - w, hi + w
    if not lo < hi:  # margin 0 and one value
        lo, hi = (lo * (1 - 1e-6), hi * (1 + 1e-6)) if positive else (lo - 1e-6, hi + 1e-6)
    return float(f"{lo:.6g}"), float(f"{hi:.6g}")
