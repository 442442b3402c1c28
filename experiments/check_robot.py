"""The paper's features on a robot's seeded sweeps, on seeds a fit did not check.

    JAX_PLATFORMS=cpu python experiments/check_robot.py --robot ROBOT [--robot ROBOT ...]
        [--first-seed 10] [--seeds 20] [--trials 16] [--out JSON]

``fit_nominal_robot.py`` checks a fitted robot on sweep seeds 0-9 (16 trials each) and a
stage is kept on that check, so seeds 0-9 no longer say how often a fresh sweep of the robot
shows every feature. This runs the same check (``fit_nominal_robot.check``) on other seeds:
for each robot, how many of them hold every feature, and which features fail where.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from fit_nominal_robot import CHECK_TRIALS, check  # noqa: E402

from favbot_rl.io import atomic_write_json  # noqa: E402
from favbot_rl.physics.dynamics import model_version  # noqa: E402
from favbot_rl.physics.params import load_robot  # noqa: E402


#: the rows whose sweep turns the fragile features read (5 kHz the straightest; 9 / 11 kHz signs,
#: Set 2 over 2x Set 1; 12 kHz the nearest-straight rival of 5 kHz; 57 kHz, Set 2's CW turn)
ROWS = (5, 9, 11, 12, 57)


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--robot", action="append", required=True, help="a robot name or YAML (repeatable)")
    ap.add_argument("--first-seed", type=int, default=10, help="the first sweep seed (the fit checks 0-9)")
    ap.add_argument("--seeds", type=int, default=20, help="how many consecutive sweep seeds")
    ap.add_argument("--trials", type=int, default=CHECK_TRIALS)
    ap.add_argument("--out", default=None, help="write the result as JSON here")
    args = ap.parse_args(argv)
    if args.seeds < 1 or args.trials < 1 or args.first_seed < 0:
        ap.error(f"--seeds and --trials take >= 1 and --first-seed >= 0, got --seeds {args.seeds} "
                 f"--trials {args.trials} --first-seed {args.first_seed}")
    robots = [load_robot(r) for r in args.robot]    # every robot loads before anything runs
    seeds = range(args.first_seed, args.first_seed + args.seeds)
    out = {"seeds": list(seeds), "trials": args.trials, "robots": []}
    for name, cfg in zip(args.robot, robots):
        t0 = time.perf_counter()
        c = check(cfg, seeds=seeds, trials=args.trials, rows=ROWS)
        failed = {r["seed"]: r["failed"] for r in c["per_seed"] if r["failed"]}
        # the rows the fragile features read: a sweep's mean turn, its spread over the seeds
        # (the sampling error of a sweep's mean), and the trial-to-trial spread within a sweep
        omega = np.array([[r["rows"][f]["omega"] for f in ROWS] for r in c["per_seed"]])
        spread = np.array([[r["rows"][f]["omega_std"] for f in ROWS] for r in c["per_seed"]])
        sd = omega.std(axis=0, ddof=1) if len(seeds) > 1 else [None] * len(ROWS)
        rows = {f: {"omega_mean": float(omega[:, i].mean()), "omega_sd_over_seeds": None if sd[i] is None else float(sd[i]),
                    "trial_spread": float(spread[:, i].mean())} for i, f in enumerate(ROWS)}
        row = {"robot": name, "model": model_version(cfg), "hold": len(seeds) - len(failed),
               "of": len(seeds), "failed": failed, "rows": rows, "seconds": round(time.perf_counter() - t0, 1)}
        out["robots"].append(row)
        print(f"{name} ({row['model']}): every feature on {row['hold']} of {row['of']} seeds; failed: {failed}",
              flush=True)
        for f, r in rows.items():
            sd = "n/a" if r["omega_sd_over_seeds"] is None else f"{r['omega_sd_over_seeds']:.4f}"
            print(f"  {f:3d} kHz: mean turn {r['omega_mean']:+.4f} rad/s, sd over seeds {sd}, "
                  f"trial spread {r['trial_spread']:.4f}")
    if args.out:
        atomic_write_json(args.out, out)
    return out


if __name__ == "__main__":
    main()
