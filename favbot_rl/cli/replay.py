"""``favbot-rl replay``: run a firmware command log in the simulator, write the trajectory."""

from __future__ import annotations

import math
import time
from pathlib import Path


def register(sub) -> None:
    p = sub.add_parser("replay", help="run a command log (one integer per line) in the simulator",
                       description=__doc__ + " Characterisation commands 1-100 drive the robot "
                       "for --hold seconds each; a log that registers a table and sends 101 "
                       "is reported (its table configures the table controller).")
    p.add_argument("--commands", required=True, type=Path, help="command log, one integer per line")
    p.add_argument("--out", required=True, type=Path, help="output directory")
    p.add_argument("--robot", default="favbot", help="robot config name or YAML path")
    p.add_argument("--hold", type=float, default=None,
                   help="seconds each frequency command is driven (default 1; the protocol "
                        "carries no time)")
    p.add_argument("--fps", type=float, default=None, help="trajectory frames per second (default 30)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--no-plot", action="store_true", help="skip trajectory.png")
    p.set_defaults(func=run)


def run(args) -> int:
    from favbot_rl.analysis import replay as R
    from favbot_rl.analysis.plots.replay import plot as plot_replay
    from favbot_rl.bridge.firmware import DEFAULT_HOLD_S
    from favbot_rl.io import atomic_write_json, atomic_write_text
    from favbot_rl.physics.params import load_robot

    if not args.commands.is_file():
        raise ValueError(f"--commands {str(args.commands)!r}: no such file")
    cfg = load_robot(args.robot)
    hold = DEFAULT_HOLD_S if args.hold is None else args.hold
    fps = R.DEFAULT_FPS if args.fps is None else args.fps
    for name, value in (("--hold", hold), ("--fps", fps)):
        if not (math.isfinite(value) and value > 0):
            raise ValueError(f"{name} {value!r} must be a finite number > 0")
    if args.seed < 0:
        raise ValueError(f"--seed {args.seed} must be >= 0")
    R.check_log(args.commands, hold, fps)   # the log's errors (naming the line) before any folder
    from favbot_rl.io import claim_out_dir
    claim_out_dir(args.out, "replay")
    t0 = time.perf_counter()
    rep = R.replay(args.commands, cfg, hold_s=hold, seed=args.seed, fps=fps)
    elapsed = time.perf_counter() - t0
    out = args.out
    atomic_write_text(out / "trajectory.csv", R.trajectory_csv(rep))
    info = R.summary(rep, cfg, str(args.commands))
    atomic_write_json(out / "trajectory.json", info)
    if not args.no_plot:
        plot_replay(rep, out / "trajectory.png", title=f"{args.commands.name} on {cfg.name!r}, seed {args.seed}")
    fp = info["final_pose"]
    print(f"replay of {args.commands} on {cfg.name!r}: {info['n_actuations']} actuations x "
          f"{hold:g} s = {info['duration_s']:g} s in {elapsed:.1f} s (incl. compile) -> {out}")
    print(f"  final pose x {fp['x']:.2f} cm, y {fp['y']:.2f} cm, theta {fp['theta']:.3f} rad; "
          f"path {info['path_length_cm']:.2f} cm")
    if info["table"] is not None:
        t = info["table"]
        print("  registered table: " + ", ".join(
            f"{m} {t[m]['freq_khz']} kHz / {t[m]['duration_s']:g} s" for m in t)
            + ("; autonomous mode (101) entered: the autonomous loop is not replayed"
               if info["autonomous"] else "; no 101 (stays in characterisation mode)"))
    return 0
