"""Training and inference throughput of the classifiers on the CPU, in windows per second (figures printed).

    python benchmarks/bench_training.py [--threads 1 2] [--batch 64] [--seconds 3] [--smoke]

For each model (``wdcnn``, ``resnet1d`` on 2048-sample single-channel windows; ``logreg``, ``mlp`` on 20
indicator features): a training step (forward, cross-entropy, backward, Adam) and inference in eval
mode, on random tensors, for each thread count; the median of timed repeats after a warm-up. Also the
loader: ``WindowDataset`` (per-window standardisation) through a ``DataLoader`` over a small synthetic
dataset written to a temporary folder, and in the order domain; and the cost of domain adaptation: a
wdcnn step with CORAL or DANN (a target batch forwarded beside the source batch) against one without. On a machine shared with other jobs,
several threads can be far slower than one (OpenMP threads spin for busy cores): compare the rows.
"""
from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time

import numpy as np
import torch

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.dirname(HERE))

from datagen.dataset import storage  # noqa: E402
from training.adapt import DomainDiscriminator, alignment_loss  # noqa: E402
from training.data import WindowDataset  # noqa: E402
from training.models import SIGNAL_MODELS, create_model  # noqa: E402

N_CLASSES = 10
N_FEATURES = 20


def _median_rate(step, items: int, seconds: float) -> float:
    """Items per second of ``step()``: two warm-up calls, then repeats for about ``seconds``; the median."""
    step(), step()
    times, start = [], time.perf_counter()
    while time.perf_counter() - start < seconds or len(times) < 3:
        t = time.perf_counter()
        step()
        times.append(time.perf_counter() - t)
    return items / float(np.median(times))


def model_rates(name: str, batch: int, seconds: float) -> tuple[float, float]:
    torch.manual_seed(0)
    if name in SIGNAL_MODELS:
        model = create_model(name, in_channels=1, n_classes=N_CLASSES, input_length=2048)
        x = torch.randn(batch, 1, 2048)
    else:
        model = create_model(name, n_features=N_FEATURES, n_classes=N_CLASSES)
        x = torch.randn(batch, N_FEATURES)
    y = torch.randint(0, N_CLASSES, (batch,))
    opt = torch.optim.Adam(model.parameters(), lr=1e-3)

    def train_step():
        opt.zero_grad()
        torch.nn.functional.cross_entropy(model(x), y).backward()
        opt.step()

    model.train()
    train = _median_rate(train_step, batch, seconds)
    model.eval()
    with torch.no_grad():
        infer = _median_rate(lambda: model(x), batch, seconds)
    return train, infer


def adaptation_rates(batch: int, seconds: float) -> dict:
    """Source windows per second of a wdcnn training step without adaptation and with CORAL or DANN,
    which forward a target batch of the same size beside the source batch (as ``training.train``)."""
    rates = {}
    for method in (None, "coral", "dann"):
        torch.manual_seed(0)
        model = create_model("wdcnn", in_channels=1, n_classes=N_CLASSES, input_length=2048)
        disc = DomainDiscriminator(model.head.in_features) if method == "dann" else None
        opt = torch.optim.Adam([*model.parameters(), *(disc.parameters() if disc else [])], lr=1e-3)
        x, t, y = torch.randn(batch, 1, 2048), torch.randn(batch, 1, 2048), torch.randint(0, N_CLASSES, (batch,))

        def step():
            opt.zero_grad()
            if method is None:
                loss = torch.nn.functional.cross_entropy(model(x), y)
            else:
                f = model.embed(torch.cat([x, t]))
                loss = torch.nn.functional.cross_entropy(model.head(f[:batch]), y) + alignment_loss(
                    method, f[:batch], f[batch:], disc, 0.5)
            loss.backward()
            opt.step()

        model.train()
        rates[method or "none"] = _median_rate(step, batch, seconds)
    return rates


def loader_rate(folder: str, batch: int, seconds: float, order_domain: int | None = None) -> float:
    ds = WindowDataset(folder, "train", window=2048, hop=1024, order_domain=order_domain)
    loader = torch.utils.data.DataLoader(ds, batch_size=batch, shuffle=True)

    def epoch():
        for _ in loader:
            pass

    return _median_rate(epoch, len(ds), seconds)


def synthetic_dataset(folder: str, rows: int = 32, n: int = 48000) -> None:
    rng = np.random.default_rng(0)
    schema = storage.row_schema(n, ["a"], label_names=["x"])
    tacho = (np.arange(n) % 4800 < 150).astype(np.float32)  # 10 Hz at 48 kHz
    base = {"split": "train", "label": 0, "label_name": "x", "fault_type": "healthy", "fault_component": "none",
            "fault_extent": "none", "fault_size_mm": 0.0, "fault_depth_mm": 0.0, "fault_severity": 0.0, "speed_hz": 10.0,
            "load_nm": 0.0, "fs_hz": 48e3, "seed": 0, "params": {}, "tacho": tacho}
    data = [base | {"sample_id": f"s{i}", "index": i, "accel": rng.normal(size=n).astype(np.float32)} for i in range(rows)]
    storage.write_shard(f"{folder}/{storage.shard_name('train', 0, 1)}", data, schema)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--threads", type=int, nargs="+", default=sorted({1, os.cpu_count() or 1}))
    ap.add_argument("--batch", type=int, default=64)
    ap.add_argument("--seconds", type=float, default=3.0, help="timing per figure")
    ap.add_argument("--smoke", action="store_true", help="one thread, batches of 4, 0.01 s per figure, a dataset of "
                    "4 recordings: a quick run of every measurement, figures meaningless")
    a = ap.parse_args()
    if a.smoke:
        a.threads, a.batch, a.seconds = [1], 4, 0.01
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    print(f"torch {torch.__version__}, {os.cpu_count()} cores, load average {load:.1f}; batch {a.batch}; "
          "windows (or feature vectors) per second, median of repeats")
    print(f"{'model':<10} {'threads':>7} {'train/s':>10} {'infer/s':>10} {'parameters':>11}")
    for name in ("wdcnn", "resnet1d", "mlp", "logreg"):
        for threads in a.threads:
            torch.set_num_threads(threads)
            train, infer = model_rates(name, a.batch, a.seconds)
            args = ({"in_channels": 1, "input_length": 2048} if name in SIGNAL_MODELS else {"n_features": N_FEATURES})
            params = sum(p.numel() for p in create_model(name, n_classes=N_CLASSES, **args).parameters())
            print(f"{name:<10} {threads:>7} {train:>10.0f} {infer:>10.0f} {params:>11,}")
    torch.set_num_threads(1)
    rates = adaptation_rates(a.batch, a.seconds)
    print("adaptation, wdcnn, one thread, source windows/s: " + ", ".join(
        f"{k} {v:.0f}" + ("" if k == "none" else f" ({rates['none'] / v:.2f}x the time)") for k, v in rates.items()))
    with tempfile.TemporaryDirectory() as tmp:
        synthetic_dataset(tmp, 4 if a.smoke else 32)
        print(f"loader: WindowDataset + DataLoader, 2048-sample windows, hop 1024, per-window standardisation: "
              f"{loader_rate(tmp, a.batch, a.seconds):.0f} windows/s; order domain (order_domain=512, resampled "
              f"when the dataset is opened, not per window): {loader_rate(tmp, a.batch, a.seconds, 512):.0f} windows/s")


if __name__ == "__main__":
    main()
