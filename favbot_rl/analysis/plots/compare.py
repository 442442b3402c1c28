"""Figure of ``favbot-rl compare``: success rate and mission time per controller and robot."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def plot(rows: list[dict], path: Path) -> None:
    robots = list(dict.fromkeys(r["robot"] for r in rows))
    labels = list(dict.fromkeys(r["label"] for r in rows))
    fig, axes = plt.subplots(1, 2, figsize=(11, 4))
    width = 0.8 / len(robots)
    for i, robot in enumerate(robots):
        sub = {r["label"]: r["metrics"] for r in rows if r["robot"] == robot}
        x = np.arange(len(labels)) + (i - (len(robots) - 1) / 2) * width
        for ax, key in zip(axes, ("success_rate", "mission_time_s")):
            mean = np.array([np.nan if sub.get(lb, {}).get(key, {}).get("mean") is None
                             else sub[lb][key]["mean"] for lb in labels], float)
            lo = np.array([sub[lb][key]["ci95"][0] if lb in sub and sub[lb][key]["ci95"][0] is not None
                           else np.nan for lb in labels], float)
            hi = np.array([sub[lb][key]["ci95"][1] if lb in sub and sub[lb][key]["ci95"][1] is not None
                           else np.nan for lb in labels], float)
            ax.bar(x, mean, width, label=robot,
                   yerr=np.clip(np.nan_to_num(np.stack([mean - lo, hi - mean])), 0, None), capsize=3)
    for ax, title in zip(axes, ("success rate (Wilson 95 % CI)", "mission time, s (successful, 95 % CI)")):
        ax.set_xticks(np.arange(len(labels)))
        ax.set_xticklabels(labels, rotation=20, ha="right", fontsize=8)
        ax.set_title(title)
        ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
