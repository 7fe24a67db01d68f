"""Classification metrics and figures: accuracy, balanced accuracy, macro-F1, per-class recall and
precision, the confusion matrix, and the true labels a model does not know (counted and shown, never
dropped silently); the training curves and, for regressors, predicted against true values."""
from __future__ import annotations

import numpy as np


def classification_metrics(true_names, pred: np.ndarray, label_names: list[str]) -> dict:
    """Metrics of predictions ``pred`` (indices into the model's ``label_names``) against ``true_names``
    (the true label of each item, by name).

    Items whose true label the model does not know are left out of accuracy, recall and F1 and listed in
    ``unknown_labels`` with what the model predicted for them. ``macro_f1`` averages the F1 and
    ``balanced_accuracy`` the recall of the classes present in the true labels (a prediction of an
    absent class still counts as an error); balanced accuracy does not reward predicting the larger
    class of an unbalanced test set (chance is ``1 / classes`` whatever the class sizes). Recall,
    precision and F1 of a class without true items are ``None``."""
    names = list(label_names)
    index = {n: i for i, n in enumerate(names)}
    true_names = np.asarray(true_names, dtype=object)
    pred = np.asarray(pred, dtype=np.int64)
    known = np.array([t in index for t in true_names], dtype=bool)
    k = len(names)
    true = np.array([index[t] for t in true_names[known]], dtype=np.int64)
    cm = np.bincount(true * k + pred[known], minlength=k * k).reshape(k, k)
    support, predicted, hits = cm.sum(axis=1), cm.sum(axis=0), np.diag(cm)
    recall = [float(hits[i] / support[i]) if support[i] else None for i in range(k)]
    precision = [float(hits[i] / predicted[i]) if predicted[i] else (0.0 if support[i] else None) for i in range(k)]
    f1 = [(2 * p * r / (p + r) if p + r > 0 else 0.0) if r is not None else None for p, r in zip(precision, recall)]
    present = [v for v in f1 if v is not None]
    recalled = [v for v in recall if v is not None]
    unknown = {}
    for t in dict.fromkeys(true_names[~known]):
        m = true_names == t
        unknown[t] = {"count": int(m.sum()),
                      "predicted": {names[j]: int(c) for j, c in enumerate(np.bincount(pred[m], minlength=k)) if c}}
    return {
        "n": int(known.sum()),
        "accuracy": float(hits.sum() / known.sum()) if known.any() else None,
        "macro_f1": float(np.mean(present)) if present else None,
        "balanced_accuracy": float(np.mean(recalled)) if recalled else None,
        "per_class_recall": dict(zip(names, recall)),
        "per_class_precision": dict(zip(names, precision)),
        "per_class_f1": dict(zip(names, f1)),
        "support": dict(zip(names, support.tolist())),
        "label_names": names,
        "confusion_matrix": cm.tolist(),
        "unknown_labels": unknown,
    }


def plot_confusion(metrics: dict, path, title: str = "") -> None:
    """The confusion matrix as a PNG: rows (true) normalised to 1 and coloured, counts written in the
    cells; labels the model does not know are extra rows below a line."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    names = metrics["label_names"]
    unknown = metrics["unknown_labels"]
    rows = [list(r) for r in metrics["confusion_matrix"]]
    rows += [[u["predicted"].get(n, 0) for n in names] for u in unknown.values()]
    counts = np.array(rows, dtype=float).reshape(len(rows), len(names))
    frac = counts / np.maximum(counts.sum(axis=1, keepdims=True), 1)
    row_names = names + [f"{u} (unknown to the model)" for u in unknown]
    size = 1.6 + 0.55 * max(len(names), 4)
    fig, ax = plt.subplots(figsize=(size + 1.5, 1.2 + 0.55 * max(len(row_names), 4)))
    ax.imshow(frac, cmap="Blues", vmin=0, vmax=1, aspect="auto")
    for i in range(counts.shape[0]):
        for j in range(counts.shape[1]):
            if counts[i, j]:
                ax.text(j, i, f"{counts[i, j]:.0f}", ha="center", va="center", fontsize=8,
                        color="white" if frac[i, j] > 0.5 else "black")
    if unknown:
        ax.axhline(len(names) - 0.5, color="red", lw=1.5)
    ax.set_xticks(range(len(names)), names, rotation=45, ha="right", fontsize=8)
    ax.set_yticks(range(len(row_names)), row_names, fontsize=8)
    ax.set_xlabel("predicted")
    ax.set_ylabel("true")
    acc, f1, bal = metrics["accuracy"], metrics["macro_f1"], metrics.get("balanced_accuracy")
    summary = (f"accuracy {acc:.3f}, balanced {bal:.3f}, macro-F1 {f1:.3f}, n = {metrics['n']}" if acc is not None
               else "no known labels")
    ax.set_title(f"{title}\n{summary}" if title else summary, fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def plot_regression(rows: list[dict], path, title: str = "") -> None:
    """Per-recording predictions (``true``, ``predicted`` of :func:`training.regression.score`) against
    the true values as a PNG, with the identity line; unsized recordings are left out."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    pts = np.array([(r["true"], r["predicted"]) for r in rows if r["true"] is not None and r["windows"]], float)
    fig, ax = plt.subplots(figsize=(4.5, 4.2))
    if len(pts):
        ax.scatter(pts[:, 0], pts[:, 1], s=12, alpha=0.7)
        top = float(np.nanmax(pts)) * 1.05 or 1.0
        ax.plot([0, top], [0, top], color="grey", ls="--", lw=1)
    ax.set_xlabel("true")
    ax.set_ylabel("predicted (mean over the windows)")
    ax.set_title(title, fontsize=9)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def plot_curves(history: list[dict], path, best_epoch: int | None = None) -> None:
    """Training curves as a PNG: training and validation loss, and the validation scores per epoch
    (accuracy, balanced accuracy and macro-F1, or a regressor's MAE and rank correlation)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.ticker import MaxNLocator

    epochs = [h["epoch"] for h in history]
    fig, (a, b) = plt.subplots(1, 2, figsize=(10, 3.6))
    a.plot(epochs, [h["train_loss"] for h in history], label="train")
    a.plot(epochs, [h["val_loss"] for h in history], label="validation")
    a.set_xlabel("epoch")
    a.set_ylabel("cross-entropy")
    for key in [k for k in history[0] if k.startswith("val_") and k != "val_loss"]:
        b.plot(epochs, [h[key] for h in history], label=f"validation {key[4:].replace('_', ' ')}")
    b.set_xlabel("epoch")
    for ax in (a, b):
        ax.xaxis.set_major_locator(MaxNLocator(integer=True))
        if best_epoch is not None:
            ax.axvline(best_epoch, color="grey", ls="--", lw=1, label=f"selected (epoch {best_epoch})")
        ax.legend(fontsize=8)
        ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
