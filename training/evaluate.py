"""Evaluate a trained classifier on any dataset in the shard schema (simulated, or measured recordings
converted by ``datagen import``)::

    python -m training.evaluate --checkpoint runs/wdcnn/model.pt --data datasets/real --out runs/wdcnn/real

The windows are cut exactly as in training (the checkpoint's window, hop, channels, normalisation, order
domain, input representation) and read by the checkpoint's weights, with the target's batch-norm
statistics when it was adapted with AdaBN; recordings at another sample rate are resampled to the
model's; labels are matched by name. A
true label the model does not know is counted under ``unknown_labels`` with what the model predicted
for it (and drawn as an extra row of the confusion matrix), never dropped silently; a recording too short
for one window is listed under ``recordings_without_windows``.

Writes ``metrics.json`` (window-level accuracy, balanced accuracy, macro-F1, per-class recall, confusion
matrix, label names; the same per recording, from the mean class probabilities of its windows, under
``recording``), ``confusion.png`` and ``predictions.csv`` (one line per recording). A regressor
(``--task regression``) is scored by MAE, RMSE and Spearman rank correlation instead, over all sized
recordings and over the faulty ones (:mod:`training.regression`), drawn in ``regression.png``.
Exit codes: 0 done, 2 bad input.
"""
from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np
import torch
from torch.utils.data import DataLoader
from tqdm import tqdm

from datagen.dataset import storage

from . import parser
from .data import FeatureDataset, WindowDataset
from . import regression
from .metrics import classification_metrics, plot_confusion, plot_regression
from .models import SIGNAL_MODELS, load_classifier


def device_for(name: str | None) -> torch.device:
    """``auto`` (or None): CUDA when present, else the CPU."""
    if name in (None, "auto"):
        return torch.device("cuda" if torch.cuda.is_available() else "cpu")
    return torch.device(name)


def dataset_for(model: str, preprocessing: dict, fs_hz: float, data, split: str, hop: int | None = None,
                labelled: bool = True):
    """The items a model of kind ``model`` reads from ``split`` of ``data``: windows cut as
    ``preprocessing`` says (``hop`` overrides its hop) at ``fs_hz``, or per-recording feature vectors.
    A checkpoint without ``input`` (written before the input representations) read raw windows."""
    if model not in SIGNAL_MODELS:
        return FeatureDataset(data, split, preprocessing["features"])
    order = preprocessing["order_domain"]
    return WindowDataset(data, split, window=preprocessing["window"], hop=hop or preprocessing["hop"],
                         columns=preprocessing["columns"], normalize=preprocessing["normalize"],
                         order_domain=order, fs=None if order else fs_hz, input=preprocessing.get("input", "raw"),
                         band=preprocessing.get("band"), nperseg=preprocessing.get("nperseg", 128), labelled=labelled)


def outputs(ckpt: dict, raw: np.ndarray) -> np.ndarray:
    """A model's outputs as scored: logits of a classifier, a regressor's single output in the target's
    unit (the network learns ``(y - mean) / scale``, stored under ``regression``)."""
    if ckpt.get("task", "classification") != "regression":
        return raw
    t = ckpt["regression"]
    return raw[:, 0] * t["scale"] + t["mean"] if len(raw) else np.zeros(0)


def score_task(ckpt: dict, parts: list[tuple[object, np.ndarray]]) -> tuple[dict, list[dict]]:
    """:func:`score` for a classifier, :func:`training.regression.score` for a regressor (``parts`` hold
    :func:`outputs`)."""
    if ckpt.get("task", "classification") == "regression":
        return regression.score(parts, ckpt["regression"]["column"])
    return score(parts, ckpt["label_names"])


