"""The seed paper's multi-layer perceptron, in PyTorch, and the loop that trains it.

Paper (Sec. Models): four hidden layers of 50 ReLU units, a 5-way softmax, Adamax with learning
rate 0.01 and weight decay 1e-6, categorical cross-entropy, 5000 steps, keeping the weights with
the best validation accuracy. ``PAPER`` is exactly that; the paper does not give a batch size, so
we use 128. ``ARTEMIS`` is the same network trained for the shipped model: a smaller learning
rate and larger batches (the paper's setting peaks within a few hundred steps and then
overfits), and checkpoint selection on validation log-loss, which keeps probabilities honest
for the calibration and decision layers that follow.
"""

import copy
from dataclasses import dataclass, replace
from typing import Literal

import numpy as np
import torch
from torch import nn
from tqdm import tqdm

from artemis_triage.training import reproducible
from artemis_triage.training.arrays import Array

N_LEVELS = 5
# Before any tensor maths: MKL's GEMM kernels chosen by ISA, not CPU vendor, so that AMD and Intel
# CPUs with AVX-512 train the same weights (model 1.2.0 was built on the Intel path; see there).
reproducible.use_isa_dispatch()
# A 50-unit network gains nothing from a second intra-op thread, and on a busy 2-core machine the
# thread pool's spin-waits made each step ~10x slower; one thread also leaves a core for others.
torch.set_num_threads(1)


@dataclass(frozen=True)
class MlpConfig:
    hidden: int = 50
    layers: int = 4
    lr: float = 0.01
    weight_decay: float = 1e-6
    steps: int = 5000
    batch_size: int = 128
    eval_every: int = 50
    select_on: Literal["accuracy", "nll"] = "accuracy"
    seed: int = 0
    patience: int | None = None  # stop after this many steps without a better validation score


PAPER = MlpConfig()
ARTEMIS = replace(PAPER, lr=0.002, batch_size=256, steps=3000, select_on="nll", patience=600)


def build(n_inputs: int, config: MlpConfig) -> nn.Sequential:
    layers: list[nn.Module] = []
    width = n_inputs
    for _ in range(config.layers):
        layers += [nn.Linear(width, config.hidden), nn.ReLU()]
        width = config.hidden
    layers.append(nn.Linear(width, N_LEVELS))  # logits; softmax lives in the loss / the export
    return nn.Sequential(*layers)


class Ensemble(nn.Module):
    """The mean logit of several identically built networks trained from different seeds."""

    def __init__(self, nets: list[nn.Sequential]):
        super().__init__()
        self.members = nn.ModuleList(nets)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return torch.stack([member(x) for member in self.members]).mean(dim=0)


class Calibrated(nn.Module):
    """softmax(logits / T + b): temperature and per-level bias fitted on validation data."""

    def __init__(self, net: nn.Module, temperature: float = 1.0, bias: Array | None = None):
        super().__init__()
        self.net = net
        self.register_buffer("temperature", torch.tensor([temperature], dtype=torch.float32))
        b = np.zeros(N_LEVELS) if bias is None else bias
        self.register_buffer("bias", torch.tensor(b, dtype=torch.float32))

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return torch.softmax(self.net(x) / self.temperature + self.bias, dim=1)


class Adamax:
    """torch.optim.Adamax (no maximize, no complex, not capturable) in a bare loop: the same tensor
    operations in the same order, so the same weights bit for bit (tested), without the optimiser
    framework's per-step bookkeeping (the shipped fit: 132 s instead of 137 s on one CPU thread)."""

    def __init__(self, params: list[nn.Parameter], lr: float, weight_decay: float):
        self.params, self.lr, self.weight_decay = params, lr, weight_decay
        self.beta1, self.beta2, self.eps = 0.9, 0.999, 1e-8  # torch's defaults, as the paper used
        self.steps = 0.0  # a float, as torch keeps it: the bias correction is the same double
        self.exp_avg = [torch.zeros_like(p, memory_format=torch.preserve_format) for p in params]
        self.exp_inf = [torch.zeros_like(p, memory_format=torch.preserve_format) for p in params]

    def zero_grad(self) -> None:
        for param in self.params:
            param.grad = None

    @torch.no_grad()
    def step(self) -> None:
        self.steps += 1.0
        step_size = self.lr / (1 - self.beta1**self.steps)
        for param, exp_avg, exp_inf in zip(self.params, self.exp_avg, self.exp_inf, strict=True):
            assert param.grad is not None
            grad = param.grad.add(param, alpha=self.weight_decay) if self.weight_decay else param.grad
            exp_avg.lerp_(grad, 1 - self.beta1)
            torch.maximum(exp_inf.mul_(self.beta2), grad.abs().add_(self.eps), out=exp_inf)
            param.addcdiv_(exp_avg, exp_inf, value=-step_size)


