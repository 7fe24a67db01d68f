"""Train a fault classifier on a gearbox-datagen dataset::

    python -m training.train --data datasets/quickstart --model wdcnn --epochs 30 --out runs/quickstart-wdcnn
    python -m training.train --out runs/quickstart-wdcnn --resume --epochs 40   # continue (or extend) a run
    python -m training.train --data datasets/sim --input envelope --target datasets/real --adapt adabn --out runs/s2r
    python -m training.train --data datasets/sim --task regression --target-column fault_size_mm --out runs/size

Models (:mod:`training.models`): ``wdcnn`` and ``resnet1d`` read windows of the signals (default 2048
samples of ``accel``, standardised per window; ``--order-domain N`` resamples to N samples per shaft
revolution first) or, with ``--input envelope|order``, their squared-envelope or order spectra;
``speccnn`` reads log-spectrograms (``--input logspec``, its default model); ``logreg`` and ``mlp`` the
numeric indicator columns of each recording (:mod:`training.inputs`).

Domain adaptation (:mod:`training.adapt`): ``--target DATA --adapt adabn|coral|dann`` adapts the model to the
windows of every split of DATA, whose labels are never read (the model is still selected on the
source validation split). The run keeps the mean of the weights of every epoch from ``--swa EPOCH`` on
(default 5; :mod:`training.swa`), or with ``--swa 0`` (or when it ends before) the best epoch's. ``--task regression --target-column COLUMN`` trains a regressor (MSE on the
standardised target, selected by validation MAE; :mod:`training.regression` for healthy and unsized
recordings).

Honest by construction: the dataset's splits are by recording (a recording in two splits is refused:
:class:`LeakageError`); the run is stopped early (``--patience`` epochs without improvement of the
validation macro-F1, ties by validation loss) and, without weight averaging, its best epoch selected on the
validation split only; the test split is
read once, after training, by the same code as ``training.evaluate``. Deterministic for a seed on the
CPU (shuffling is seeded per epoch, so a resumed run equals an uninterrupted one); CUDA is used when
present (``--device``), not bit-exact.

Writes to ``--out``: ``model.pt`` (best or averaged weights, label names, sample rate, preprocessing: what
``training.evaluate`` needs), ``last.pt`` (the state ``--resume`` continues from), ``metrics.json``
(test metrics, or validation ones without a test split: accuracy, balanced accuracy, macro-F1, per-class
recall, confusion matrix, label names, or a regressor's MAE and rank correlation; per recording too;
history, config), ``confusion.png`` (a regressor: ``regression.png``), ``curves.png``.
Exit codes: 0 done, 2 bad input (arguments, dataset, leaking splits).
"""
from __future__ import annotations

import copy
import dataclasses
import json
import sys
import time
from pathlib import Path

import numpy as np
import torch
from torch.utils.data import DataLoader
from tqdm import tqdm

from datagen.dataset import storage

from . import parser, regression
from .adapt import ADAPT, ALIGN, DomainDiscriminator, adabn, alignment_loss, batch_norm_statistics
from .augment import AUGMENTS, FIRST_PATH_PRIOR, PathPrior, augment, check_augments
from .data import feature_columns
from .evaluate import dataset_for, device_for, outputs, predict, score_task, summary, write_figure
from .inputs import INPUTS, input_shape
from .metrics import classification_metrics, plot_curves
from .swa import WeightAverage
from .models import (CHECKPOINT_FORMAT, MODELS, SIGNAL_MODELS, SPECTROGRAM_MODELS, create_model, load_checkpoint,
                     save_checkpoint)

