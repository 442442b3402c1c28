"""``favbot-rl ablate``: run an ablation grid (``configs/ablations/*.yaml``), here or on Ray.

    favbot-rl ablate configs/ablations/actuation.yaml --out results/abl_act --jobs 4
    favbot-rl ablate configs/ablations/vision_latency.yaml --out DIR --dry-run
    favbot-rl ablate configs/ablations/robustness.yaml --out DIR --address auto   # a Ray cluster
    favbot-rl ablate configs/ablations/smoke_train.yaml --out DIR --address local # a private Ray
    favbot-rl ablate configs/ablations/actuation.yaml --out DIR --summarize-only

Expands grid x seeds, runs each cell (train then evaluate for ``controller: ppo``,
evaluation only otherwise), writes ``DIR/cells/<id>/config.json`` + ``metrics.json`` (or
``error.txt`` for a failed cell, without stopping the others), skips cells already done
(resume) and aggregates ``DIR/summary.json`` / ``summary.md`` / ``summary.png``. Locally:
in-process, or ``--jobs N`` ``spawn`` worker processes. ``--address``: one Ray task per
cell (``local`` starts a private Ray instance on this machine; ``auto``, ``HOST:PORT`` or
``ray://HOST:10001`` join a running cluster; see ``favbot_rl.analysis.ablate.ray_backend``). See
``favbot_rl.analysis.ablate`` for the grid format.
"""

from __future__ import annotations

from pathlib import Path


def register(sub) -> None:
    p = sub.add_parser("ablate", help="run an ablation grid (configs/ablations/*.yaml) x seeds")
    p.add_argument("grid", type=Path, help="grid YAML file")
    p.add_argument("--out", required=True, type=Path, help="output directory")
    p.add_argument("--jobs", type=int, default=None,
                   help="local: worker processes (spawn; default 1 = in-process); with "
                        "--address: most Ray tasks in flight (default: as many as fit)")
    p.add_argument("--address", default=None, metavar="ADDR",
                   help="run the cells as Ray tasks: local (start a private instance), auto, "
                        "HOST:PORT or ray://HOST:10001")
    p.add_argument("--cpus-per-cell", type=float, default=1.0,
                   help="Ray: CPUs reserved per cell (default 1)")
    p.add_argument("--gpus-per-cell", type=float, default=0.0,
                   help="Ray: GPUs reserved per cell (default 0)")
    p.add_argument("--dry-run", action="store_true", help="list the cells and stop")
    p.add_argument("--summarize-only", action="store_true",
                   help="rebuild summary.json / .md / .png from the finished cells in --out; "
                        "run nothing")
    p.set_defaults(func=run)


def run(args) -> int:
    from favbot_rl.analysis.ablate import expand, load_grid, run_grid, write_summary

    if args.jobs is not None and args.jobs < 1:
        raise ValueError(f"--jobs must be an integer >= 1, got {args.jobs}")
    if args.cpus_per_cell <= 0 or args.gpus_per_cell < 0:
        raise ValueError("--cpus-per-cell must be > 0 and --gpus-per-cell >= 0")
    if (args.address is None) and (args.cpus_per_cell != 1.0 or args.gpus_per_cell != 0.0):
        raise ValueError("--cpus-per-cell / --gpus-per-cell apply to Ray (--address) only")
    if args.dry_run and args.summarize_only:
        raise ValueError("give --dry-run or --summarize-only, not both")
    grid = load_grid(args.grid)          # refuses an invalid grid before anything runs
    cells = expand(grid)
    if args.dry_run:
        for c in cells:
            print(c.id)
        from favbot_rl.analysis.ablate.cells import training_run

        runs = {training_run(c) for c in cells} - {None}
        print(f"{len(cells)} cells ({len(cells) // len(grid.seeds)} grid points x "
              f"{len(grid.seeds)} seeds), {len(runs)} training runs; dry run, nothing written")
        return 0
    from favbot_rl.io import claim_out_dir
    claim_out_dir(args.out, "ablate", resume=args.summarize_only, mark=not args.summarize_only)
    if args.summarize_only:
        if not (args.out / "cells").is_dir():
            raise ValueError(f"--summarize-only: {args.out} has no cells/ (nothing was run there)")
        summary = write_summary(grid, args.out)
    else:
        summary = run_grid(grid, args.out, jobs=args.jobs, address=args.address,
                           cpus_per_cell=args.cpus_per_cell, gpus_per_cell=args.gpus_per_cell)
    failed = sum(len(r["failed"]) for r in summary["rows"])
    missing = sum(len(r["missing"]) for r in summary["rows"])
    print(f"-> {args.out}/summary.json, summary.md, summary.png ({failed} failed cells"
          + (f", {missing} not run" if missing else "") + ")")
    return 1 if failed else 0
