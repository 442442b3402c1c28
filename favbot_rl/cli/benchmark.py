"""``favbot-rl benchmark``: every controller on every test set, the same episodes for all, one
leaderboard (``favbot_rl.analysis.benchmark``; protocol in ``docs/benchmark.md``).

    favbot-rl benchmark --out results/benchmark                 # configs/benchmark/default.yaml
    favbot-rl benchmark --out DIR --episodes 200 --seed 1000 --jobs 2

Writes ``DIR/leaderboard.json`` (``{"rows": [...]}``, the format for outside tools),
``leaderboard.md`` (one table per test set, the tuned table as the reference row),
``leaderboard.png``, ``details.json`` (every policy seed on every test set, energy, cycles)
and ``meta.json`` (the resolved config, wall times).
"""

from __future__ import annotations

import time
from pathlib import Path


def register(sub) -> None:
    p = sub.add_parser("benchmark", help="every controller on every test set (same episodes): "
                                         "leaderboard.json / .md / .png")
    p.add_argument("--out", required=True, type=Path, help="output directory")
    p.add_argument("--config", default="default", help="configs/benchmark/<name>.yaml or a YAML path")
    p.add_argument("--episodes", type=int, default=None, help="episodes per row and test set (default: the config's)")
    p.add_argument("--seed", type=int, default=None, help="evaluation seed (default: the config's, 1000)")
    p.add_argument("--jobs", type=int, default=1, help="worker processes (default 1: in-process)")
    p.add_argument("--test-set", action="append", default=None, dest="test_sets", metavar="NAME",
                   help="only these test sets (repeatable)")
    p.add_argument("--controller", action="append", default=None, dest="controllers", metavar="NAME",
                   help="only these rows (repeatable; controller or learned kind names)")
    p.set_defaults(func=run)


def run(args) -> int:
    import dataclasses

    from favbot_rl.analysis.benchmark import expand, load_benchmark, run_benchmark

    cfg = load_benchmark(args.config)
    over = {}
    if args.episodes is not None:
        if args.episodes < 1:
            raise ValueError(f"--episodes must be >= 1, got {args.episodes}")
        over["episodes"] = args.episodes
    if args.seed is not None:
        if args.seed < 0:
            raise ValueError(f"--seed must be >= 0, got {args.seed}")
        over["seed"] = args.seed
    if args.jobs < 1:
        raise ValueError(f"--jobs must be >= 1, got {args.jobs}")
    test_sets, fixed, learned = expand(cfg)
    if args.test_sets:
        known = [t.name for t in test_sets]
        bad = [t for t in args.test_sets if t not in known]
        if bad:
            raise ValueError(f"unknown test set {bad[0]!r}; test sets: {known}")
        over.update(test_sets=tuple(t for t in test_sets if t.name in args.test_sets), ensemble=False)
    if args.controllers:
        known = [c.name for c in fixed] + [k.name for k in learned]
        bad = [c for c in args.controllers if c not in known]
        if bad:
            raise ValueError(f"unknown controller {bad[0]!r}; rows: {known}")
        over.update(controllers=tuple(c for c in fixed if c.name in args.controllers),
                    learned=tuple(k for k in learned if k.name in args.controllers), shipped_policies=False)
    cfg = dataclasses.replace(cfg, **over)
    from favbot_rl.io import claim_out_dir
    claim_out_dir(args.out, "benchmark")   # before any work: a file, read-only or another run is refused
    t0 = time.perf_counter()
    command = (f"favbot-rl benchmark --out {args.out} --config {args.config} --episodes {cfg.episodes} "
               f"--seed {cfg.seed}" + "".join(f" --test-set {t}" for t in args.test_sets or [])
               + "".join(f" --controller {c}" for c in args.controllers or []))
    res = run_benchmark(cfg, args.out, jobs=args.jobs, progress=lambda s: print(s, flush=True), command=command)
    print(f"benchmark: {len(res['rows'])} rows in {time.perf_counter() - t0:.0f} s -> {args.out}/leaderboard.json, "
          f"leaderboard.md, leaderboard.png")
    return 0
