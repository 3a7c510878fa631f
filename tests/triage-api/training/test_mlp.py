"""mlp's own Adamax: the weights torch.optim.Adamax gives, bit for bit, so no model changes with it."""

import pytest
import torch

from artemis_triage.training import mlp


def _trained(optimiser_for: str, weight_decay: float, steps: int = 200) -> list[torch.Tensor]:
    torch.manual_seed(7)
    net = mlp.build(12, mlp.PAPER)
    params = list(net.parameters())
    if optimiser_for == "torch":
        optimiser: torch.optim.Optimizer | mlp.Adamax = torch.optim.Adamax(
            params, lr=0.01, weight_decay=weight_decay, foreach=False
        )
    else:
        optimiser = mlp.Adamax(params, lr=0.01, weight_decay=weight_decay)
    g = torch.Generator().manual_seed(1)
    x, y = torch.randn(512, 12, generator=g), torch.randint(0, 5, (512,), generator=g)
    for _ in range(steps):
        idx = torch.randint(0, 512, (64,), generator=g)
        optimiser.zero_grad()
        torch.nn.functional.cross_entropy(net(x[idx]), y[idx]).backward()
        optimiser.step()
    return [p.detach().clone() for p in params]


@pytest.mark.parametrize("weight_decay", [1e-6, 0.0])
def test_adamax_is_torchs_bit_for_bit(weight_decay: float) -> None:
    ours, torchs = _trained("ours", weight_decay), _trained("torch", weight_decay)
    assert all(torch.equal(a, b) for a, b in zip(ours, torchs, strict=True))
    assert not torch.equal(ours[0], _trained("ours", weight_decay, steps=1)[0])  # it did train
