"""Train a fault classifier on a gearbox-datagen dataset::

    python -m training.train --data datasets/quickstart --model wdcnn --epochs 30 --out runs/quickstart-wdcnn
    python -m training.train --out runs/quickstart-wdcnn --resume --epochs 40   # continue (or extend) a run

Models (:mod:`training.models`): ``wdcnn`` and ``resnet1d`` read windows of the raw signals (default 2048
samples of ``accel``, standardised per window; ``--order-domain N`` resamples to N samples per shaft
revolution first), ``logreg`` and ``mlp`` the numeric indicator columns of each recording.

Honest by construction: the dataset's splits are by recording (a recording in two splits is refused:
:class:`LeakageError`); the model is selected (best validation macro-F1, ties by validation loss) and
stopped early (``--patience`` epochs without improvement) on the validation split only; the test split is
read once, after training, by the same code as ``training.evaluate``. Deterministic for a seed on the
CPU (shuffling is seeded per epoch, so a resumed run equals an uninterrupted one); CUDA is used when
present (``--device``), not bit-exact.

Writes to ``--out``: ``model.pt`` (best weights, label names, sample rate, preprocessing: what
``training.evaluate`` needs), ``last.pt`` (the state ``--resume`` continues from), ``metrics.json``
(test metrics, or validation ones without a test split: accuracy, macro-F1, per-class recall,
confusion matrix, label names; per recording too; history, config), ``confusion.png``, ``curves.png``.
Exit codes: 0 done, 2 bad input (arguments, dataset, leaking splits).
"""
from __future__ import annotations

import copy
import json
import sys
import time
from pathlib import Path

import numpy as np
import torch
from torch.utils.data import DataLoader
from tqdm import tqdm

from datagen.dataset import storage

from . import parser
from .data import feature_columns
from .evaluate import dataset_for, device_for, predict, score, summary
from .metrics import classification_metrics, plot_confusion, plot_curves
from .models import CHECKPOINT_FORMAT, MODELS, SIGNAL_MODELS, create_model, load_checkpoint, save_checkpoint

DEFAULTS = {
    "data": None, "model": "wdcnn", "epochs": 30, "batch_size": 64, "lr": 1e-3, "weight_decay": 1e-4,
    "window": 2048, "hop": None, "columns": ["accel"], "normalize": "per_window", "order_domain": None,
    "fs": None, "features": None, "patience": 10, "seed": 0, "train_split": "train", "val_split": "validation",
    "test_split": "test", "device": "auto", "workers": 0, "checksums": True,
}
RESUME_MAY_CHANGE = ("epochs", "patience", "device", "workers", "checksums")
RESUME_STATE = ("config", "history", "best_epoch", "best_score", "best_state", "model", "optimizer")  # last.pt


class LeakageError(ValueError):
    """A dataset whose splits share a recording."""


def check_splits(ds: storage.Dataset) -> None:
    """Refuse a dataset in which one recording (``sample_id``) sits in two splits: its windows would be
    trained on and tested on."""
    seen: dict[str, set] = {}
    for split in ds.splits:
        for sid in ds.to_table(split, ["sample_id"])["sample_id"].to_pylist():
            seen.setdefault(sid, set()).add(split)
    leaks = {sid: sorted(s) for sid, s in seen.items() if len(s) > 1}
    if leaks:
        shown = "; ".join(f"{sid} in {', '.join(s)}" for sid, s in list(leaks.items())[:5])
        raise LeakageError(f"{ds.url}: {len(leaks)} recording(s) sit in more than one split ({shown}): "
                           "the test would see training recordings; split by recording")


def _epoch_seed(seed: int, epoch: int) -> int:
    return int(np.random.SeedSequence([seed, epoch]).generate_state(1)[0])


def _conditions(items) -> dict:
    rec = items.recordings
    return {"recordings": len(rec), **{c: [float(rec[c].min()), float(rec[c].max())] if len(rec) else None
                                       for c in ("speed_hz", "load_nm")}}


