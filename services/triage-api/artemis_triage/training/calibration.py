"""Temperature-and-bias calibration of the network's logits, fitted on validation rows only.

Class weighting in training (and SMOTE, for the baselines) shifts the predicted level
frequencies away from the real ones; a per-level bias undoes that prior shift and one
temperature undoes over-confidence (Guo et al. 2017, "vector scaling" restricted to a scalar
temperature). Seven numbers are fitted, so a few hundred validation rows suffice.
"""

import numpy as np
import torch
from torch import nn

from artemis_triage.training.arrays import Array


def fit(logits: Array, y: Array, weight: Array | None = None) -> tuple[float, Array]:
    """(temperature, bias) minimising the weighted log-loss of softmax(logits / T + b)."""
    z = torch.from_numpy(logits.astype(np.float64))
    target = torch.from_numpy(y.astype(np.int64) - 1)
    w = (
        torch.ones(len(y), dtype=torch.float64)
        if weight is None
        else torch.from_numpy(weight.astype(np.float64))
    )
    log_t = torch.zeros(1, dtype=torch.float64, requires_grad=True)  # T = exp(log_t) stays > 0
    bias = torch.zeros(logits.shape[1], dtype=torch.float64, requires_grad=True)
    optimiser = torch.optim.LBFGS([log_t, bias], lr=0.5, max_iter=200, line_search_fn="strong_wolfe")

    def closure() -> torch.Tensor:
        optimiser.zero_grad()
        nll = nn.functional.cross_entropy(z / log_t.exp() + bias, target, reduction="none")
        loss = (nll * w).sum() / w.sum()
        loss.backward()  # type: ignore[no-untyped-call]  # torch stubs leave it untyped
        return loss

    optimiser.step(closure)  # type: ignore[no-untyped-call]
    centred = bias.detach().numpy() - bias.detach().numpy().mean()  # softmax ignores a shift
    return float(log_t.exp().item()), centred


def apply(logits: Array, temperature: float, bias: Array) -> Array:
    scaled = logits / temperature + bias
    scaled = scaled - scaled.max(axis=1, keepdims=True)
    e = np.exp(scaled)
    out: Array = e / e.sum(axis=1, keepdims=True)
    return out