@dataclass
class Fitted:
    net: nn.Sequential
    best_step: int
    best_score: float


def _score(logits: torch.Tensor, y: torch.Tensor, weights: torch.Tensor, on: str) -> float:
    if on == "accuracy":
        hits = (logits.argmax(dim=1) == y).float()
        return float((hits * weights).sum() / weights.sum())
    nll = nn.functional.cross_entropy(logits, y, reduction="none")
    return -float((nll * weights).sum() / weights.sum())


def _batches(n: int, config: MlpConfig, sample_weight: Array | None) -> Array:
    # Drawn up front from one seeded generator: reproducible, and weighted sampling is how a
    # small data set (KTAS) gets a fixed share of every batch next to NHAMCS.
    rng = np.random.default_rng(config.seed)
    p = None if sample_weight is None else sample_weight / sample_weight.sum()
    return rng.choice(n, size=(config.steps, config.batch_size), p=p)


def train(
    x: Array,
    y: Array,
    x_val: Array,
    y_val: Array,
    config: MlpConfig,
    *,
    sample_weight: Array | None = None,
    class_weight: Array | None = None,
    val_weight: Array | None = None,
    soft_target: Array | None = None,
    soft_share: float = 0.0,
    desc: str = "mlp",
) -> Fitted:
    """Train for ``config.steps`` mini-batches; return the weights of the best validation score.

    With ``soft_target`` (a teacher's level probabilities for every training row), the loss is
    ``soft_share`` x the soft cross-entropy to the teacher (a plain batch mean) + the rest x the
    (class-weighted) hard-label cross-entropy: knowledge distillation. Checkpoints are still chosen
    on the validation score against the hard labels.
    """
    torch.manual_seed(config.seed)
    net = build(x.shape[1], config)
    optimiser = Adamax(list(net.parameters()), lr=config.lr, weight_decay=config.weight_decay)
    cw = None if class_weight is None else torch.tensor(class_weight, dtype=torch.float32)
    loss_fn = nn.CrossEntropyLoss(weight=cw)
    xt, yt = torch.from_numpy(x.astype(np.float32)), torch.from_numpy(y.astype(np.int64) - 1)
    pt = None if soft_target is None else torch.from_numpy(soft_target.astype(np.float32))
    xv, yv = torch.from_numpy(x_val.astype(np.float32)), torch.from_numpy(y_val.astype(np.int64) - 1)
    wv = torch.ones(len(yv)) if val_weight is None else torch.tensor(val_weight, dtype=torch.float32)
    best = Fitted(net, 0, -np.inf)
    best_state = copy.deepcopy(net.state_dict())
    batches = torch.from_numpy(_batches(len(xt), config, sample_weight))  # torch indices: 3x faster
    for step, idx in enumerate(tqdm(batches, desc=desc, leave=False, mininterval=1.0), 1):
        optimiser.zero_grad()
        z = net(xt[idx])
        if pt is None:
            loss = loss_fn(z, yt[idx])
        else:
            soft = -(pt[idx] * torch.log_softmax(z, dim=1)).sum(dim=1).mean()
            loss = soft if soft_share == 1.0 else soft_share * soft + (1 - soft_share) * loss_fn(z, yt[idx])
        loss.backward()
        optimiser.step()
        if step % config.eval_every == 0:
            with torch.no_grad():
                score = _score(net(xv), yv, wv, config.select_on)
            if score > best.best_score:
                best.best_score, best.best_step = score, step
                best_state = copy.deepcopy(net.state_dict())
            elif config.patience is not None and step - best.best_step >= config.patience:
                break  # the paper's config has no patience: it always runs its 5000 steps
    net.load_state_dict(best_state)
    net.eval()
    return best


def logits(net: nn.Module, x: Array) -> Array:
    with torch.no_grad():
        out: Array = net(torch.from_numpy(x.astype(np.float32))).numpy()
    return out


def proba(net: nn.Module, x: Array) -> Array:
    with torch.no_grad():
        out: Array = torch.softmax(net(torch.from_numpy(x.astype(np.float32))), dim=1).numpy()
    return out