def _config(out: Path, resume: bool, options: dict) -> tuple[dict, dict | None]:
    unknown = sorted(set(options) - set(DEFAULTS))
    if unknown:
        raise TypeError(f"train: unknown options {', '.join(unknown)}")
    last = out / "last.pt"
    if not resume:
        if last.exists() or (out / "model.pt").exists():
            raise ValueError(f"{out}: holds a run already; --resume continues it, or choose another --out")
        if not options.get("data"):
            raise ValueError("train: --data is required")
        cfg = DEFAULTS | options
        if cfg["model"] not in MODELS:
            raise ValueError(f"unknown model {cfg['model']!r} (models: {', '.join(MODELS)})")
        small = [k for k in ("epochs", "patience", "batch_size", "window") if cfg[k] < 1]
        if small:
            raise ValueError(f"train: {', '.join(small)} must be at least 1")
        cfg["hop"] = cfg["hop"] or max(1, cfg["window"] // 2)
        cfg["columns"] = list(cfg["columns"])
        return cfg, None
    if not last.exists():
        raise FileNotFoundError(f"{last}: no run to resume")
    state = load_checkpoint(last, "cpu", RESUME_STATE)
    cfg = state["config"]
    changed = [k for k, v in options.items() if k not in RESUME_MAY_CHANGE and v != cfg[k]]
    if changed:
        raise ValueError(f"--resume: {', '.join(changed)} differ from the run in {out} (only "
                         f"{', '.join(RESUME_MAY_CHANGE)} may change)")
    return cfg | {k: v for k, v in options.items() if k in RESUME_MAY_CHANGE}, state


def _model_rate(ds: storage.Dataset, cfg: dict) -> float | None:
    """The sample rate the model reads: ``fs``, else the training split's (which must then be unique)."""
    rates = sorted(set(ds.to_table(cfg["train_split"], ["fs_hz"])["fs_hz"].to_pylist()))
    if cfg["fs"]:
        return float(cfg["fs"])
    if len(rates) > 1 and cfg["model"] in SIGNAL_MODELS and not cfg["order_domain"]:
        raise ValueError(f"the training recordings have several sample rates ({rates}): give --fs to resample them")
    return rates[0] if len(rates) == 1 else None


def train(out, *, resume: bool = False, progress: bool = True, **options) -> dict:
    """Train (or with ``resume`` continue) the run in ``out``; ``options`` are the keys of ``DEFAULTS``
    (``data`` required for a new run). Returns the metrics written to ``metrics.json``."""
    out = Path(out)
    cfg, state = _config(out, resume, options)
    ds = storage.open_dataset(cfg["data"], checksums=cfg.get("checksums", True))
    check_splits(ds)
    for role in ("train_split", "val_split"):
        if ds.find_split(cfg[role]) is None:
            raise ValueError(f"{ds.url}: no {role.split('_')[0]} split {cfg[role]!r} (splits: {', '.join(ds.splits)}); "
                             "model selection needs a validation split and never uses the test split")
    name, signal = cfg["model"], cfg["model"] in SIGNAL_MODELS
    fs = _model_rate(ds, cfg)
    pre = {"window": cfg["window"], "hop": cfg["window"], "columns": cfg["columns"], "normalize": cfg["normalize"],
           "order_domain": cfg["order_domain"], "features": None}
    if not signal:
        pre["features"] = feature_columns(ds.schema, cfg["features"])
        if not pre["features"]:
            raise ValueError(f"{ds.url}: no numeric indicator columns" + (f" matching {cfg['features']!r}" if cfg["features"] else "")
                             + f" for the {name} baseline")
    train_items = dataset_for(name, pre, fs, ds, cfg["train_split"], hop=cfg["hop"])
    val_items = dataset_for(name, pre, fs, ds, cfg["val_split"])
    test_items = dataset_for(name, pre, fs, ds, cfg["test_split"]) if ds.find_split(cfg["test_split"]) else None
    if not len(train_items) or not len(val_items):
        raise ValueError(f"{ds.url}: no training or validation items (recordings shorter than a window of {cfg['window']}?)")
    labels = ds.label_names
    args = ({"in_channels": len(cfg["columns"]), "n_classes": len(labels), "input_length": cfg["window"]} if signal
            else {"n_features": len(pre["features"]), "n_classes": len(labels)})

    dev = device_for(cfg["device"])
    torch.backends.cudnn.deterministic, torch.backends.cudnn.benchmark = True, False
    torch.manual_seed(cfg["seed"])
    model = create_model(name, **args)
    if not signal:
        model.fit_scaling(torch.from_numpy(train_items.features))
    model.to(dev)
    opt = torch.optim.Adam(model.parameters(), lr=cfg["lr"], weight_decay=cfg["weight_decay"])
    history, best_epoch, best_score, best_state = [], None, None, None
    if state is not None:
        model.load_state_dict(state["model"])
        opt.load_state_dict(state["optimizer"])
        history, best_epoch, best_score, best_state = (state["history"], state["best_epoch"],
                                                       tuple(state["best_score"]), state["best_state"])
    out.mkdir(parents=True, exist_ok=True)
    checkpoint = {"format": CHECKPOINT_FORMAT, "model": name, "model_args": args, "label_names": labels,
                  "fs_hz": fs, "preprocessing": pre, "train_data": str(cfg["data"]),
                  "dataset": {"name": ds.info.get("name"), "version": ds.info.get("version")}, "config": cfg}
    loss_fn = torch.nn.CrossEntropyLoss()
    val_y = torch.as_tensor(val_items.labels)
    stopped = False
    for epoch in range(len(history) + 1, cfg["epochs"] + 1):
        if best_epoch is not None and history[-1]["epoch"] - best_epoch >= cfg["patience"]:
            stopped = True
            break
        t0 = time.perf_counter()
        loader = DataLoader(train_items, batch_size=cfg["batch_size"], shuffle=True, num_workers=cfg["workers"],
                            generator=torch.Generator().manual_seed(_epoch_seed(cfg["seed"], epoch)),
                            drop_last=len(train_items) > cfg["batch_size"])
        model.train()
        total, n = 0.0, 0
        bar = tqdm(loader, desc=f"epoch {epoch}/{cfg['epochs']}", disable=not progress, leave=False)
        for x, y in bar:
            x, y = x.to(dev), y.to(dev)
            opt.zero_grad()
            loss = loss_fn(model(x), y)
            loss.backward()
            opt.step()
            total, n = total + loss.item() * len(y), n + len(y)
            bar.set_postfix(loss=f"{total / n:.4f}")
        logits = predict(model, val_items, dev)
        val = classification_metrics(np.array(labels, dtype=object)[val_items.labels], logits.argmax(axis=1), labels)
        val_loss = float(loss_fn(torch.from_numpy(logits), val_y))
        history.append({"epoch": epoch, "train_loss": total / n, "val_loss": val_loss, "val_accuracy": val["accuracy"],
                        "val_macro_f1": val["macro_f1"], "seconds": round(time.perf_counter() - t0, 3)})
        if best_score is None or (val["macro_f1"], -val_loss) > best_score:
            best_epoch, best_score = epoch, (val["macro_f1"], -val_loss)
            best_state = copy.deepcopy({k: v.cpu() for k, v in model.state_dict().items()})
            save_checkpoint(out / "model.pt", checkpoint | {"state_dict": best_state, "best_epoch": best_epoch,
                                                           "val_metrics": {"accuracy": val["accuracy"], "macro_f1": val["macro_f1"]}})
        save_checkpoint(out / "last.pt", {"config": cfg, "history": history, "best_epoch": best_epoch,
                                          "best_score": list(best_score), "best_state": best_state,
                                          "model": model.state_dict(), "optimizer": opt.state_dict()})
        if progress:
            tqdm.write(f"epoch {epoch}: train loss {total / n:.4f}, val loss {val_loss:.4f}, val accuracy "
                       f"{val['accuracy']:.4f}, val macro-F1 {val['macro_f1']:.4f}" + (" *" if best_epoch == epoch else ""))

    model.load_state_dict(best_state)
    parts = {"validation": val_items, **({"test": test_items} if test_items is not None else {})}
    results = {role: score([(items, predict(model, items, dev))], labels)[0] for role, items in parts.items()}
    reported = "test" if test_items is not None else "validation"
    metrics = {"model": name, "data": str(cfg["data"]), "split": cfg["test_split"] if test_items is not None else cfg["val_split"],
               **results[reported], "validation": results["validation"], "best_epoch": best_epoch,
               "epochs_run": len(history), "stopped_early": stopped,
               "selection": "best validation macro-F1, ties by validation loss; the test split is not used",
               "conditions": {role: _conditions(items) for role, items in
                              {"train": train_items, **parts}.items()},
               "config": cfg, "history": history}
    (out / "metrics.json").write_text(json.dumps(metrics, indent=2) + "\n")
    plot_confusion(metrics, out / "confusion.png", f"{name}, {reported} split of {Path(str(cfg['data'])).name}")
    plot_curves(history, out / "curves.png", best_epoch)
    return metrics


def main(argv: list[str] | None = None) -> int:
    p = parser("python -m training.train", __doc__, "0 done, 2 bad input (arguments, dataset, leaking splits, "
               "checkpoint).")
    p.add_argument("--data", metavar="DIR_OR_URL", help="dataset (required for a new run)")
    p.add_argument("--model", choices=list(MODELS), help=f"default {DEFAULTS['model']}")
    p.add_argument("--out", required=True, metavar="DIR", help="run folder, e.g. runs/NAME")
    p.add_argument("--resume", action="store_true", help="continue the run in --out from its last checkpoint")
    p.add_argument("--epochs", type=int, help=f"maximum epochs (default {DEFAULTS['epochs']})")
    p.add_argument("--patience", type=int, help=f"early stopping: epochs without validation improvement (default {DEFAULTS['patience']})")
    p.add_argument("--batch-size", type=int, help=f"default {DEFAULTS['batch_size']}")
    p.add_argument("--lr", type=float, help=f"Adam learning rate (default {DEFAULTS['lr']})")
    p.add_argument("--weight-decay", type=float, help=f"default {DEFAULTS['weight_decay']}")
    p.add_argument("--window", type=int, help=f"window length in samples (default {DEFAULTS['window']})")
    p.add_argument("--hop", type=int, help="hop between training windows (default window/2; evaluation windows never overlap)")
    p.add_argument("--columns", nargs="+", metavar="COLUMN", help="signal columns stacked as channels (default accel)")
    p.add_argument("--normalize", choices=("per_window", "none"), help="default per_window (zero mean, unit variance)")
    p.add_argument("--order-domain", type=int, metavar="N", help="resample to N samples per tacho-shaft revolution")
    p.add_argument("--fs", type=float, help="resample the signals to this rate (default: the training split's)")
    p.add_argument("--features", metavar="PATTERN", help="indicator columns for logreg/mlp (fnmatch, default all numeric extra columns)")
    p.add_argument("--seed", type=int, help=f"default {DEFAULTS['seed']}")
    p.add_argument("--train-split", help="default train")
    p.add_argument("--val-split", help="default validation (val names it too)")
    p.add_argument("--test-split", help="default test")
    p.add_argument("--device", help="auto (CUDA when present, the default), cpu, cuda, cuda:1 ...")
    p.add_argument("--workers", type=int, help="DataLoader worker processes (default 0)")
    p.add_argument("--no-checksums", dest="checksums", action="store_const", const=False,
                   help="skip the check of each shard's sha256 against dataset.json (once per process) for speed")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    args = vars(p.parse_args(argv))
    out, resume, quiet = args.pop("out"), args.pop("resume"), args.pop("quiet")
    options = {k: v for k, v in args.items() if v is not None}
    try:
        metrics = train(out, resume=resume, progress=not quiet, **options)
    except (ValueError, KeyError, FileNotFoundError) as e:
        print(f"train: error: {e}", file=sys.stderr)
        return 2
    print(f"{metrics['split']} split, best epoch {metrics['best_epoch']} of {metrics['epochs_run']}:\n{summary(metrics)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
