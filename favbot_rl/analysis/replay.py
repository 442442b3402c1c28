"""Replay a firmware command log in the simulator: trajectory, summary, top-down plot.

The log (one integer per line, ``favbot_rl.bridge.firmware``) is run through the protocol
emulator, which validates it and names the offending line. Its characterisation
commands 1..100 become ``firmware.Firmware.actuation_schedule(hold_s)`` steps; the robot
(one per-episode perturbation of the config, ``perturb_scale`` x its sigmas) drives each
one for ``hold_s`` seconds, back to back (registrations neither start nor stop vibration),
integrated frame by frame at ``fps`` by ``dynamics.substep`` in one jitted ``lax.scan``.
Everything random is drawn from ``seed``: the same log, config and seed give the same
trajectory.

A log that registers a table (103-106, 203-206 n) and switches to autonomous mode (101)
configures the table controller: ``table_from_log`` returns that ``ActuationTable``. The
autonomous loop itself needs the camera and the CNN, so it is not replayed here; the
summary reports the registered table and whether 101 was reached.

Usage::

    >>> from favbot_rl.physics.params import load_robot
    >>> log = "5\\n9\\n"
    >>> rep = replay(log, load_robot("favbot"), hold_s=0.5, seed=0)
    >>> rep.poses.shape, rep.freq_khz.tolist()[:2]
    ((31, 3), [0, 5])
"""

from __future__ import annotations

import csv
import io
import math
import numbers
from pathlib import Path
from typing import NamedTuple

import jax
import jax.numpy as jnp
import numpy as np

from favbot_rl.actuation import ActuationTable
from favbot_rl.bridge.firmware import DEFAULT_HOLD_S, Actuation, Firmware, FirmwareState
from favbot_rl.physics import dynamics, model
from favbot_rl.physics.params import RobotConfig, RobotParams

DEFAULT_FPS = 30.0          #: trajectory sample rate (the paper's camera), frames/s
MAX_FRAMES = 2_000_000      #: refuse replays longer than this many frames (memory)
CSV_COLUMNS = ("t", "x", "y", "theta", "freq_khz")


class Replay(NamedTuple):
    """A replayed log. T frames after the start pose, A actuations."""
    t: np.ndarray            # (T+1,) s, frame times (0 = start)
    poses: np.ndarray        # (T+1, 3) world x, y (cm), heading theta (rad, unwrapped, CCW +)
    freq_khz: np.ndarray     # (T+1,) int, drive over the frame ending at t (0 for the start row)
    segment: np.ndarray      # (T+1,) int, actuation index of that frame (-1 for the start row)
    twists: np.ndarray       # (T, 3) body twist [v_t, v_l, omega] of every frame
    schedule: list[Actuation]
    state: FirmwareState     # the emulator after the whole log
    hold_s: float
    fps: float
    seed: int


def _load_log(commands: str | Path) -> Firmware:
    """A ``Firmware`` fed the whole log; errors name the line.

    ``commands``: a path (``Path``, or a ``str`` without a newline), or the log text.
    """
    if isinstance(commands, str) and "\n" not in commands:
        commands = Path(commands)
    if isinstance(commands, Path) and not commands.is_file():
        raise ValueError(f"command log {str(commands)!r} does not exist or is not a file")
    fw = Firmware()
    fw.feed_log(commands)
    return fw


def table_from_log(commands: str | Path) -> ActuationTable:
    """The actuation table a command log (path or text) registers; 101 is not required.

    ``FirmwareError`` (a ``ValueError``) names the bad line, or the unset registrations.
    """
    return _load_log(commands).table()


def _frames(schedule: list[Actuation], fps: float) -> tuple[np.ndarray, ...]:
    """Per frame: drive frequency (float32), time step, actuation index, end time; each
    hold is split evenly into frames of at most 1 / fps."""
    counts = [max(1, math.ceil(a.duration_s * fps - 1e-9)) for a in schedule]
    total = sum(counts)
    if total > MAX_FRAMES:
        raise ValueError(f"replay of {len(schedule)} actuations at {fps:g} frames/s needs "
                         f"{total} frames; the limit is {MAX_FRAMES} (shorten --hold or --fps)")
    freq = np.repeat([a.freq_khz for a in schedule], counts).astype(np.float32)
    dt = np.repeat([a.duration_s / n for a, n in zip(schedule, counts)], counts)
    seg = np.repeat(np.arange(len(schedule)), counts)
    starts = np.concatenate([[0.0], np.cumsum([a.duration_s for a in schedule])])
    k = np.arange(total) - np.repeat(np.cumsum([0] + counts[:-1]), counts)  # frame within hold
    return freq, dt, seg, starts[seg] + (k + 1) * dt


@jax.jit
def _rollout(key: jax.Array, p: RobotParams, perturb_scale, freq, dt, start):
    """Pure: one perturbed robot driven frame by frame. Returns poses (T, 3)."""
    k_pert, k_ns, k_act = jax.random.split(key, 3)
    p = dynamics.perturb(k_pert, p, perturb_scale)
    ns = dynamics.init_noise(k_ns, p)
    draws = dynamics.draw(k_act, freq.shape[0], dynamics.FRAME_KICK_SLOTS)
    _, _, poses, path = dynamics.integrate(jnp.zeros(3, jnp.float32), ns, freq, dt, start, p,
                                           model.derive(p), draws)
    return poses, path.twist.reshape(freq.shape[0], -1, 3)[:, 0]


