"""The report's figures: confusion matrices, under/over-triage trade-off curves, reliability."""

from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")  # files only; CI has no display
import matplotlib.pyplot as plt
import numpy as np

from artemis_triage.training.arrays import Array
from artemis_triage.training.evaluation import LABELS, NURSE_KTAS, SHIPPED
from artemis_triage.training.experiments import KT, NH

TITLES = {NH: "NHAMCS 2020 (test year)", KT: "KTAS (out-of-fold, 5x2)"}
DPI = 72


def _confusion(ax: Any, matrix: Array, title: str) -> None:
    rows = matrix / np.maximum(matrix.sum(axis=1, keepdims=True), 1)
    ax.imshow(rows, cmap="Blues", vmin=0, vmax=1)
    for (i, j), v in np.ndenumerate(matrix):
        ax.text(
            j,
            i,
            f"{int(v)}",
            ha="center",
            va="center",
            fontsize=6,
            color="white" if rows[i, j] > 0.5 else "black",
        )
    ax.set_xticks(range(5), labels=range(1, 6), fontsize=6)
    ax.set_yticks(range(5), labels=range(1, 6), fontsize=6)
    ax.set_title(title, fontsize=7)


def confusion_grid(report: dict[str, Any], dataset: str, path: Path) -> None:
    results = report["results"][dataset]
    shipped = results[SHIPPED]
    entries = [
        (f"{LABELS[SHIPPED]}, argmax", np.array(shipped["argmax"]["confusion"])),
        (f"{LABELS[SHIPPED]}, decision layer", np.array(shipped["decision"]["confusion"])),
        *((LABELS.get(m, m), np.array(r["argmax"]["confusion"])) for m, r in results.items() if m != SHIPPED),
    ]
    if dataset == KT:
        entries.append(("KTAS nurses", np.array(report["nurses"]["all"]["confusion"])))
    cols = 4
    fig, axes = plt.subplots(-(-len(entries) // cols), cols, figsize=(10, 2.6 * -(-len(entries) // cols)))
    for ax in axes.flat[len(entries) :]:
        ax.axis("off")
    for ax, (title, matrix) in zip(axes.flat, entries, strict=False):
        _confusion(ax, matrix, title)
    counts = "; model counts summed over the 2 repeats, nurses once" if dataset == KT else ""
    fig.suptitle(f"{TITLES[dataset]}: rows = reference level, columns = predicted{counts}", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=DPI)
    plt.close(fig)


def tradeoff(report: dict[str, Any], path: Path) -> None:
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.5))
    for ax, dataset in zip(axes, (NH, KT), strict=True):
        for model, result in report["results"][dataset].items():
            curve = result["curve"]
            ax.plot(
                [c["under_triage"] for c in curve],
                [c["over_triage"] for c in curve],
                lw=2.2 if model == SHIPPED else 1,
                label=LABELS.get(model, model),
            )
        op = report["results"][dataset][SHIPPED]["decision"]
        ax.plot(op["under_triage"], op["over_triage"], "k*", ms=12, label="shipped operating point")
        if dataset == KT:
            ax.plot(NURSE_KTAS["under_triage"], NURSE_KTAS["over_triage"], "rs", ms=8, label="KTAS nurses")
        ax.set_xlabel("under-triage rate")
        ax.set_ylabel("over-triage rate")
        ax.set_title(f"{TITLES[dataset]}: alpha 0.02..0.50", fontsize=9)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=5.5, loc="upper right")
    fig.tight_layout()
    fig.savefig(path, dpi=DPI)
    plt.close(fig)


def reliability(report: dict[str, Any], path: Path) -> None:
    fig, axes = plt.subplots(1, 2, figsize=(10, 4.2))
    for ax, dataset in zip(axes, (NH, KT), strict=True):
        ax.plot([0, 1], [0, 1], "k:", lw=1)
        for model in (SHIPPED, "paper_mlp", "gradient_boosting", "random_forest"):
            result = report["results"][dataset][model]
            bins = result["reliability"]
            ece = result["argmax"]["ece"]
            ax.plot(
                bins["confidence"], bins["accuracy"], "o-", ms=3, label=f"{LABELS[model]} (ECE {ece:.3f})"
            )
        ax.set_xlabel("top-level confidence")
        ax.set_ylabel("accuracy")
        ax.set_title(TITLES[dataset], fontsize=9)
        ax.legend(fontsize=6)
        ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=DPI)
    plt.close(fig)


def write_all(report: dict[str, Any], where: Path) -> None:
    confusion_grid(report, NH, where / "confusion_nhamcs_2020.png")
    confusion_grid(report, KT, where / "confusion_ktas.png")
    tradeoff(report, where / "tradeoff.png")
    reliability(report, where / "reliability.png")
