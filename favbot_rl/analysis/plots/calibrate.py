"""Figure of a calibration: measured sweep vs the fitted (and base) model, per frequency."""

from __future__ import annotations

from pathlib import Path

import jax
import numpy as np

from favbot_rl.analysis.calibrate import Sweep
from favbot_rl.io import atomic_write
from favbot_rl.physics import model
from favbot_rl.physics.params import RobotConfig

#: jitted ``model.twist_table`` (op-by-op it takes seconds)
twist_table = jax.jit(model.twist_table)

_PANELS = (("v_t", "v_t (cm/s, forward)"), ("v_l", "v_l (cm/s, left)"),
           ("omega", "omega (rad/s, CCW +)"))


def plot_fit(sweep: Sweep, fitted: RobotConfig, path: str | Path,
             base: RobotConfig | None = None, title: str = "") -> None:
    """v_t, v_l and omega vs frequency: measured points, the fitted model's noise-free
    twist at every kHz 1..100 (line), the base model dashed if given, and the residuals."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt


    f_all = np.arange(1, 101)
    fit_tw = np.asarray(twist_table(fitted.params()), np.float64)
    base_tw = None if base is None else np.asarray(twist_table(base.params()), np.float64)
    fig, axes = plt.subplots(3, 1, figsize=(10, 8), sharex=True)
    for k, (ax, (key, label)) in enumerate(zip(axes, _PANELS)):
        measured = getattr(sweep, key)
        if base_tw is not None:
            ax.plot(f_all, base_tw[:, k], "--", color="0.6", lw=1, label=f"base {base.name!r}")
        ax.plot(f_all, fit_tw[:, k], "b-", lw=1.2, label=f"fitted {fitted.name!r}")
        ax.plot(sweep.freq_khz, measured, "ko", ms=3, mfc="none", label="measured")
        resid = fit_tw[sweep.freq_khz - 1, k] - measured
        ax.vlines(sweep.freq_khz, measured, measured + resid, color="r", lw=0.8,
                  label="fit - measured")
        ax.axhline(0, color="0.8", lw=0.5)
        ax.set_ylabel(label)
        rms = float(np.sqrt(np.mean(resid ** 2)))
        ax.text(0.99, 0.95, f"rms error {rms:.3g}", transform=ax.transAxes, ha="right",
                va="top", fontsize=8)
    axes[0].legend(fontsize=7, loc="upper right", bbox_to_anchor=(1.0, 0.85))
    axes[-1].set_xlabel("drive frequency (kHz)")
    axes[0].set_title(title or f"calibration: {len(sweep.freq_khz)} measured frequencies")
    fig.tight_layout()
    atomic_write(path, lambda tmp: fig.savefig(tmp, dpi=110, format="png"))
    plt.close(fig)
