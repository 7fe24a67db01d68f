"""Fault classifiers (and regressors): WDCNN and a 1-D ResNet on windows or spectra, a small 2-D CNN on
log-spectrograms, a logistic regression and an MLP on the stored condition indicators; the checkpoint
format that train writes and evaluate reads.

- :class:`WDCNN` (Zhang et al., Sensors 17:425, 2017): a wide first convolution (64 taps, stride 16)
  that acts as a learned band filter, then four small 3-tap convolutions, each with batch norm, ReLU
  and max pooling, and a 100-unit dense layer; designed for 2048-sample windows.
- :class:`ResNet1D`: the ResNet-18 layout ported to 1-D (7-tap stride-2 stem, max pool, four stages of
  two basic blocks of 3-tap convolutions, widths ``w, 2w, 4w, 8w``, global average pool), as in the
  Zhao et al. (2020) benchmark; ``base_width`` 64 is the original width, the default 16 costs about a
  sixteenth of its compute (throughput: ``benchmarks/bench_training.py``, ``docs/training.md``).
- :class:`SpecCNN`: four blocks of a 3x3 convolution, batch norm, ReLU and 2x2 max pooling (widths 16,
  32, 64, 64) and a global average pool, on ``(freqs, frames)`` log-spectrograms (``--input logspec``).
- :class:`IndicatorMLP`: per-recording features (numeric indicator columns) standardised with the
  training split's mean and standard deviation (stored as buffers, so the checkpoint carries them),
  then dense ReLU layers; ``hidden=()`` is a multinomial logistic regression.

Signal models take ``(batch, in_channels, input_length)`` (``speccnn``: ``(batch, in_channels, *input_shape)``)
and return logits (``n_classes`` outputs: 1 for a regressor); feature models take ``(batch, n_features)``.
Every model splits as ``forward(x) = head(embed(x))``: ``embed`` gives the penultimate features that
domain adaptation aligns (:mod:`training.adapt`), ``head`` is the last linear layer.
"""
from __future__ import annotations

import functools
import os

import torch
from torch import nn

CHECKPOINT_FORMAT = "gearbox-datagen-classifier/1"


class WDCNN(nn.Module):
    def __init__(self, in_channels: int, n_classes: int, input_length: int = 2048):
        super().__init__()

        def block(cin, cout, kernel, stride=1, padding=1):
            return [nn.Conv1d(cin, cout, kernel, stride, padding), nn.BatchNorm1d(cout), nn.ReLU(), nn.MaxPool1d(2, 2)]

        self.features = nn.Sequential(
            *block(in_channels, 16, 64, stride=16, padding=24),
            *block(16, 32, 3), *block(32, 64, 3), *block(64, 64, 3), *block(64, 64, 3, padding=0),
            nn.Flatten(),
        )
        with torch.no_grad():
            try:
                n = self.features(torch.zeros(2, in_channels, input_length)).shape[1]
            except RuntimeError:
                raise ValueError(f"WDCNN: windows of {input_length} samples are too short (2048 is the design)") from None
        self.classifier = nn.Sequential(nn.Linear(n, 100), nn.BatchNorm1d(100), nn.ReLU(), nn.Linear(100, n_classes))

    @property
    def head(self) -> nn.Module:
        return self.classifier[-1]

    def embed(self, x: torch.Tensor) -> torch.Tensor:
        return self.classifier[:-1](self.features(x))

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.head(self.embed(x))


class _BasicBlock(nn.Module):
    def __init__(self, cin: int, cout: int, stride: int):
        super().__init__()
        self.body = nn.Sequential(
            nn.Conv1d(cin, cout, 3, stride, 1, bias=False), nn.BatchNorm1d(cout), nn.ReLU(),
            nn.Conv1d(cout, cout, 3, 1, 1, bias=False), nn.BatchNorm1d(cout),
        )
        self.shortcut = (nn.Identity() if stride == 1 and cin == cout else
                         nn.Sequential(nn.Conv1d(cin, cout, 1, stride, bias=False), nn.BatchNorm1d(cout)))

    def forward(self, x):
        return torch.relu(self.body(x) + self.shortcut(x))


class ResNet1D(nn.Module):
    MIN_LENGTH = 32  # the stem and the four stages halve the length five times

    def __init__(self, in_channels: int, n_classes: int, input_length: int = 2048, base_width: int = 16,
                 blocks=(2, 2, 2, 2)):
        super().__init__()
        if input_length < self.MIN_LENGTH:
            raise ValueError(f"ResNet1D: windows of {input_length} samples are too short (at least {self.MIN_LENGTH})")
        w = base_width
        layers = [nn.Conv1d(in_channels, w, 7, 2, 3, bias=False), nn.BatchNorm1d(w), nn.ReLU(), nn.MaxPool1d(3, 2, 1)]
        cin = w
        for stage, n in enumerate(blocks):
            cout = w * 2**stage
            for b in range(n):
                layers.append(_BasicBlock(cin, cout, 2 if b == 0 and stage > 0 else 1))
                cin = cout
        self.features = nn.Sequential(*layers, nn.AdaptiveAvgPool1d(1), nn.Flatten())
        self.fc = nn.Linear(cin, n_classes)

    @property
    def head(self) -> nn.Module:
        return self.fc

    def embed(self, x):
        return self.features(x)

    def forward(self, x):
        return self.fc(self.features(x))