def check_log(commands: str | Path, hold_s: float = DEFAULT_HOLD_S, fps: float = DEFAULT_FPS) -> int:
    """Validate a command log for ``replay`` without simulating (cheap: parse, firmware,
    frame count); returns the number of actuations, ``ValueError`` naming the problem."""
    fw = _load_log(commands)
    schedule = fw.actuation_schedule(float(hold_s))
    if not schedule:
        raise ValueError("the command log has no actuation (no command 1..100) to replay; "
                         + ("it is empty" if not fw.state.events else "only registrations"))
    _frames(schedule, float(fps))
    return len(schedule)


def replay(commands: str | Path, cfg: RobotConfig, hold_s: float = DEFAULT_HOLD_S,
           seed: int = 0, fps: float = DEFAULT_FPS, perturb_scale: float = 1.0) -> Replay:
    """Run the characterisation actuations of a command log in simulation.

    ``commands``: a path (``Path``, or a ``str`` without a newline), or the log text.
    """
    for name, value in (("hold_s", hold_s), ("fps", fps)):
        if isinstance(value, bool) or not isinstance(value, numbers.Real) \
                or not math.isfinite(value) or value <= 0:
            raise ValueError(f"{name} {value!r} must be a finite number > 0")
    if isinstance(perturb_scale, bool) or not isinstance(perturb_scale, numbers.Real) \
            or not math.isfinite(perturb_scale) or perturb_scale < 0:
        raise ValueError(f"perturb_scale {perturb_scale!r} must be a finite number >= 0")
    if isinstance(seed, bool) or not isinstance(seed, numbers.Integral) or seed < 0:
        raise ValueError(f"seed {seed!r} must be a non-negative integer")
    fw = _load_log(commands)
    schedule = fw.actuation_schedule(float(hold_s))
    if not schedule:
        raise ValueError("the command log has no actuation (no command 1..100) to replay; "
                         + ("it is empty" if not fw.state.events else "only registrations"))
    freq, dt, seg, t_end = _frames(schedule, float(fps))
    start = np.concatenate([[True], seg[1:] != seg[:-1]])    # frames that begin an actuation
    poses, tws = _rollout(jax.random.PRNGKey(int(seed)), cfg.params(), jnp.float32(perturb_scale),
                          jnp.asarray(freq), jnp.asarray(dt, jnp.float32), jnp.asarray(start))
    poses = np.concatenate([np.zeros((1, 3)), np.asarray(poses, np.float64)])
    t = np.concatenate([[0.0], t_end])
    return Replay(t=t, poses=poses, freq_khz=np.concatenate([[0], freq.astype(np.int64)]),
                  segment=np.concatenate([[-1], seg]), twists=np.asarray(tws, np.float64),
                  schedule=schedule, state=fw.state, hold_s=float(hold_s), fps=float(fps),
                  seed=int(seed))


def trajectory_csv(rep: Replay) -> str:
    """``t,x,y,theta,freq_khz`` rows (s, cm, cm, rad, kHz), the start pose first."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(CSV_COLUMNS)
    for t, (x, y, th), f in zip(rep.t, rep.poses, rep.freq_khz):
        w.writerow([f"{t:.6f}", f"{x:.6f}", f"{y:.6f}", f"{th:.6f}", int(f)])
    return buf.getvalue()


def summary(rep: Replay, cfg: RobotConfig, commands_name: str = "<text>") -> dict:
    """JSON-ready summary: totals, one entry per actuation, the registered table."""
    st = rep.state
    segments = []
    for i, a in enumerate(rep.schedule):
        rows = np.flatnonzero(rep.segment == i)
        start, end = rep.poses[rows[0] - 1], rep.poses[rows[-1]]
        mean_tw = rep.twists[rows - 1].mean(axis=0)
        segments.append({"index": i, "freq_khz": int(a.freq_khz),
                         "t_start_s": float(rep.t[rows[0] - 1]), "duration_s": float(a.duration_s),
                         "start_pose": [float(v) for v in start], "end_pose": [float(v) for v in end],
                         "distance_cm": float(np.hypot(*(end[:2] - start[:2]))),
                         "dtheta_rad": float(end[2] - start[2]),
                         "mean_twist": {"v_t": float(mean_tw[0]), "v_l": float(mean_tw[1]),
                                        "omega": float(mean_tw[2])}})
    steps = np.hypot(*np.diff(rep.poses[:, :2], axis=0).T)
    try:
        table = Firmware(st).table().to_dict()
    except ValueError:
        table = None
    final = rep.poses[-1]
    return {
        "commands": commands_name, "robot": cfg.name, "seed": rep.seed, "hold_s": rep.hold_s,
        "fps": rep.fps, "units": {"t": "s", "x": "cm", "y": "cm", "theta": "rad (CCW +)",
                                   "freq_khz": "kHz", "twist": "cm/s, cm/s, rad/s"},
        "n_actuations": len(rep.schedule), "n_frames": int(len(rep.t) - 1),
        "duration_s": float(rep.t[-1]),
        "final_pose": {"x": float(final[0]), "y": float(final[1]), "theta": float(final[2])},
        "net_displacement_cm": float(np.hypot(final[0], final[1])),
        "path_length_cm": float(steps.sum()),
        "autonomous": bool(st.autonomous),
        "table": table,
        "unset_registrations": st.unset(),
        "note": ("the log switches to autonomous mode (101): the table controller is configured "
                 "with 'table'; the autonomous loop (camera + CNN) is not replayed")
        if st.autonomous else None,
        "segments": segments,
    }