@torch.no_grad()
def predict(model: torch.nn.Module, dataset, device, batch_size: int = 256, progress: bool = False,
            desc: str = "predict") -> np.ndarray:
    """Logits ``(items, classes)`` of every item of ``dataset``, in order."""
    model.eval()
    out = [model(x.to(device)).float().cpu() for x, _ in
           tqdm(DataLoader(dataset, batch_size=batch_size), desc=desc, disable=not progress, leave=False)]
    return torch.cat(out).numpy() if out else np.zeros((0, 0), np.float32)


def score(parts: list[tuple[object, np.ndarray]], label_names: list[str]) -> tuple[dict, list[dict]]:
    """Metrics and per-recording predictions of ``(dataset, logits)`` pairs (one per split), pooled.

    Window level: each window's arg-max against its recording's ``label_name``. Recording level: the
    arg-max of the mean softmax probability of the recording's windows."""
    k = len(label_names)
    true_items, pred_items, rows = [], [], []
    for dataset, logits in parts:
        names = dataset.recordings["label_name"].to_numpy(dtype=object)
        true_items.append(names[dataset.recording_index])
        pred_items.append(logits.argmax(axis=1) if len(logits) else np.zeros(0, np.int64))
        probs = torch.softmax(torch.from_numpy(logits), dim=1).numpy() if len(logits) else np.zeros((0, k))
        n_rec = len(dataset.sample_ids)
        total = np.zeros((n_rec, k))
        np.add.at(total, dataset.recording_index, probs)
        count = np.bincount(dataset.recording_index, minlength=n_rec)
        for r in range(n_rec):
            mean = total[r] / max(count[r], 1)
            j = int(mean.argmax())
            rows.append({"sample_id": dataset.sample_ids[r], "split": dataset.split, "true": names[r],
                         "windows": int(count[r]), "predicted": label_names[j] if count[r] else "",
                         "probability": round(float(mean[j]), 6) if count[r] else 0.0})
    metrics = classification_metrics(np.concatenate(true_items), np.concatenate(pred_items), label_names)
    scored = [r for r in rows if r["windows"]]
    metrics["recording"] = classification_metrics([r["true"] for r in scored],
                                                  np.array([label_names.index(r["predicted"]) for r in scored]),
                                                  label_names)
    metrics["n_recordings"] = len(rows)
    metrics["recordings_without_windows"] = [r["sample_id"] for r in rows if not r["windows"]]
    return metrics, rows


def evaluate(checkpoint, data, out=None, split: str | None = None, batch_size: int = 256, device=None,
             progress: bool = True, checksums: bool = True) -> dict:
    """Evaluate ``checkpoint`` on ``split`` of ``data`` (default: ``test`` when the dataset has one, else
    every split); write the outputs to ``out`` when given. Returns the metrics. ``checksums``: see
    :func:`datagen.dataset.storage.open_dataset`."""
    dev = device_for(device)
    model, ckpt = load_classifier(checkpoint, dev)
    ds = storage.open_dataset(data, checksums=checksums)
    splits = [split] if split else (["test"] if "test" in ds.splits else list(ds.splits))
    parts = []
    for s in splits:
        items = dataset_for(ckpt["model"], ckpt["preprocessing"], ckpt["fs_hz"], ds, s)
        parts.append((items, outputs(ckpt, predict(model, items, dev, batch_size, progress, desc=f"evaluate {s}"))))
    metrics, rows = score_task(ckpt, parts)
    rates = sorted({r for items, _ in parts for r in items.recordings["fs_hz"]})
    metrics = {"checkpoint": str(checkpoint), "data": str(data), "splits": splits, "model": ckpt["model"],
               "data_fs_hz": rates, "model_fs_hz": ckpt["fs_hz"],
               "resampled": ckpt["model"] in SIGNAL_MODELS and not ckpt["preprocessing"]["order_domain"]
               and rates != [ckpt["fs_hz"]], "input": ckpt["preprocessing"].get("input", "raw"),
               "adaptation": ckpt.get("adaptation"), **metrics}
    if out is not None:
        out = Path(out)
        out.mkdir(parents=True, exist_ok=True)
        (out / "metrics.json").write_text(json.dumps(metrics, indent=2) + "\n")
        write_figure(metrics, rows, out, f"{ckpt['model']} on {Path(str(data)).name} [{', '.join(splits)}]")
        write_predictions(rows, out / "predictions.csv")
    return metrics


