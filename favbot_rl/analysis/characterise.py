"""The paper's characterisation pipeline: frequency sweep, tracking marks, Eq. 1-9.

For every commanded frequency 1..100 kHz and every trial (a freshly perturbed robot),
the robot is driven for ``duration_s`` while two rear tracking marks are recorded at
``fps`` (200 frames = 6.67 s in the paper), with a little tracking noise. The centre and
heading are recovered from the marks, and with a window ``delta_t``:
v = |(dx_c, dy_c)| / dt, v_t = v . (cos th, sin th), v_l = v . (cos(th + pi/2), sin(th + pi/2)),
omega = d theta / dt, each averaged over the frames, then over the trials.
"""

from __future__ import annotations

import dataclasses
import functools

import jax
import jax.numpy as jnp
import numpy as np

from favbot_rl.actuation import COMMANDED_KHZ
from favbot_rl.physics import dynamics, model
from favbot_rl.physics.params import RobotConfig, RobotParams

FREQS_KHZ = COMMANDED_KHZ

#: the paper's labels a-w: a-o = 1-15 kHz, p = 35 kHz, q-w = 56-62 kHz
LABELS = dict(zip(list(range(1, 16)) + [35] + list(range(56, 63)), "abcdefghijklmnopqrstuvw"))


@dataclasses.dataclass(frozen=True)
class SweepSettings:
    """How the sweep is recorded (the paper's camera setup by default)."""
    duration_s: float = 200 / 30     # 200 frames at 30 frames/s
    fps: float = 30.0
    window_s: float = 1.0            # delta_t of Eq. 1-3
    mark_offset_cm: tuple[float, float] = (-1.2, 0.5)  # rear marks at (x, +-y), body frame
    mark_noise_cm: float = 0.005     # tracking noise per mark per frame
    perturb_scale: float = 1.0       # per-trial setup perturbation (1 = the config's sigmas)
    build_scale: float = 0.0         # per-trial build (bristles, centre of mass): 0 = one robot, as the paper's sweep

    @property
    def n_frames(self) -> int:
        return int(round(self.duration_s * self.fps))

    @property
    def window_frames(self) -> int:
        return max(1, int(round(self.window_s * self.fps)))


def marks_from_poses(poses: jnp.ndarray, offset) -> jnp.ndarray:
    """World positions (T, 2, 2) of the left and right rear marks for poses (T, 3)."""
    ox, oy = offset
    c, s = jnp.cos(poses[:, 2]), jnp.sin(poses[:, 2])
    def at(bx, by):
        return jnp.stack([poses[:, 0] + c * bx - s * by, poses[:, 1] + s * bx + c * by], -1)
    return jnp.stack([at(ox, oy), at(ox, -oy)], axis=1)


def poses_from_marks(marks: jnp.ndarray, offset) -> jnp.ndarray:
    """Centre and heading (T, 3) recovered from the two rear marks (T, 2, 2)."""
    d = marks[:, 0] - marks[:, 1]                       # right -> left mark = body +y
    theta = jnp.unwrap(jnp.arctan2(d[:, 1], d[:, 0]) - jnp.pi / 2)
    mid = 0.5 * (marks[:, 0] + marks[:, 1])
    c, s = jnp.cos(theta), jnp.sin(theta)
    return jnp.stack([mid[:, 0] - c * offset[0], mid[:, 1] - s * offset[0], theta], -1)


def motion_metrics(poses: jnp.ndarray, fps: float, window: int) -> jnp.ndarray:
    """Eq. 1-9 averaged over frames: ``[v, v_t, v_l, omega]`` from poses (T, 3)."""
    dt = window / fps
    vel = (poses[window:, :2] - poses[:-window, :2]) / dt
    th = poses[:-window, 2]
    omega = (poses[window:, 2] - poses[:-window, 2]) / dt
    v = jnp.linalg.norm(vel, axis=-1)
    v_t = vel[:, 0] * jnp.cos(th) + vel[:, 1] * jnp.sin(th)
    v_l = vel[:, 0] * jnp.cos(th + jnp.pi / 2) + vel[:, 1] * jnp.sin(th + jnp.pi / 2)
    return jnp.stack([v.mean(), v_t.mean(), v_l.mean(), omega.mean()])


