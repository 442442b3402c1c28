"""Figures of closed-loop episodes like the paper's (host-side matplotlib / imageio).

* ``plot_trajectories``: top-down paths with a heading mark per control cycle (Fig. 10);
* ``plot_actuation_signal``: drive frequency over time with the vision gaps (Fig. 9);
* ``plot_scouting``: the 58 / 59 kHz alternation, heading sweeping while x, y stay (Fig. 7);
* ``episode_gif``: an animated top-down view with the camera frame (``viewer.render_topdown``).

All take numpy records (``evaluate.Rollout`` fields) and write files atomically.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from favbot_rl.actuation import Mode
from favbot_rl.io import atomic_write

MODE_COLOURS = {Mode.STRAIGHT: "tab:green", Mode.LEFT: "tab:blue", Mode.RIGHT: "tab:red",
                Mode.SEARCH: "tab:orange"}


def _figure(*args, **kw):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt, plt.subplots(*args, **kw)


def _save(fig, path, dpi=110):
    import matplotlib.pyplot as plt

    suffix = Path(path).suffix.lstrip(".") or "png"
    atomic_write(path, lambda tmp: fig.savefig(tmp, dpi=dpi, format=suffix, bbox_inches="tight"))
    plt.close(fig)


def _star(ax, xy, label=None, colour="k", size=180):
    ax.scatter([xy[0]], [xy[1]], marker="*", s=size, c=colour, zorder=5, label=label)


def draw_episode(ax, ro, i: int, heading_len_cm: float = 2.5) -> None:
    """One episode on ``ax``: path, a heading mark at every cycle coloured by the mode
    driven from there, the star placements, start and end."""
    n = int(ro.cycles[i])
    pose = ro.pose[i, : n + 1]
    modes = ro.modes[i, :n]
    ax.plot(pose[:, 0], pose[:, 1], "-", c="0.55", lw=1, zorder=1)
    for t in range(n + 1):
        x, y, th = pose[t]
        c = MODE_COLOURS[Mode(int(modes[t]))] if t < n else "k"
        ax.plot([x, x + heading_len_cm * math.cos(th)], [y, y + heading_len_cm * math.sin(th)],
                "-", c=c, lw=1.6, zorder=3)
    ax.plot(*pose[0, :2], "o", c="k", ms=5, zorder=4)
    placements = np.unique(ro.target[i, : n + 1], axis=0)
    order = np.argsort([np.argmax((ro.target[i, : n + 1] == p).all(-1)) for p in placements])
    for k, p in enumerate(placements[order]):
        _star(ax, p[:2], colour="gold" if len(placements) > 1 else "k")
        if len(placements) > 1:
            ax.annotate(str(k + 1), p[:2], textcoords="offset points", xytext=(6, 6), fontsize=9)


def _mode_legend(ax, fig=None):
    """The motion-mode colours: inside ``ax``, or (``fig``) one row under the figure's panels,
    where it covers neither data nor axis labels."""
    from matplotlib.lines import Line2D

    handles = [Line2D([], [], c=c, lw=2, label=m.name) for m, c in MODE_COLOURS.items()]
    if fig is None:
        ax.legend(handles=handles, fontsize=8, loc="best")
        return
    fig.legend(handles=handles, fontsize=8, loc="upper center", ncol=len(handles), frameon=False,
               bbox_to_anchor=(0.5, 0.0), bbox_transform=fig.transFigure)


def plot_trajectories(ro, episodes, path, titles=None, suptitle: str = "") -> None:
    """Top-down trajectories of ``episodes`` (indices into ``ro``), one panel each (Fig. 10)."""
    episodes = list(episodes)
    plt, (fig, axes) = _figure(1, len(episodes), figsize=(4.2 * len(episodes), 4.2), squeeze=False)
    for k, (ax, i) in enumerate(zip(axes[0], episodes)):
        draw_episode(ax, ro, i)
        ax.set_aspect("equal")
        ax.set_xlabel("x (cm)")
        ax.set_ylabel("y (cm)")
        status = "reached" if ro.success[i] else "not reached"
        ax.set_title(titles[k] if titles else f"episode {i}: {int(ro.cycles[i])} cycles, "
                     f"{ro.time_s[i, ro.cycles[i]]:.0f} s, {status}", fontsize=9)
        ax.grid(alpha=0.3)
    fig.tight_layout()
    _mode_legend(axes[0][0], fig)
    if suptitle:
        fig.suptitle(suptitle)
    _save(fig, path)


def plot_actuation_signal(ro, i: int, path, title: str = "") -> None:
    """Drive frequency over time (blocks while the piezo runs; grey = vision gap, vibration
    off) above the distance to the star (Fig. 9)."""
    n = int(ro.cycles[i])
    plt, (fig, (ax, ax2)) = _figure(2, 1, figsize=(10, 4.6), sharex=True,
                                    gridspec_kw={"height_ratios": [2, 1]})
    for t in range(n):
        start, dur, end = ro.time_s[i, t], ro.duration_s[i, t], ro.time_s[i, t + 1]
        mode = Mode(int(ro.modes[i, t]))
        ax.add_patch(plt.Rectangle((start, 0), dur, ro.freq_khz[i, t], color=MODE_COLOURS[mode]))
        ax.axvspan(start + dur, end, color="0.88", lw=0)
    ax.set_ylim(0, max(65.0, float(ro.freq_khz[i, :n].max()) + 5))
    ax.set_ylabel("drive frequency (kHz)")
    _mode_legend(ax)
    ax.text(0.01, 0.93, "grey: vision pipeline (capture + CNN), vibration off",
            transform=ax.transAxes, fontsize=8)
    ax2.plot(ro.time_s[i, : n + 1], ro.distance_cm[i, : n + 1], "k.-", ms=3)
    ax2.set_ylabel("distance to star (cm)")
    ax2.set_xlabel("mission time (s)")
    ax2.set_xlim(0, ro.time_s[i, n])
    ax2.grid(alpha=0.3)
    ax.set_title(title or f"actuation signal, episode {i}")
    _save(fig, path)


def plot_scouting(time_s, pose, freq_khz, path, title: str = "") -> None:
    """The scouting alternation (Fig. 7): path in (x, y) with heading marks, and heading
    over time with the drive frequency of each segment."""
    time_s, pose, freq_khz = (np.asarray(a) for a in (time_s, pose, freq_khz))
    plt, (fig, (ax, ax2)) = _figure(1, 2, figsize=(10, 4.2), gridspec_kw={"width_ratios": [1, 1.6]})
    ax.plot(pose[:, 0], pose[:, 1], "-", c="0.5", lw=1)
    step = max(1, len(pose) // 60)
    for x, y, th in pose[::step]:
        ax.plot([x, x + 1.5 * math.cos(th)], [y, y + 1.5 * math.sin(th)], "g-", lw=1, alpha=0.7)
    ax.plot(*pose[0, :2], "ko", ms=4)
    ax.set_aspect("equal")
    pad = 2.5
    ax.set_xlim(pose[:, 0].min() - pad, pose[:, 0].max() + pad)
    ax.set_ylim(pose[:, 1].min() - pad, pose[:, 1].max() + pad)
    ax.set_xlabel("x (cm)")
    ax.set_ylabel("y (cm)")
    ax.set_title("position (heading marks in green)", fontsize=9)
    ax.grid(alpha=0.3)
    heading = np.degrees(np.unwrap(pose[:, 2]))
    ax2.plot(time_s, heading, "k-")
    for f in np.unique(freq_khz):
        on = freq_khz == f
        ax2.fill_between(time_s[1:], heading.min() - 5, heading.max() + 5, where=on[1:], alpha=0.15,
                         label=f"{int(f)} kHz", color="tab:orange" if f == freq_khz.min() else "tab:blue")
    ax2.set_xlabel("time (s)")
    ax2.set_ylabel("heading (deg)")
    ax2.legend(fontsize=8)
    ax2.grid(alpha=0.3)
    fig.suptitle(title or "58 / 59 kHz alternation: scouting")
    _save(fig, path)


def episode_gif(ro, i: int, path, fps: float = 4.0, size_px: int = 320, arena_half_cm: float | None = None,
                hfov_rad: float = math.radians(60), max_frames: int = 120) -> int:
    """Animated GIF of episode ``i`` (needs ``ro.frames``); one frame per control cycle shown
    for ``1 / fps`` s (4 fps: 250 ms), the last held 5 times as long. Returns the number of
    frames the GIF holds (consecutive identical images become one longer frame, as GIF
    writers merge them anyway, so the count is what a viewer shows)."""
    from PIL import Image

    from favbot_rl.envs import viewer

    if ro.frames is None:
        raise ValueError("episode_gif needs a rollout recorded with record_frames=True")
    n = int(ro.cycles[i])
    pose = ro.pose[i, : n + 1]
    if arena_half_cm is None:
        pts = np.concatenate([pose[:, :2], ro.target[i, : n + 1, :2]])
        centre = (pts.max(0) + pts.min(0)) / 2
        arena_half_cm = float(np.abs(pts - centre).max()) + 8.0
    else:
        centre = np.zeros(2)
    off = np.array([centre[0], centre[1], 0.0])
    idx = np.linspace(0, n, min(n + 1, max_frames)).round().astype(int)
    images = []
    for t in idx:
        img = viewer.render_topdown(pose[: t + 1, :2] - centre, pose[t] - off, ro.target[i, t] - off,
                                    ro.frames[i, t], arena_half_cm=arena_half_cm, size_px=size_px,
                                    inset_scale=3, hfov_rad=hfov_rad)
        images.append(img)
    if not fps > 0:
        raise ValueError(f"fps must be > 0, got {fps!r}")
    delay_ms = int(round(1000.0 / fps))
    frames, durations = [], []
    for img in images:           # merge repeats: a frame's delay grows instead
        if frames and np.array_equal(img, frames[-1]):
            durations[-1] += delay_ms
        else:
            frames.append(img)
            durations.append(delay_ms)
    durations[-1] += 4 * delay_ms   # hold the last frame

    def write(tmp):
        pil = [Image.fromarray(np.asarray(f, np.uint8)) for f in frames]
        pil[0].save(tmp, format="GIF", save_all=True, append_images=pil[1:], duration=durations,
                    loop=0, optimize=False, disposal=1)
    atomic_write(path, write)
    return len(frames)
