"""Unsupervised domain adaptation to unlabelled target windows (``--target DATA --adapt METHOD``).

- ``adabn`` (Li et al., "Adaptive batch normalization for practical domain adaptation", Pattern
  Recognition 80, 2018): train on the source as usual, then replace every batch-norm layer's running
  mean and variance by the target windows' (:func:`adabn`). The shift in amplitude, spectrum colour and
  resonance between domains shows first in these statistics; re-estimating them needs no label and
  no gradient.
- ``coral`` (Sun and Saenko, "Deep CORAL", ECCV 2016 workshops): each step adds
  ``weight * coral_loss`` between the penultimate features (``model.embed``) of the source batch and
  of a target batch of the same size, forwarded together, to the task loss (:func:`coral_loss`).
- ``dann`` (Ganin and Lempitsky, "Unsupervised domain adaptation by backpropagation", ICML 2015): a
  domain discriminator (:class:`DomainDiscriminator`) learns to tell source features from target ones
  through a gradient-reversal layer, so the feature extractor learns to make them indistinguishable;
  ``weight * dann_loss`` is added as for CORAL, the reversal ramped up by :func:`dann_lambda`.

No method reads a target label: the target windows are loaded with ``labelled=False``.
"""
from __future__ import annotations

import math

import torch
from torch import nn
from torch.utils.data import DataLoader

ADAPT = ("adabn", "coral", "dann")
ALIGN = ("coral", "dann")  # trained on a source and a target batch at every step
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


class _Reverse(torch.autograd.Function):
    @staticmethod
    def forward(ctx, x, lam):
        ctx.lam = lam
        return x.view_as(x)

    @staticmethod
    def backward(ctx, grad):
        return -ctx.lam * grad, None


def grad_reverse(x: torch.Tensor, lam: float) -> torch.Tensor:
    """Identity forward; the gradient multiplied by ``-lam`` backward (the gradient-reversal layer)."""
    return _Reverse.apply(x, lam)


def dann_lambda(progress: float) -> float:
    r"""Gradient-reversal factor :math:`2 / (1 + e^{-10 p}) - 1` at training progress :math:`p \in [0, 1]`
    (Ganin and Lempitsky 2015): 0 at the start, while the discriminator's signal is noise, near 1 from
    about a third of the training on."""
    return 2.0 / (1.0 + math.exp(-10.0 * progress)) - 1.0


class DomainDiscriminator(nn.Module):
    """Source-or-target logit from ``n_features`` penultimate features: one hidden layer of ReLUs."""

    def __init__(self, n_features: int, hidden: int = 100):
        super().__init__()
        self.net = nn.Sequential(nn.Linear(n_features, hidden), nn.ReLU(), nn.Linear(hidden, 1))

    def forward(self, f: torch.Tensor) -> torch.Tensor:
        return self.net(f)[:, 0]


def dann_loss(discriminator: nn.Module, source: torch.Tensor, target: torch.Tensor, lam: float) -> torch.Tensor:
    """Binary cross-entropy of ``discriminator`` telling ``source`` (0) from ``target`` (1) features seen
    through :func:`grad_reverse`: minimising it trains the discriminator and, reversed by ``lam``, makes
    the features domain-invariant."""
    logits = discriminator(grad_reverse(torch.cat([source, target]), lam))
    domain = torch.cat([torch.zeros(len(source)), torch.ones(len(target))]).to(logits)
    return nn.functional.binary_cross_entropy_with_logits(logits, domain)


def alignment_loss(method: str, source: torch.Tensor, target: torch.Tensor, discriminator=None,
                   progress: float = 0.0) -> torch.Tensor:
    """The loss of ``method`` (``coral`` or ``dann``) between source and target features."""
    if method == "coral":
        return coral_loss(source, target)
    return dann_loss(discriminator, source, target, dann_lambda(progress))


@torch.no_grad()
def batch_norm_statistics(model: nn.Module, batches, device) -> int:
    """Re-estimate the running mean and variance of every batch-norm layer of ``model`` on the input
    ``batches``: each becomes the mean over the batches of the batch statistics (``momentum=None``);
    the weights are not touched. Leaves ``model`` in eval mode; returns the number of windows used."""
    layers = [m for m in model.modules() if isinstance(m, BN)]
    momenta = [m.momentum for m in layers]
    for m in layers:
        m.reset_running_stats()
        m.momentum = None
    model.train()
    n = 0
    for x in batches:
        model(x.to(device))
        n += len(x)
    for m, momentum in zip(layers, momenta):
        m.momentum = momentum
    model.eval()
    return n


def adabn(model: nn.Module, items, device, batch_size: int = 256) -> int:
    """:func:`batch_norm_statistics` of ``model`` on the windows of ``items`` (in order, batches of
    ``batch_size``)."""
    return batch_norm_statistics(model, (x for x, _ in DataLoader(items, batch_size=batch_size)), device)