class SpecCNN(nn.Module):
    MIN_SIZE = 16  # four 2x2 poolings

    def __init__(self, in_channels: int, n_classes: int, input_shape=(65, 31), widths=(16, 32, 64, 64)):
        super().__init__()
        if min(input_shape) < self.MIN_SIZE:
            raise ValueError(f"SpecCNN: spectrograms of {tuple(input_shape)} are too small (at least "
                             f"{self.MIN_SIZE} frequencies and frames)")
        layers, cin = [], in_channels
        for w in widths:
            layers += [nn.Conv2d(cin, w, 3, 1, 1), nn.BatchNorm2d(w), nn.ReLU(), nn.MaxPool2d(2)]
            cin = w
        self.features = nn.Sequential(*layers, nn.AdaptiveAvgPool2d(1), nn.Flatten())
        self.fc = nn.Linear(cin, n_classes)

    head = ResNet1D.head
    embed = ResNet1D.embed
    forward = ResNet1D.forward


class IndicatorMLP(nn.Module):
    def __init__(self, n_features: int, n_classes: int, hidden=(64,)):
        super().__init__()
        self.register_buffer("mean", torch.zeros(n_features))
        self.register_buffer("scale", torch.ones(n_features))
        layers, n = [], n_features
        for h in hidden:
            layers += [nn.Linear(n, h), nn.ReLU()]
            n = h
        self.net = nn.Sequential(*layers, nn.Linear(n, n_classes))

    @property
    def head(self) -> nn.Module:
        return self.net[-1]

    def embed(self, x):
        return self.net[:-1]((x - self.mean) / self.scale)

    def fit_scaling(self, x: torch.Tensor) -> None:
        """Standardise by the mean and standard deviation of ``x`` (the training features only)."""
        self.mean.copy_(x.mean(dim=0))
        std = x.std(dim=0, unbiased=False)
        self.scale.copy_(torch.where(std > 0, std, torch.ones_like(std)))

    def forward(self, x):
        return self.net((x - self.mean) / self.scale)


MODELS = {
    "wdcnn": WDCNN,
    "resnet1d": ResNet1D,
    "speccnn": SpecCNN,
    "logreg": functools.partial(IndicatorMLP, hidden=()),
    "mlp": functools.partial(IndicatorMLP, hidden=(64,)),
}
SIGNAL_MODELS = ("wdcnn", "resnet1d", "speccnn")  # (in_channels, n_classes, input_length | input_shape)
SPECTROGRAM_MODELS = ("speccnn",)  # read 2-D inputs (--input logspec); the other signal models 1-D ones
# the feature models: (n_features, n_classes)


def create_model(name: str, **args) -> nn.Module:
    if name not in MODELS:
        raise ValueError(f"unknown model {name!r} (models: {', '.join(MODELS)})")
    return MODELS[name](**args)


def save_checkpoint(path, payload: dict) -> None:
    """``torch.save`` through a temporary file and a rename: an interrupted save never leaves half a file."""
    tmp = f"{path}.tmp"
    torch.save(payload, tmp)
    os.replace(tmp, path)


def load_checkpoint(path, device="cpu", keys: tuple[str, ...] = ()) -> dict:
    """The dict saved by :func:`save_checkpoint` at ``path``, which must hold ``keys``; loaded with
    ``weights_only=True`` only (a checkpoint cannot run code). Anything else is a ``ValueError`` naming
    ``path``."""
    if not os.path.isfile(path):
        raise ValueError(f"{path}: no such checkpoint file")
    try:
        ckpt = torch.load(path, map_location=device, weights_only=True)
    except Exception as e:  # RuntimeError (not a zip), UnpicklingError, EOFError...: torch's are many
        raise ValueError(f"{path}: not a readable gearbox-datagen checkpoint (truncated, or not written by "
                         f"training.train: {type(e).__name__})") from None
    missing = [k for k in keys if k not in ckpt] if isinstance(ckpt, dict) else list(keys) or ["a dict"]
    if missing:
        raise ValueError(f"{path}: not a gearbox-datagen checkpoint (no {', '.join(missing)})")
    return ckpt


def load_classifier(path, device="cpu") -> tuple[nn.Module, dict]:
    """The model of a ``model.pt`` written by :mod:`training.train`, in eval mode on ``device``, and the
    checkpoint dict: ``model``, ``model_args``, ``label_names``, ``fs_hz``, ``preprocessing`` (window,
    hop, columns, normalize, order_domain, features), ``train_data``, ``best_epoch``."""
    ckpt = load_checkpoint(path, device, ("format",))
    if ckpt.get("format") != CHECKPOINT_FORMAT:
        raise ValueError(f"{path}: not a gearbox-datagen classifier checkpoint (format {ckpt.get('format')!r})")
    model = create_model(ckpt["model"], **ckpt["model_args"])
    model.load_state_dict(ckpt["state_dict"])
    return model.to(device).eval(), ckpt
