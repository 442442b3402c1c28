"""Figure of ``favbot-rl benchmark``: success and time with failures per controller, one group
of bars per test set (95 % CIs as error bars)."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def _bars(rows, key, test_sets, controllers):
    mean = np.full((len(controllers), len(test_sets)), np.nan)
    err = np.zeros((2,) + mean.shape)
    for r in rows:
        i, j = controllers.index(r["controller"]), test_sets.index(r["test_set"])
        s = r[key]
        if s["mean"] is None:
            continue
        mean[i, j] = s["mean"]
        lo, hi = s["ci95"]
        if lo is not None:
            err[0, i, j], err[1, i, j] = max(s["mean"] - lo, 0), max(hi - s["mean"], 0)
    return mean, err


def plot(rows: list[dict], path: Path, reference: str | None = None) -> None:
    test_sets = list(dict.fromkeys(r["test_set"] for r in rows))
    controllers = list(dict.fromkeys(r["controller"] for r in rows))
    fig, axes = plt.subplots(2, 1, figsize=(max(8, 1.2 * len(test_sets) + 3), 7.5), sharex=True)
    width = 0.85 / max(len(controllers), 1)
    x = np.arange(len(test_sets))
    for ax, (key, label) in zip(axes, (("success", "success rate"),
                                       ("time_with_failures_s", "time with failures (s)"))):
        mean, err = _bars(rows, key, test_sets, controllers)
        for i, c in enumerate(controllers):
            ax.bar(x + (i - (len(controllers) - 1) / 2) * width, mean[i], width, yerr=err[:, i], capsize=2,
                   label=c + (" (ref)" if c == reference else ""), edgecolor="k" if c == reference else None)
        ax.set_ylabel(label)
        ax.grid(axis="y", alpha=0.3)
    axes[0].set_ylim(0, 1.05)
    axes[1].set_xticks(x, test_sets, rotation=30, ha="right")
    axes[0].legend(fontsize=7, ncol=min(len(controllers), 5), loc="lower left", bbox_to_anchor=(0, 1.02))
    fig.tight_layout()
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
