"""Unsupervised domain adaptation to unlabelled target windows (``--target DATA --adapt METHOD``).

- ``adabn`` (Li et al., "Adaptive batch normalization for practical domain adaptation", Pattern
  Recognition 80, 2018): train on the source as usual, then replace every batch-norm layer's running
  mean and variance by the target windows' (:func:`adabn`). The shift in amplitude, spectrum colour and
  resonance between domains shows first in these statistics; re-estimating them needs no label and
  no gradient.
- ``coral`` (Sun and Saenko, "Deep CORAL", ECCV 2016 workshops): each step adds
  ``weight * coral_loss`` between the penultimate features (``model.embed``) of the source batch and
  of a target batch of the same size, forwarded together, to the task loss (:func:`coral_loss`).

Neither reads a target label: the target windows are loaded with ``labelled=False``.
"""
from __future__ import annotations

import torch
from torch import nn
from torch.utils.data import DataLoader

ADAPT = ("adabn", "coral")
BN = (nn.BatchNorm1d, nn.BatchNorm2d)


def covariance(f: torch.Tensor) -> torch.Tensor:
    r"""Feature covariance :math:`C = (F - \bar F)^\top (F - \bar F) / (n - 1)` of ``f`` ``(n, d)``."""
    d = f - f.mean(dim=0, keepdim=True)
    return d.T @ d / max(len(f) - 1, 1)


def coral_loss(source: torch.Tensor, target: torch.Tensor) -> torch.Tensor:
    r"""Deep CORAL loss :math:`\lVert C_S - C_T\rVert_F^2 / (4 d^2)` between the covariances of source and
    target features ``(n, d)`` (Sun and Saenko 2016): 0 when the second-order statistics agree, whatever
    the means (which batch norm aligns)."""
    d = source.shape[1]
    return ((covariance(source) - covariance(target)) ** 2).sum() / (4 * d * d)


@torch.no_grad()
def adabn(model: nn.Module, items, device, batch_size: int = 256) -> int:
    """Re-estimate the running mean and variance of every batch-norm layer of ``model`` on ``items``
    (in order, batches of ``batch_size``): each becomes the mean over the batches of the batch
    statistics (``momentum=None``); the weights are not touched. Leaves ``model`` in eval mode; returns
    the number of windows used."""
    layers = [m for m in model.modules() if isinstance(m, BN)]
    momenta = [m.momentum for m in layers]
    for m in layers:
        m.reset_running_stats()
        m.momentum = None
    model.train()
    n = 0
    for x, _ in DataLoader(items, batch_size=batch_size):
        model(x.to(device))
        n += len(x)
    for m, momentum in zip(layers, momenta):
        m.momentum = momentum
    model.eval()
    return n
