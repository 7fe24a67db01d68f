"""Stochastic weight averaging (``--swa START``): the model a run keeps is the mean of its weights at the
end of every epoch from START on, its batch-norm statistics re-estimated for those weights (Izmailov et
al., "Averaging weights leads to wider optima and better generalization", UAI 2018).

Why: the mean of the weights along the end of training lies in a flatter region of the loss than any one
epoch's weights, and flat minima hold up better on a shifted domain (Cha et al., "SWAD: Domain
generalization by seeking flat minima", NeurIPS 2021): here from simulated to measured recordings
(docs/sim2real.md). It also frees the kept model from the epoch that a noisy simulated validation score
happens to pick. The batch-norm statistics accumulated during training belong to no single set of
weights, so they are re-estimated on the training batches (:func:`training.adapt.batch_norm_statistics`).
"""
from __future__ import annotations

import torch


class WeightAverage:
    """Running mean of a model's floating-point state (weights and batch-norm buffers), in float64;
    integer buffers (batch-norm's ``num_batches_tracked``) keep their latest value.

    Examples
    --------
    >>> model = torch.nn.Linear(1, 1, bias=False)
    >>> average = WeightAverage()
    >>> for w in (1.0, 2.0, 6.0):
    ...     _ = model.weight.data.fill_(w)
    ...     average.update(model)
    >>> average.count, float(average.averaged(model.state_dict())["weight"])
    (3, 3.0)
    """

    def __init__(self, state: dict | None = None):
        self.count = 0 if state is None else state["count"]
        self.mean = {} if state is None else dict(state["mean"])

    def update(self, model: torch.nn.Module) -> None:
        """Add ``model``'s current state to the mean."""
        self.count += 1
        for k, v in model.state_dict().items():
            v = v.detach().cpu()
            if v.is_floating_point():
                v = v.double()
                self.mean[k] = v.clone() if self.count == 1 else self.mean[k] + (v - self.mean[k]) / self.count
            else:
                self.mean[k] = v.clone()

    def averaged(self, like: dict) -> dict:
        """The mean state with the dtypes of the state dict ``like``."""
        return {k: self.mean[k].to(v.dtype) for k, v in like.items()}

    def state(self) -> dict:
        """What :class:`WeightAverage` is rebuilt from (stored in ``last.pt`` for ``--resume``)."""
        return {"count": self.count, "mean": self.mean}