def write_figure(metrics: dict, rows: list[dict], out: Path, title: str) -> None:
    """``confusion.png`` of a classifier's metrics, ``regression.png`` of a regressor's."""
    if "target_column" in metrics:
        plot_regression(rows, out / "regression.png", f"{title}\n{regression_line(metrics['recording'])}")
    else:
        plot_confusion(metrics, out / "confusion.png", title)


PREDICTION_COLUMNS = ("sample_id", "split", "true", "predicted", "probability", "windows")


def write_predictions(rows: list[dict], path) -> None:
    import csv

    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=[k for k in PREDICTION_COLUMNS if not rows or k in rows[0]])
        w.writeheader()
        w.writerows(rows)


def regression_line(m: dict) -> str:
    def num(v):
        return "n/a" if v is None else f"{v:.4f}"

    return f"MAE {num(m['mae'])}, Spearman {num(m['spearman'])}; faulty only: MAE {num(m['faulty']['mae'])}, " \
           f"Spearman {num(m['faulty']['spearman'])}"


def summary(metrics: dict) -> str:
    """A few lines for the terminal: accuracy, balanced accuracy and macro-F1 (a regressor: MAE and rank
    correlation) per window and per recording, unknown labels."""
    def fmt(m):
        if "mae" in m:
            return regression_line(m)
        return "n/a" if m["accuracy"] is None else (f"accuracy {m['accuracy']:.4f}, balanced accuracy "
                                                    f"{m['balanced_accuracy']:.4f}, macro-F1 {m['macro_f1']:.4f}")

    lines = [f"windows ({metrics['n']}): {fmt(metrics)}",
             f"recordings ({metrics['recording']['n']}): {fmt(metrics['recording'])}"]
    if metrics.get("unsized_recordings"):
        lines.append(f"{len(metrics['unsized_recordings'])} recording(s) of unknown {metrics['target_column']} "
                     "(not scored): " + ", ".join(metrics["unsized_recordings"][:5]))
    for name, u in metrics.get("unknown_labels", {}).items():
        lines.append(f"label {name!r} is unknown to the model: {u['count']} window(s), predicted as {u['predicted']}")
    if metrics["recordings_without_windows"]:
        lines.append(f"{len(metrics['recordings_without_windows'])} recording(s) shorter than one window: "
                     + ", ".join(metrics["recordings_without_windows"][:5]))
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    p = parser("python -m training.evaluate", __doc__, "0 done, 2 bad input (checkpoint, dataset, split, labels).")
    p.add_argument("--checkpoint", required=True, metavar="MODEL.pt")
    p.add_argument("--data", required=True, metavar="DIR_OR_URL", help="a dataset in the shard schema")
    p.add_argument("--out", metavar="DIR", help="where to write metrics.json, confusion.png, predictions.csv")
    p.add_argument("--split", help="the split to evaluate (default: test if present, else all)")
    p.add_argument("--batch-size", type=int, default=256)
    p.add_argument("--device", default="auto", help="auto (CUDA when present), cpu, cuda, cuda:1 ...")
    p.add_argument("--no-checksums", dest="checksums", action="store_false",
                   help="skip the check of each shard's sha256 against dataset.json (once per process) for speed")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    args = p.parse_args(argv)
    try:
        metrics = evaluate(args.checkpoint, args.data, args.out, args.split, args.batch_size, args.device,
                           progress=not args.quiet, checksums=args.checksums)
    except (ValueError, KeyError, FileNotFoundError) as e:
        print(f"evaluate: error: {e}", file=sys.stderr)
        return 2
    print(summary(metrics))
    return 0


if __name__ == "__main__":
    sys.exit(main())