DEFAULTS = {
    "data": None, "model": None, "epochs": 30, "batch_size": 64, "lr": 1e-3, "weight_decay": 1e-4,
    "window": 2048, "hop": None, "columns": ["accel"], "normalize": "per_window", "order_domain": None,
    "fs": None, "features": None, "patience": 10, "seed": 0, "train_split": "train", "val_split": "validation",
    "test_split": "test", "device": "auto", "workers": 0, "checksums": True, "input": "raw", "band": None,
    "nperseg": 128, "target": None, "adapt": None, "adapt_weight": 1.0, "task": "classification",
    "target_column": None, "augment": None, "path_prior": None, "swa": None,
}
TASKS = ("classification", "regression")
SWA_FROM = 5  # default --swa: the mean of the weights from epoch 5 on
RESUME_MAY_CHANGE = ("epochs", "patience", "device", "workers", "checksums")
RESUME_STATE = ("config", "history", "best_epoch", "best_score", "best_state", "model", "optimizer")  # last.pt, and "swa"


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
        if cfg["input"] not in INPUTS:
            raise ValueError(f"input: one of {', '.join(INPUTS)}, not {cfg['input']!r}")
        cfg["model"] = cfg["model"] or ("speccnn" if cfg["input"] == "logspec" else "wdcnn")
        if cfg["model"] not in MODELS:
            raise ValueError(f"unknown model {cfg['model']!r} (models: {', '.join(MODELS)})")
        small = [k for k in ("epochs", "patience", "batch_size", "window") if cfg[k] < 1]
        if small:
            raise ValueError(f"train: {', '.join(small)} must be at least 1")
        cfg["swa"] = SWA_FROM if cfg["swa"] is None else cfg["swa"]
        if cfg["swa"] < 0:
            raise ValueError(f"swa: the first epoch averaged, or 0 for none; not {cfg['swa']}")
        if cfg["augment"] is None:  # by default every augmentation where it applies
            cfg["augment"] = AUGMENTS if _augmentable(cfg) else ()
        cfg["augment"] = list(check_augments(cfg["augment"]))
        cfg["path_prior"] = dataclasses.asdict(PathPrior.from_dict(cfg["path_prior"] or {}))  # stored: resumed as trained
        _check_options(cfg)
        cfg["hop"] = cfg["hop"] or max(1, cfg["window"] // 2)
        cfg["columns"] = list(cfg["columns"])
        cfg["band"] = None if cfg["band"] is None else [float(b) for b in cfg["band"]]
        return cfg, None
    if not last.exists():
        raise FileNotFoundError(f"{last}: no run to resume")
    state = load_checkpoint(last, "cpu", RESUME_STATE)
    # a run from before an option existed ran with its default
    cfg = DEFAULTS | {"augment": [], "path_prior": dataclasses.asdict(FIRST_PATH_PRIOR), "swa": 0} | state["config"]
    changed = [k for k, v in options.items() if k not in RESUME_MAY_CHANGE and v != cfg[k]]
    if changed:
        raise ValueError(f"--resume: {', '.join(changed)} differ from the run in {out} (only "
                         f"{', '.join(RESUME_MAY_CHANGE)} may change)")
    return cfg | {k: v for k, v in options.items() if k in RESUME_MAY_CHANGE}, state


def _check_options(cfg: dict) -> None:
    """Refuse combinations of the input, model, adaptation and task options that cannot work, naming the
    option."""
    model, kind = cfg["model"], cfg["input"]
    if model not in SIGNAL_MODELS and kind != "raw":
        raise ValueError(f"input: the {model} baseline reads indicator columns, not --input {kind}")
    if model in SIGNAL_MODELS and (model in SPECTROGRAM_MODELS) != (kind == "logspec"):
        raise ValueError(f"input: {model} reads {'log-spectrograms (--input logspec)' if model in SPECTROGRAM_MODELS else '1-D inputs'}"
                         f", not --input {kind}" + (" (use --model speccnn)" if kind == "logspec" else ""))
    if kind == "order" and not cfg["order_domain"]:
        raise ValueError("input: order needs --order-domain N (samples per revolution of the tacho shaft)")
    if cfg["band"] is not None and (kind != "envelope" or len(cfg["band"]) != 2 or not 0 < cfg["band"][0] < cfg["band"][1]):
        raise ValueError(f"band: two edges 0 < LO < HI, with --input envelope only (got {cfg['band']}, input {kind})")
    if kind == "logspec" and (cfg["nperseg"] < 2 or cfg["nperseg"] % 2 or cfg["nperseg"] > cfg["window"]):
        raise ValueError(f"nperseg: even, at least 2 and at most the window ({cfg['window']}), not {cfg['nperseg']}")
    if (cfg["adapt"] is None) != (cfg["target"] is None):
        raise ValueError("adapt: --target DATA and --adapt METHOD go together (unlabelled target data and how "
                         "to adapt to it)")
    if cfg["adapt"] is not None:
        if cfg["adapt"] not in ADAPT:
            raise ValueError(f"adapt: one of {', '.join(ADAPT)}, not {cfg['adapt']!r}")
        if model not in SIGNAL_MODELS:
            raise ValueError(f"adapt: the {model} baseline has no batch norm or features to adapt; use a signal model")
        if cfg["adapt_weight"] < 0:
            raise ValueError(f"adapt_weight: at least 0, not {cfg['adapt_weight']}")
    if cfg["augment"] and not _augmentable(cfg):
        raise ValueError(f"augment: raw windows only (--input raw with a signal model), not {model} on --input {kind}")
    if cfg["task"] not in TASKS:
        raise ValueError(f"task: one of {', '.join(TASKS)}, not {cfg['task']!r}")
    if (cfg["task"] == "regression") != (cfg["target_column"] is not None):
        raise ValueError("target_column: --task regression needs --target-column COLUMN (e.g. fault_size_mm), "
                         "and only a regression has one")


def _augmentable(cfg: dict) -> bool:
    return cfg["model"] in SIGNAL_MODELS and cfg["input"] == "raw"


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
    regressor = cfg["task"] == "regression"
    fs = _model_rate(ds, cfg)
    rate = cfg["order_domain"] or fs
    if cfg["band"] is not None and rate and cfg["band"][1] >= rate / 2:
        raise ValueError(f"band: {cfg['band'][1]:g} is not below half the model's rate ({rate / 2:g}"
                         f"{' orders' if cfg['order_domain'] else ' Hz'})")
    pre = {"window": cfg["window"], "hop": cfg["window"], "columns": cfg["columns"], "normalize": cfg["normalize"],
           "order_domain": cfg["order_domain"], "features": None, "input": cfg["input"], "band": cfg["band"],
           "nperseg": cfg["nperseg"]}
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
    outputs_n = 1 if regressor else len(labels)
    shape = input_shape(cfg["input"], cfg["window"], cfg["nperseg"])
    args = ({"in_channels": len(cfg["columns"]), "n_classes": outputs_n,
             **({"input_shape": list(shape)} if name in SPECTROGRAM_MODELS else {"input_length": shape[0]})}
            if signal else {"n_features": len(pre["features"]), "n_classes": outputs_n})
    task = {"task": cfg["task"]}
    if regressor:
        y = regression.targets(train_items.recordings, cfg["target_column"])
        known = y[np.isfinite(y)]
        if not len(known):
            raise ValueError(f"target_column: no training recording has a known {cfg['target_column']}")
        task["regression"] = {"column": cfg["target_column"], "mean": float(known.mean()),
                          "scale": float(known.std()) or 1.0}
    fit_items, val_truth = _supervised(train_items, task), _supervised(val_items, task)
    if regressor and not (len(fit_items) and len(val_truth)):
        raise ValueError(f"target_column: no training or validation window of known {cfg['target_column']}")
    target_items = _target_items(cfg, name, pre, fs) if cfg["target"] else None

    dev = device_for(cfg["device"])
    torch.backends.cudnn.deterministic, torch.backends.cudnn.benchmark = True, False
    torch.manual_seed(cfg["seed"])
    model = create_model(name, **args)
    if not signal:
        model.fit_scaling(torch.from_numpy(train_items.features))
    model.to(dev)
    disc = DomainDiscriminator(model.head.in_features).to(dev) if cfg["adapt"] == "dann" else None
    opt = torch.optim.Adam([*model.parameters(), *(disc.parameters() if disc else [])], lr=cfg["lr"],
                           weight_decay=cfg["weight_decay"])
    history, best_epoch, best_score, best_state = [], None, None, None
    average = WeightAverage()
    if state is not None:
        model.load_state_dict(state["model"])
        if disc is not None:
            disc.load_state_dict(state["discriminator"])
        opt.load_state_dict(state["optimizer"])
        average = WeightAverage(state.get("swa"))
        history, best_epoch, best_score, best_state = (state["history"], state["best_epoch"],
                                                       tuple(state["best_score"]), state["best_state"])
    out.mkdir(parents=True, exist_ok=True)
    checkpoint = {"format": CHECKPOINT_FORMAT, "model": name, "model_args": args, "label_names": labels,
                  "fs_hz": fs, "preprocessing": pre, "train_data": str(cfg["data"]),
                  "dataset": {"name": ds.info.get("name"), "version": ds.info.get("version")}, "config": cfg, **task}
    loss_fn = torch.nn.MSELoss() if regressor else torch.nn.CrossEntropyLoss()
    val_idx = val_truth.index if regressor else slice(None)  # the windows the validation loss reads
    val_y = torch.from_numpy(val_truth.y) if regressor else torch.as_tensor(val_items.labels)

    def validate():  # the validation loss, scores (val_* keys) and selection key of the model as it is
        raw = predict(model, val_items, dev)
        val_loss = float(loss_fn(_squeeze(torch.from_numpy(raw[val_idx]), regressor), val_y))
        return (val_loss, *_validation(checkpoint, val_items, raw, val_loss))

    stopped = False
    prior = PathPrior.from_dict(cfg["path_prior"])
    for epoch in range(len(history) + 1, cfg["epochs"] + 1):
        if best_epoch is not None and history[-1]["epoch"] - best_epoch >= cfg["patience"]:
            stopped = True
            break
        t0 = time.perf_counter()
        loader = _epoch_loader(fit_items, cfg, epoch, cfg["workers"])
        targets = _target_batches(target_items, len(loader), cfg, epoch) if cfg["adapt"] in ALIGN else None
        nuisance = torch.Generator().manual_seed(_epoch_seed(cfg["seed"] + 2, epoch))
        model.train()
        total, n = 0.0, 0
        bar = tqdm(loader, desc=f"epoch {epoch}/{cfg['epochs']}", disable=not progress, leave=False)
        for step, (x, y) in enumerate(bar):
            x, y = _augmented(x, cfg, nuisance, prior).to(dev), y.to(dev)
            opt.zero_grad()
            if targets is None:
                loss = loss_fn(_squeeze(model(x), regressor), y)
            else:  # source and target forwarded together: batch norm sees both domains, as at test time
                f = model.embed(torch.cat([x, next(targets)[0].to(dev)]))
                align = alignment_loss(cfg["adapt"], f[:len(x)], f[len(x):], disc,
                                       (epoch - 1 + step / len(loader)) / cfg["epochs"])
                loss = loss_fn(_squeeze(model.head(f[:len(x)]), regressor), y) + cfg["adapt_weight"] * align
            loss.backward()
            opt.step()
            total, n = total + loss.item() * len(y), n + len(y)
            bar.set_postfix(loss=f"{total / n:.4f}")
        val_loss, val, score_key = validate()
        if cfg["swa"] and epoch >= cfg["swa"]:
            average.update(model)
        history.append({"epoch": epoch, "train_loss": total / n, "val_loss": val_loss, **val,
                        "seconds": round(time.perf_counter() - t0, 3)})
        if best_score is None or score_key > best_score:
            best_epoch, best_score = epoch, score_key
            best_state = copy.deepcopy({k: v.cpu() for k, v in model.state_dict().items()})
            save_checkpoint(out / "model.pt", checkpoint | {"state_dict": best_state, "best_epoch": best_epoch,
                                                           "val_metrics": {k[4:]: v for k, v in val.items()}})
        save_checkpoint(out / "last.pt", {"config": cfg, "history": history, "best_epoch": best_epoch,
                                          "best_score": list(best_score), "best_state": best_state,
                                          "model": model.state_dict(), "optimizer": opt.state_dict(), "swa": average.state(),
                                          **({"discriminator": disc.state_dict()} if disc else {})})
        if progress:
            tqdm.write(f"epoch {epoch}: train loss {total / n:.4f}, val loss {val_loss:.4f}, "
                       + ", ".join(f"{k.replace('_', ' ')} {v:.4f}" for k, v in val.items())
                       + (" *" if best_epoch == epoch else ""))

    model.load_state_dict(best_state)
    swa = None
    if average.count:  # the mean of the epochs' weights replaces the best epoch's
        model.load_state_dict(average.averaged(best_state))
        batch_norm_statistics(model, _training_inputs(fit_items, target_items, cfg, prior), dev)
        best_state = {k: v.cpu() for k, v in model.state_dict().items()}
        swa = {"from_epoch": cfg["swa"], "epochs": average.count}
        save_checkpoint(out / "model.pt", checkpoint | {"state_dict": best_state, "best_epoch": best_epoch, "swa": swa,
                                                       "val_metrics": {k[4:]: v for k, v in validate()[1].items()}})
    parts = {"validation": val_items, **({"test": test_items} if test_items is not None else {})}
    results = {role: score_task(checkpoint, [(items, outputs(checkpoint, predict(model, items, dev)))])
               for role, items in parts.items()}
    reported = "test" if test_items is not None else "validation"
    adaptation = None
    if cfg["adapt"]:
        adaptation = {"method": cfg["adapt"], "target": str(cfg["target"]), "target_windows": len(target_items),
                      **({"weight": cfg["adapt_weight"]} if cfg["adapt"] in ALIGN else {}),
                      "selection": "source validation split; the target's labels are never read"}
    if cfg["adapt"] == "adabn":  # the source splits above are scored with the source statistics
        adabn(model, target_items, dev)
        save_checkpoint(out / "model.pt", load_checkpoint(out / "model.pt") | {
            "state_dict": {k: v.cpu() for k, v in model.state_dict().items()}, "source_state_dict": best_state,
            "adaptation": adaptation})
    elif adaptation:
        save_checkpoint(out / "model.pt", load_checkpoint(out / "model.pt") | {"adaptation": adaptation})
    metrics = {"model": name, "data": str(cfg["data"]), "split": cfg["test_split"] if test_items is not None else cfg["val_split"],
               "input": cfg["input"], "task": cfg["task"], **results[reported][0],
               "validation": results["validation"][0], "best_epoch": best_epoch,
               "epochs_run": len(history), "stopped_early": stopped, "adaptation": adaptation, "swa": swa,
               "selection": (f"weights averaged over epochs {cfg['swa']}-{len(history)} (stopped on the validation "
                             "split)" if swa else f"best validation {'MAE' if regressor else 'macro-F1'}, ties by "
                             "validation loss") + "; the test split is not used",
               "conditions": {role: _conditions(items) for role, items in
                              {"train": train_items, **parts}.items()},
               "config": cfg, "history": history}
    (out / "metrics.json").write_text(json.dumps(metrics, indent=2) + "\n")
    write_figure(metrics, results[reported][1], out, f"{name}, {reported} split of {Path(str(cfg['data'])).name}")
    plot_curves(history, out / "curves.png", best_epoch)
    return metrics


class _Supervised(torch.utils.data.Dataset):
    """The windows of ``items`` whose target is known, with the standardised target as the label."""

    def __init__(self, items, y: np.ndarray):
        self.items, self.index = items, np.flatnonzero(np.isfinite(y))
        self.y = y[self.index].astype(np.float32)

    def __len__(self) -> int:
        return len(self.index)

    def __getitem__(self, i: int):
        return self.items[int(self.index[i])][0], torch.tensor(self.y[i])


def _supervised(items, task: dict):
    """What the loss reads: ``items`` themselves for a classifier, their sized windows for a regressor."""
    if task["task"] != "regression":
        return items
    t = task["regression"]
    y = regression.targets(items.recordings, t["column"])[items.recording_index]
    return _Supervised(items, (y - t["mean"]) / t["scale"])


def _squeeze(out: torch.Tensor, regressor: bool) -> torch.Tensor:
    return out[:, 0] if regressor else out


def _validation(checkpoint: dict, items, raw: np.ndarray, val_loss: float) -> tuple[dict, tuple]:
    """The validation scores of an epoch (``val_*`` history keys) and the key the best epoch maximises:
    macro-F1 (a regressor: minus the MAE of its sized windows), ties by the lower validation loss."""
    if checkpoint["task"] == "regression":
        m, _ = regression.score([(items, outputs(checkpoint, raw))], checkpoint["regression"]["column"])
        return {"val_mae": m["mae"]}, (-m["mae"], -val_loss)
    names = checkpoint["label_names"]
    m = classification_metrics(np.array(names, dtype=object)[items.labels], raw.argmax(axis=1), names)
    return ({"val_accuracy": m["accuracy"], "val_macro_f1": m["macro_f1"], "val_balanced_accuracy": m["balanced_accuracy"]},
            (m["macro_f1"], -val_loss))


def _target_items(cfg: dict, name: str, pre: dict, fs):
    """The windows of every split of the ``--target`` dataset, cut as the model reads them, labels not
    read (``labelled=False``)."""
    ds = storage.open_dataset(cfg["target"], checksums=cfg.get("checksums", True))
    parts = [dataset_for(name, pre, fs, ds, split, labelled=False) for split in ds.splits]
    items = torch.utils.data.ConcatDataset(parts)
    if not len(items):
        raise ValueError(f"target: {ds.url}: no window of {cfg['window']} samples in any recording")
    return items


def _augmented(x: torch.Tensor, cfg: dict, g: torch.Generator, prior: PathPrior) -> torch.Tensor:
    """A training batch with the run's augmentations drawn from ``g``."""
    if not cfg["augment"]:
        return x
    return augment(x, cfg["augment"], g, per_window=cfg["normalize"] == "per_window", prior=prior)


def _epoch_loader(fit_items, cfg: dict, epoch: int, workers: int = 0) -> DataLoader:
    """The shuffled training batches of ``epoch``; a last partial batch is dropped (one window alone
    cannot give batch norm its statistics) unless it is the only one."""
    return DataLoader(fit_items, batch_size=cfg["batch_size"], shuffle=True, num_workers=workers,
                      generator=torch.Generator().manual_seed(_epoch_seed(cfg["seed"], epoch)),
                      drop_last=len(fit_items) > cfg["batch_size"])


def _training_inputs(fit_items, target_items, cfg: dict, prior: PathPrior):
    """One pass over the training windows as training forwards them (augmented; for coral and dann beside a
    target batch), seeded apart from every epoch: the batches :class:`WeightAverage`'s batch norm is
    re-estimated on."""
    g = torch.Generator().manual_seed(_epoch_seed(cfg["seed"] + 2, 0))
    loader = _epoch_loader(fit_items, cfg, 0)
    targets = _target_batches(target_items, len(loader), cfg, 0) if cfg["adapt"] in ALIGN else None
    for x, _ in loader:
        x = _augmented(x, cfg, g, prior)
        yield x if targets is None else torch.cat([x, next(targets)[0]])


def _target_batches(items, steps: int, cfg: dict, epoch: int):
    """``steps`` random target batches of ``batch_size`` windows (with replacement), seeded by
    ``(seed, epoch)`` as the source shuffling is."""
    g = torch.Generator().manual_seed(_epoch_seed(cfg["seed"] + 1, epoch))
    sampler = torch.utils.data.RandomSampler(items, replacement=True, num_samples=steps * cfg["batch_size"], generator=g)
    return iter(DataLoader(items, batch_size=cfg["batch_size"], sampler=sampler))


def main(argv: list[str] | None = None) -> int:
    p = parser("python -m training.train", __doc__, "0 done, 2 bad input (arguments, dataset, leaking splits, "
               "checkpoint).")
    p.add_argument("--data", metavar="DIR_OR_URL", help="dataset (required for a new run)")
    p.add_argument("--model", choices=list(MODELS), help="default wdcnn (speccnn for --input logspec)")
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
    p.add_argument("--input", choices=INPUTS, help="what the model reads: raw windows (default), their "
                   "squared-envelope spectrum, order spectrum (needs --order-domain) or log-spectrogram")
    p.add_argument("--band", type=float, nargs=2, metavar=("LO", "HI"), help="--input envelope: the demodulation "
                   "band, Hz (orders with --order-domain; default: chosen per window by the fast kurtogram)")
    p.add_argument("--nperseg", type=int, help=f"--input logspec: frame length, samples (default {DEFAULTS['nperseg']}, hop half of it)")
    p.add_argument("--augment", nargs="+", choices=(*AUGMENTS, "none"), help="raw input: random nuisances drawn per "
                   "training window (training.augment): path (a random transfer path), noise (white, 10-40 dB SNR), "
                   "polarity (default all three with a signal model on raw windows; none to train without)")
    p.add_argument("--swa", type=int, metavar="EPOCH", help="keep the mean of the weights of every epoch from EPOCH "
                   "on (stochastic weight averaging, training.swa), batch norm re-estimated for it, instead of the "
                   f"best epoch's weights (default {SWA_FROM}; 0, or a run that ends before EPOCH: the best epoch's)")
    p.add_argument("--target", metavar="DIR_OR_URL", help="unlabelled target data (every split; labels never read) for --adapt")
    p.add_argument("--adapt", choices=ADAPT, help="domain adaptation to --target: adabn (target batch-norm "
                   "statistics), coral (Deep CORAL feature alignment) or dann (domain-adversarial)")
    p.add_argument("--adapt-weight", type=float, help=f"coral, dann: weight of the alignment loss (default {DEFAULTS['adapt_weight']})")
    p.add_argument("--task", choices=TASKS, help="default classification")
    p.add_argument("--target-column", metavar="COLUMN", help="--task regression: the scalar column to estimate, e.g. fault_size_mm")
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
    kept = (f"weights averaged over epochs {metrics['swa']['from_epoch']}-{metrics['epochs_run']}" if metrics["swa"]
            else f"best epoch {metrics['best_epoch']} of {metrics['epochs_run']}")
    print(f"{metrics['split']} split, {kept}:\n{summary(metrics)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
