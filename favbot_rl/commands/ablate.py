"""``favbot-rl ablate``: run an ablation grid (``configs/ablations/*.yaml``) locally.

    favbot-rl ablate configs/ablations/actuation.yaml --out results/abl_act --jobs 4
    favbot-rl ablate configs/ablations/vision_latency.yaml --out DIR --dry-run

Expands grid x seeds, evaluates each cell (fixed controllers: evaluation only), writes
``DIR/cells/<id>/config.json`` + ``metrics.json`` (or ``error.txt`` for a failed cell),
skips cells already done (resume) and aggregates ``DIR/summary.json`` / ``summary.md``.
See ``favbot_rl.ablate`` for the grid format. Not here yet: training-based ablations and
multi-machine (Ray) execution.
"""

from __future__ import annotations

from pathlib import Path


def register(sub) -> None:
    p = sub.add_parser("ablate", help="run an ablation grid (configs/ablations/*.yaml) x seeds")
    p.add_argument("grid", type=Path, help="grid YAML file")
    p.add_argument("--out", required=True, type=Path, help="output directory")
    p.add_argument("--jobs", type=int, default=1, help="worker processes (spawn); default 1")
    p.add_argument("--dry-run", action="store_true", help="list the cells and stop")
    p.set_defaults(func=run)


def run(args) -> int:
    from favbot_rl.ablate import expand, load_grid, run_grid

    if args.jobs < 1:
        raise ValueError(f"--jobs must be an integer >= 1, got {args.jobs}")
    grid = load_grid(args.grid)          # refuses an invalid grid before anything runs
    cells = expand(grid)
    if args.dry_run:
        for c in cells:
            print(c.id)
        print(f"{len(cells)} cells ({len(cells) // len(grid.seeds)} grid points x "
              f"{len(grid.seeds)} seeds); dry run, nothing written")
        return 0
    summary = run_grid(grid, args.out, jobs=args.jobs)
    failed = sum(len(r["failed"]) for r in summary["rows"])
    print(f"-> {args.out}/summary.json, summary.md ({failed} failed cells)")
    return 1 if failed else 0
