"""Figure of an ablation grid's summary: success rate and mission time per grid point."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
from typing import Mapping  # noqa: E402

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from favbot_rl.analysis.ablate.grid import CASE_LABEL, flat_value  # noqa: E402
from favbot_rl.io import atomic_write  # noqa: E402


def plot(summary: dict, path: str | Path) -> None:
    """Success rate and mission time per grid point, 95 % CI error bars (across seeds)."""
    rows = summary["rows"]
    keys = list(summary["axes"])
    names = [_tick(r["point"]) for r in rows]
    x = np.arange(len(rows))
    fig, axes = plt.subplots(1, 2, figsize=(max(8.0, 0.9 * len(rows) + 4), 4.2))
    for ax, key, title in zip(axes, ("success_rate", "mission_time_s"),
                              ("success rate", "mission time (s), successful episodes")):
        stats = [r[key] for r in rows]
        mean = np.array([np.nan if s["mean"] is None else s["mean"] for s in stats], float)
        lo = np.array([np.nan if s["ci95"][0] is None else s["ci95"][0] for s in stats], float)
        hi = np.array([np.nan if s["ci95"][1] is None else s["ci95"][1] for s in stats], float)
        ax.bar(x, np.nan_to_num(mean), 0.7, color="tab:blue")
        ci = ~np.isnan(lo) & ~np.isnan(hi)          # no CI with fewer than 2 seeds done
        if ci.any():
            err = np.clip(np.stack([mean - lo, hi - mean])[:, ci], 0, None)
            ax.errorbar(x[ci], mean[ci], yerr=err, fmt="none", ecolor="black", capsize=3)
        for xi, m in zip(x, mean):
            if np.isnan(m):
                ax.text(xi, 0, "n/a", ha="center", va="bottom", fontsize=8)
        ax.set_xticks(x)
        ax.set_xticklabels(names, rotation=30 if len(rows) > 6 else 0,
                           ha="right" if len(rows) > 6 else "center", fontsize=7)
        ax.set_title(f"{title}\n(mean over seeds, 95 % CI)", fontsize=9)
        if key == "success_rate":
            ax.set_ylim(0, 1.05)
    fig.suptitle(f"ablation {summary['name']}: {' x '.join(keys)}; seeds {summary['seeds']}",
                 fontsize=10)
    fig.tight_layout()
    atomic_write(path, lambda tmp: fig.savefig(tmp, dpi=110, format="png"))
    plt.close(fig)


def _tick(point: Mapping) -> str:
    """A grid point as a short multi-line tick label (one ``key=value`` a line)."""
    items = []
    for k, v in point.items():
        if isinstance(v, Mapping) and CASE_LABEL in v:
            items.append(str(v[CASE_LABEL]))
            continue
        fv = flat_value(k, v)
        items += [f"{kk.split('.')[-1]}={_short(vv)}" for kk, vv in fv.items()] if fv else \
            [f"{k.split('.')[-1]}=default"]
    return "\n".join(items)


def _short(v) -> str:
    s = f"{v:g}" if isinstance(v, float) else str(v)
    return Path(s).stem if s.endswith((".yaml", ".yml")) else s