def make_trial_fn(settings: SweepSettings):
    """A pure function (key, freq_khz, params) -> (metrics (4,), marks (T+1, 2, 2))."""
    n, fps, offset = settings.n_frames, settings.fps, settings.mark_offset_cm

    def trial(key, freq_khz, p: RobotParams):
        k_pert, k_ns, k_act, k_mark = jax.random.split(key, 4)
        p = dynamics.perturb(k_pert, p, settings.perturb_scale, settings.build_scale)
        ns = dynamics.init_noise(k_ns, p)
        draws = dynamics.draw(k_act, n, dynamics.FRAME_KICK_SLOTS)
        pose0 = jnp.zeros(3, jnp.float32)
        # one actuation of n frames: the frames are the pieces of its drive
        _, _, poses, _ = dynamics.integrate(pose0, ns, freq_khz, 1.0 / fps, jnp.arange(n) == 0, p,
                                            model.derive(p), draws)
        poses = jnp.concatenate([pose0[None], poses], axis=0)
        marks = marks_from_poses(poses, offset)
        marks = marks + settings.mark_noise_cm * jax.random.normal(k_mark, marks.shape)
        return motion_metrics(poses_from_marks(marks, offset), fps, settings.window_frames), marks
    return trial


def sweep_fn(settings: SweepSettings, trials: int):
    """Pure (key, params) -> metrics (100, trials, 4), marks (100, trials, T+1, 2, 2)."""
    trial = make_trial_fn(settings)
    freqs = jnp.asarray(FREQS_KHZ, jnp.float32)

    def sweep(key, p: RobotParams):
        keys = jax.random.split(key, (len(FREQS_KHZ), trials))
        per_f = jax.vmap(jax.vmap(trial, in_axes=(0, None, None)), in_axes=(0, 0, None))
        return per_f(keys, freqs, p)
    return sweep


@functools.lru_cache(maxsize=8)
def make_sweep_fn(settings: SweepSettings, trials: int):
    """``sweep_fn`` jitted, one compile per (settings, trials): the robot is traced."""
    return jax.jit(sweep_fn(settings, trials))


def run_sweep(cfg: RobotConfig, trials: int = 16, seed: int = 0,
              settings: SweepSettings = SweepSettings()) -> dict:
    """Run the sweep; returns the records (paper format), the raw per-trial arrays and the
    model swept (``dynamics.model_version``)."""
    if trials < 1:
        raise ValueError(f"trials must be >= 1, got {trials}")
    metrics, marks = make_sweep_fn(settings, trials)(jax.random.PRNGKey(seed), cfg.params())
    metrics, marks = np.asarray(metrics, np.float64), np.asarray(marks)
    mean, std = metrics.mean(axis=1), metrics.std(axis=1, ddof=1) if trials > 1 else np.zeros_like(metrics[:, 0])
    records = [{"freq_khz": int(f), "v": float(mean[i, 0]), "v_t": float(mean[i, 1]),
                "v_l": float(mean[i, 2]), "omega": float(mean[i, 3]),
                "v_std": float(std[i, 0]), "omega_std": float(std[i, 3])}
               for i, f in enumerate(FREQS_KHZ)]
    return {"records": records, "metrics": metrics, "marks": marks, "settings": settings,
            "model": dynamics.model_version(cfg), "trials": trials, "seed": seed}


def continuous_response(cfg: RobotConfig, step_khz: float = 0.01) -> list[dict]:
    """The noise-free twist on a fine frequency grid over 1-100 kHz (the response between the
    commanded frequencies), one record per frequency."""
    if not 0.0 < step_khz <= 1.0:
        raise ValueError(f"step_khz must be in (0, 1] kHz, got {step_khz!r}")
    grid = np.round(np.arange(1.0, 100.0 + 1e-9, step_khz), 6)
    tw = np.asarray(_grid_twist(jnp.asarray(grid, jnp.float32), cfg.params()), np.float64)
    return [{"freq_khz": float(f), "v": float(np.hypot(t[0], t[1])), "v_t": float(t[0]), "v_l": float(t[1]),
             "omega": float(t[2])} for f, t in zip(grid, tw)]


_grid_twist = jax.jit(jax.vmap(model.twist, in_axes=(0, None)))
