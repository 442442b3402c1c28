"""Figures of the characterisation sweep: Fig. 6b (speeds vs frequency), Fig. 6a (marks)."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from favbot_rl.analysis.characterise import LABELS  # noqa: E402
from favbot_rl.io import atomic_write  # noqa: E402

#: frequencies drawn in the trajectory figure (a selection like the paper's Fig. 6a)
REPRESENTATIVE_KHZ = (2, 4, 5, 7, 8, 9, 11, 35, 57, 59)


def _save(fig, path: Path) -> None:
    atomic_write(path, lambda tmp: fig.savefig(tmp, dpi=110, format="png"))
    plt.close(fig)


def plot_sweep(records: list[dict], path: str | Path) -> None:
    """v, v_t, v_l and omega against frequency, labelled a-w like Fig. 6b."""
    f = np.array([r["freq_khz"] for r in records])
    fig, (ax_v, ax_w) = plt.subplots(2, 1, figsize=(10, 6.5), sharex=True)
    for key, style in (("v", "k-o"), ("v_t", "b-"), ("v_l", "g-")):
        ax_v.plot(f, [r[key] for r in records], style, ms=3, lw=1.2, label=key)
    ax_v.fill_between(f, [r["v"] - r["v_std"] for r in records], [r["v"] + r["v_std"] for r in records],
                      color="k", alpha=0.12, lw=0)
    w = np.array([r["omega"] for r in records])
    ws = np.array([r["omega_std"] for r in records])
    ax_w.plot(f, w, "r-o", ms=3, lw=1.2, label="omega (CCW +)")
    ax_w.fill_between(f, w - ws, w + ws, color="r", alpha=0.15, lw=0)
    ax_w.axhline(0, color="0.5", lw=0.6)
    for freq, lab in LABELS.items():
        r = records[freq - 1]
        ax_v.annotate(lab, (freq, r["v"]), textcoords="offset points", xytext=(0, 5), fontsize=7, ha="center")
        ax_w.annotate(lab, (freq, r["omega"]), textcoords="offset points", xytext=(0, 5), fontsize=7, ha="center")
    ax_v.set_ylabel("speed (cm/s)")
    ax_w.set_ylabel("angular speed (rad/s)")
    ax_w.set_xlabel("drive frequency (kHz)")
    ax_v.legend(loc="upper right")
    ax_w.legend(loc="upper right")
    ax_v.set_title("FAVbot frequency sweep (simulated, mean ± std over trials)")
    fig.tight_layout()
    _save(fig, Path(path))


def plot_trajectories(marks: np.ndarray, path: str | Path, fps: float = 30.0,
                      freqs=REPRESENTATIVE_KHZ, every: int = 200) -> None:
    """Rear-mark trajectories coloured by time, with the connecting line every ``every`` frames.

    ``marks``: (100, trials, T, 2, 2) from ``run_sweep``; trial 0 is drawn.
    """
    n = len(freqs)
    cols = 5
    rows = (n + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(3.0 * cols, 3.0 * rows))
    for ax, freq in zip(np.ravel(axes), freqs):
        m = marks[freq - 1, 0]
        t = np.arange(len(m)) / fps
        for side in (0, 1):
            sc = ax.scatter(m[:, side, 0], m[:, side, 1], c=t, s=2, cmap="viridis")
        for i in list(range(0, len(m), every)) + [len(m) - 1]:
            a, b = m[i, 0], m[i, 1]
            ax.plot([a[0], b[0]], [a[1], b[1]], "k-", lw=0.8)
            mid, d = 0.5 * (a + b), a - b
            head = np.array([d[1], -d[0]]) / (np.linalg.norm(d) + 1e-9)
            ax.arrow(mid[0], mid[1], head[0], head[1], width=0.05, color="r")
        ax.set_title(f"({LABELS.get(freq, '?')}) {freq} kHz", fontsize=9)
        ax.set_aspect("equal", adjustable="datalim")
        ax.tick_params(labelsize=7)
    for ax in np.ravel(axes)[n:]:
        ax.axis("off")
    fig.colorbar(sc, ax=axes, shrink=0.6, label="time (s)")
    fig.suptitle("Tracking-mark trajectories (cm), colour = time")
    _save(fig, Path(path))


def plot_response(records: list[dict], path: str | Path) -> None:
    """The noise-free response on a fine grid, the commanded frequencies marked, the paper's
    two maxima as dashed lines."""
    f = np.array([r["freq_khz"] for r in records])
    v = np.array([r["v"] for r in records])
    w = np.array([r["omega"] for r in records])
    on = np.isclose(f, np.round(f))
    fig, (ax_v, ax_w) = plt.subplots(2, 1, figsize=(10, 6), sharex=True)
    ax_v.plot(f, v, "k-", lw=0.8, label="v, continuous")
    ax_v.plot(f[on], v[on], "ko", ms=2.5, label="commanded (1 kHz steps)")
    ax_v.axhline(6.9, color="b", ls="--", lw=0.8, label="paper's maximum 6.9 cm/s")
    ax_w.plot(f, w, "r-", lw=0.8, label="omega, continuous (CCW +)")
    ax_w.plot(f[on], w[on], "ro", ms=2.5)
    for y in (0.19, -0.19):
        ax_w.axhline(y, color="b", ls="--", lw=0.8)
    ax_w.axhline(0, color="0.5", lw=0.6)
    ax_v.set_ylabel("v (cm/s)")
    ax_w.set_ylabel("omega (rad/s)")
    ax_w.set_xlabel("drive frequency (kHz)")
    ax_v.legend(fontsize=8, loc="upper right")
    ax_w.legend(fontsize=8, loc="upper right")
    ax_v.set_title("noise-free response between the commanded frequencies")
    fig.tight_layout()
    _save(fig, path)
