"""``favbot-rl tune-table``: the paper's controller with its four (frequency, duration) pairs
searched on validation episodes (``favbot_rl.analysis.tune_table``: optuna TPE, seeded, Set 1 and
Set 2 as the first trials, objective the mean time with failures counted at the time limit).
Writes the table YAML (usable as ``--actuation TABLE.yaml`` / a benchmark table) and, beside
it, ``TABLE.trials.json`` (every trial's table and score).

    favbot-rl tune-table --out favbot_rl/configs/actuation/tuned.yaml --budget 300 --seed 0
    favbot-rl tune-table --out tuned_f0-5.yaml --set robot.f0_scale=0.95   # tuned on another robot
"""

from __future__ import annotations

import time
from pathlib import Path


def register(sub) -> None:
    DEFAULT_VAL_SEED = 5000   # favbot_rl.analysis.tune_table.DEFAULT_VAL_SEED (no JAX import here)
    p = sub.add_parser("tune-table", help="search the table's four (frequency, duration) pairs on "
                                          "validation episodes (optuna TPE), write the table")
    p.add_argument("--out", required=True, type=Path, help="the table YAML to write")
    p.add_argument("--robot", default=None, help="robot config name or YAML path (default: the task's)")
    p.add_argument("--budget", type=int, default=300, help="optuna trials (default 300)")
    p.add_argument("--seed", type=int, default=0, help="sampler seed (same seed -> same table)")
    p.add_argument("--episodes", type=int, default=200, help="validation episodes per task and trial")
    p.add_argument("--val-seed", type=int, default=DEFAULT_VAL_SEED,
                   help=f"seed of the validation episodes (default {DEFAULT_VAL_SEED}; the benchmark's "
                        "test episodes use another)")
    p.add_argument("--task", action="append", default=None,
                   help="benchmark task(s) to tune on (configs/benchmark/tasks/; repeatable; default static)")
    p.add_argument("--controller", choices=("table", "oracle"), default="table",
                   help="classes from the CNN (table, default) or the truth (oracle)")
    p.add_argument("--freq-window", type=int, default=6,
                   help="search each mode's frequency within this many kHz of --around's (default 6; "
                        "100: the full 1..100 kHz range)")
    p.add_argument("--around", default="set1", help="the table whose frequencies centre the search (default set1)")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", dest="sets",
                   help="override of every task (envs.overrides), e.g. robot.f0_scale=0.95")
    p.set_defaults(func=run)


def run(args) -> int:
    from favbot_rl.analysis.make_table import save_table
    from favbot_rl.analysis.tune_table import tune_table
    from favbot_rl.io import atomic_write_json

    for name in ("episodes", "seed", "val_seed"):
        v = getattr(args, name)
        if v < (1 if name == "episodes" else 0):
            raise ValueError(f"--{name.replace('_', '-')} must be >= {1 if name == 'episodes' else 0}, got {v}")
    sets = ([f"env.robot={args.robot}"] if args.robot else []) + list(args.sets)
    tasks = args.task or ["static"]
    from favbot_rl.io import check_out_file
    check_out_file(args.out)                       # before the trials: a folder or unwritable place
    check_out_file(args.out.with_suffix(".trials.json"))
    t0 = time.perf_counter()

    def progress(i, value, table):
        if i % 10 == 0 or i < 2:
            print(f"  trial {i}: {value:.1f} s ({time.perf_counter() - t0:.0f} s)", flush=True)
    res = tune_table(args.budget, args.seed, args.episodes, args.val_seed, tasks, sets, args.controller,
                     progress=progress, freq_window=args.freq_window, around=args.around)
    cmd = (f"favbot-rl tune-table --out {args.out} --budget {args.budget} --seed {args.seed} --episodes "
           f"{args.episodes} --val-seed {args.val_seed} --controller {args.controller} --freq-window "
           f"{args.freq_window} --around {args.around}"
           + "".join(f" --task {t}" for t in tasks) + (f" --robot {args.robot}" if args.robot else "")
           + "".join(f" --set {s}" for s in args.sets))
    best = res["trials"][res["best_trial"]]
    successes = ", ".join(f"{t['success']:.3f}" for t in best["tasks"])
    save_table(res["table"], args.out,
               f"Tuned actuation table (favbot_rl.analysis.tune_table): optuna TPE over the four\n"
               f"(frequency within {args.freq_window} kHz of {args.around}'s, duration) pairs, {args.budget} trials,\n"
               f"objective the mean time with failures counted at the time limit on {args.episodes} validation episodes (seed {args.val_seed}) of "
               f"{', '.join(tasks)}.\nBest: trial {res['best_trial']}, {res['value']:.2f} s "
               f"(success {successes}).\n"
               f"Model: {', '.join(dict.fromkeys(res['models']))}.\n"
               f"Generated, do not edit: {cmd}")
    trials_path = args.out.with_suffix(".trials.json")
    atomic_write_json(trials_path, {k: v for k, v in res.items() if k != "table"} |
                      {"table": res["table"].to_dict(), "command": cmd})
    print("tune-table: " + ", ".join(f"{m.upper()} {v['freq_khz']} kHz / {v['duration_s']:g} s"
                                     for m, v in res["table"].to_dict().items())
          + f"; {res['value']:.1f} s with failures (trial {res['best_trial']} of {args.budget}, "
            f"{time.perf_counter() - t0:.0f} s) -> {args.out}, {trials_path}")
    return 0
