"""``favbot-rl evaluate``: the paper's fixed-table controller in closed loop, N episodes batched."""

from __future__ import annotations

import time
from pathlib import Path


def register(sub) -> None:
    p = sub.add_parser("evaluate", help="run the table (CNN) or oracle controller for N episodes, "
                                        "write metrics.json")
    p.add_argument("--controller", default="table",
                   help="table (CNN + table, the paper's) | oracle (true class + table)")
    p.add_argument("--actuation", default="set1", help="set1 | set2 | a table YAML path")
    p.add_argument("--episodes", type=int, default=100)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--scenario", default="static",
                   help="static | moving | a ScenarioConfig YAML path (configs/scenario/)")
    p.add_argument("--out", required=True, type=Path, help="output directory")
    p.set_defaults(func=run)


def _fmt(stat: dict, digits: int = 1) -> str:
    if stat["mean"] is None:
        return "n/a"
    lo, hi = stat["ci95"]
    ci = "" if lo is None else f" [{lo:.{digits}f}, {hi:.{digits}f}]"
    return f"{stat['mean']:.{digits}f}{ci}"


def run(args) -> int:
    from favbot_rl.actuation import load_table
    from favbot_rl.controllers import make_controller
    from favbot_rl.evaluate import evaluate, load_scenario
    from favbot_rl.io import atomic_write_json

    if args.episodes < 1:
        raise ValueError(f"--episodes must be an integer >= 1, got {args.episodes}")
    if args.seed < 0:
        raise ValueError(f"--seed must be an integer >= 0, got {args.seed}")
    controller = make_controller(args.controller)   # ValueError lists the valid names
    table = load_table(args.actuation)               # ConfigError (a ValueError) lists set1, set2
    scenario = load_scenario(args.scenario)
    t0 = time.perf_counter()
    metrics = evaluate(controller, table, args.episodes, args.seed, scenario)
    metrics["wall_s_incl_compile"] = time.perf_counter() - t0
    metrics["actuation_name"] = str(args.actuation)
    metrics["scenario_name"] = str(args.scenario)
    path = atomic_write_json(args.out / "metrics.json", metrics)
    sr = metrics["success_rate"]
    print(f"evaluate {args.controller} / {args.actuation} / {args.scenario}: {args.episodes} episodes "
          f"in {metrics['wall_s_incl_compile']:.1f} s (incl. compile) -> {path}")
    print(f"  success {sr['mean']:.3f} [{sr['ci95'][0]:.3f}, {sr['ci95'][1]:.3f}]; mission time "
          f"{_fmt(metrics['mission_time_s'])} s; energy {_fmt(metrics['energy_j'])} J; cycles "
          f"{_fmt(metrics['cycles'])} (search {_fmt(metrics['search_cycles'])}); turn reversals "
          f"{_fmt(metrics['turn_reversals_per_episode'], 2)}; final distance "
          f"{_fmt(metrics['final_distance_cm'])} cm")
    return 0
