"""Figure of a replayed command log: top-down path coloured by frequency, frequency and
heading against time."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.collections import LineCollection  # noqa: E402
from matplotlib.colors import BoundaryNorm, ListedColormap, LogNorm  # noqa: E402

from favbot_rl.analysis.replay import Replay  # noqa: E402
from favbot_rl.io import atomic_write  # noqa: E402


def plot(rep: Replay, path: str | Path, title: str = "") -> None:
    """Top-down path coloured by drive frequency (one colour per frequency when there are
    at most 10 distinct ones, else a log colour scale), and frequency/heading vs time."""
    xy, th, freq = rep.poses[:, :2], rep.poses[:, 2], rep.freq_khz[1:].astype(float)
    distinct = np.unique(freq)
    categorical = len(distinct) <= 10
    if categorical:   # the k-th distinct frequency gets colour k of tab10
        cmap = ListedColormap(plt.get_cmap("tab10").colors[:len(distinct)])
        norm = BoundaryNorm(np.arange(len(distinct) + 1) - 0.5, len(distinct))
        values = np.searchsorted(distinct, freq).astype(float)
    else:
        cmap, norm, values = plt.get_cmap("viridis"), LogNorm(1, 100), freq
    fig, (ax, ax_t) = plt.subplots(1, 2, figsize=(11, 5), gridspec_kw={"width_ratios": [1.2, 1]})
    lines = LineCollection(np.stack([xy[:-1], xy[1:]], axis=1), cmap=cmap, norm=norm, lw=2)
    lines.set_array(values)
    ax.add_collection(lines)
    ends = [np.flatnonzero(rep.segment == i)[-1] for i in range(len(rep.schedule))]
    ax.plot(*xy[ends].T, "k.", ms=4, label="end of an actuation")
    span = max(np.ptp(xy[:, 0]), np.ptp(xy[:, 1]), 0.5)
    for k in [0] + ends:   # heading arrows at the start and at the end of every actuation
        ax.annotate("", xy[k] + 0.06 * span * np.array([np.cos(th[k]), np.sin(th[k])]), xy[k],
                    arrowprops=dict(arrowstyle="->", color="0.3", lw=0.8))
    ax.plot(*xy[0], "go", ms=7, label="start")
    ax.plot(*xy[-1], "rs", ms=7, label="end")
    ax.set_aspect("equal", adjustable="datalim")
    ax.margins(0.08)
    ax.autoscale_view()
    ax.set_xlabel("x (cm)")
    ax.set_ylabel("y (cm)")
    ax.legend(fontsize=7, loc="best")
    bar = fig.colorbar(lines, ax=ax, label="drive frequency (kHz)")
    if categorical:
        bar.set_ticks(np.arange(len(distinct)), labels=[str(int(f)) for f in distinct])
    ax.set_title(title or f"replay: {len(rep.schedule)} actuations, {rep.t[-1]:g} s")
    ax_t.step(rep.t[1:], freq, "b-", where="pre", lw=1)   # value over the frame ending at t
    ax_t.set_xlabel("t (s)")
    ax_t.set_ylabel("drive frequency (kHz)", color="b")
    ax_h = ax_t.twinx()
    ax_h.plot(rep.t, np.degrees(th), "r-", lw=1)
    ax_h.set_ylabel("heading (deg, CCW +)", color="r")
    fig.tight_layout()
    atomic_write(path, lambda tmp: fig.savefig(tmp, dpi=110, format="png"))
    plt.close(fig)
