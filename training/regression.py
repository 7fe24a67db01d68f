"""Regression targets and metrics (``--task regression``): fault size from the windows, scored by the mean
absolute error and the Spearman rank correlation, per window and per recording.

Fault columns (``fault_size_mm``, ``fault_depth_mm``, ``fault_severity``: names starting ``fault_``)
follow one rule, :func:`targets`: a healthy recording (``fault_type`` ``healthy``) has size 0, whatever
is stored; a faulty recording whose value is missing or not positive is *unsized* (``datagen import``
stores 0 when the size is not known) and takes no part in training or scoring; it is listed under
``unsized_recordings``. Any other column is taken as stored, a missing value unsized.
"""
from __future__ import annotations

import numpy as np

FAULT_PREFIX = "fault_"


def targets(recordings, column: str) -> np.ndarray:
    """Target of each recording of ``recordings`` (a DataFrame with ``column`` and ``fault_type``), NaN
    where unsized (see the module)."""
    if column not in recordings:
        raise ValueError(f"target_column: no numeric column {column!r} in the data")
    try:
        y = recordings[column].to_numpy(dtype=float).copy()
    except (TypeError, ValueError):
        raise ValueError(f"target_column: {column!r} is not numeric") from None
    if column.startswith(FAULT_PREFIX):
        healthy = recordings["fault_type"].to_numpy(dtype=object) == "healthy"
        y[~healthy & ~(y > 0)] = np.nan
        y[healthy] = 0.0
    return y


def regression_metrics(true, pred) -> dict:
    r"""``n``, ``mae`` :math:`\langle|\hat y - y|\rangle`, ``rmse``, ``bias`` :math:`\langle\hat y - y\rangle`
    and ``spearman`` (the rank correlation of :math:`\hat y` and :math:`y`: whether larger faults are
    estimated larger, whatever the scale; None with fewer than 2 items or a constant side), over all
    items and, under ``faulty``, over those with :math:`y > 0` (healthy zeros alone make the rank
    correlation high)."""
    from scipy.stats import spearmanr

    def block(t, p):
        e = p - t
        rho = (float(spearmanr(t, p).statistic) if len(t) > 1 and np.ptp(t) > 0 and np.ptp(p) > 0 else None)
        return {"n": int(len(t)), "mae": float(np.abs(e).mean()) if len(t) else None,
                "rmse": float(np.sqrt((e**2).mean())) if len(t) else None,
                "bias": float(e.mean()) if len(t) else None, "spearman": rho}

    true, pred = np.asarray(true, float), np.asarray(pred, float)
    return {**block(true, pred), "faulty": block(true[true > 0], pred[true > 0])}


def score(parts: list[tuple[object, np.ndarray]], column: str) -> tuple[dict, list[dict]]:
    """Metrics and per-recording predictions of ``(dataset, predictions)`` pairs (one per split; one
    prediction per window, in the target's unit), pooled. A recording is estimated by the mean of its
    windows' predictions."""
    true_items, pred_items, rows, unsized = [], [], [], []
    for dataset, pred in parts:
        y = targets(dataset.recordings, column)
        per_window = y[dataset.recording_index]
        sized = np.isfinite(per_window)
        true_items.append(per_window[sized])
        pred_items.append(pred[sized])
        n_rec = len(dataset.sample_ids)
        count = np.bincount(dataset.recording_index, minlength=n_rec)
        total = np.bincount(dataset.recording_index, weights=pred, minlength=n_rec)
        for r in range(n_rec):
            rows.append({"sample_id": dataset.sample_ids[r], "split": dataset.split,
                         "true": None if np.isnan(y[r]) else float(y[r]), "windows": int(count[r]),
                         "predicted": round(float(total[r] / count[r]), 6) if count[r] else None})
            if np.isnan(y[r]):
                unsized.append(dataset.sample_ids[r])
    metrics = {"target_column": column, **regression_metrics(np.concatenate(true_items), np.concatenate(pred_items))}
    scored = [r for r in rows if r["windows"] and r["true"] is not None]
    metrics["recording"] = regression_metrics([r["true"] for r in scored], [r["predicted"] for r in scored])
    metrics["n_recordings"] = len(rows)
    metrics["unsized_recordings"] = unsized
    metrics["recordings_without_windows"] = [r["sample_id"] for r in rows if not r["windows"]]
    return metrics, rows
