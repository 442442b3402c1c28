"""``favbot-rl sweep``: the paper's frequency characterisation, in simulation."""

from __future__ import annotations

import csv
import io
import time
from pathlib import Path


def register(sub) -> None:
    p = sub.add_parser("sweep", help="drive every frequency 1..100 kHz, track the marks, Eq. 1-9")
    p.add_argument("--out", required=True, type=Path, help="output directory")
    p.add_argument("--robot", default="favbot", help="robot config name or YAML path")
    p.add_argument("--trials", type=int, default=16, help="trials per frequency (default 16)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--no-plots", action="store_true", help="skip the PNG figures")
    p.add_argument("--noise-free", action="store_true",
                   help="instead: the nominal robot's noise-free response on a fine grid (response.json/csv)")
    p.add_argument("--step-khz", type=float, default=0.01, help="grid step of --noise-free, kHz (default 0.01)")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", dest="sets",
                   help="robot override (repeatable): robot.<field>, robot.f0_scale, robot.f0_shift; "
                        "e.g. robot.f0_scale=0.9, robot.substrate=teflon (the sweep's robot is written "
                        "to OUT/robot.yaml)")
    p.set_defaults(func=run)


def write_outputs(result: dict, out: Path, plots: bool = True) -> None:
    from favbot_rl.io import atomic_write_json, atomic_write_text
    records = result["records"]
    atomic_write_json(out / "sweep.json", {"model": result["model"], "trials": result["trials"],
                                           "seed": result["seed"], "records": records})
    atomic_write_text(out / "sweep.csv", _table(records))
    if plots:
        from favbot_rl.analysis.plots import sweep as sweep_plots
        sweep_plots.plot_sweep(records, out / "sweep.png")
        sweep_plots.plot_trajectories(result["marks"], out / "trajectories.png", fps=result["settings"].fps)


def _table(records: list[dict]) -> str:
    buf = io.StringIO()
    writer = csv.DictWriter(buf, fieldnames=list(records[0]), lineterminator="\n")
    writer.writeheader()
    writer.writerows(records)
    return buf.getvalue()


def run_noise_free(cfg, args) -> int:
    from favbot_rl.analysis.characterise import continuous_response
    from favbot_rl.io import atomic_write_json, atomic_write_text

    records = continuous_response(cfg, args.step_khz)
    atomic_write_json(args.out / "response.json", {"robot": cfg.name, "step_khz": args.step_khz,
                                                   "records": records})
    atomic_write_text(args.out / "response.csv", _table(records))
    if not args.no_plots:
        from favbot_rl.analysis.plots import sweep as sweep_plots
        sweep_plots.plot_response(records, args.out / "response.png")
    best_v = max(records, key=lambda r: r["v"])
    best_w = max(records, key=lambda r: abs(r["omega"]))
    print(f"noise-free response of {cfg.name!r} on a {args.step_khz:g} kHz grid -> {args.out}")
    print(f"  max v {best_v['v']:.2f} cm/s at {best_v['freq_khz']:g} kHz; max |omega| "
          f"{abs(best_w['omega']):.3f} rad/s at {best_w['freq_khz']:g} kHz")
    return 0


def sweep_robot(robot: str, sets):
    """The robot a sweep drives: ``robot`` with ``robot.*`` overrides (``envs.overrides``);
    any other root is refused, naming it (a sweep has no env, scenario or camera)."""
    from favbot_rl.envs.overrides import derived_robot, parse_sets, split_overrides
    from favbot_rl.config import ConfigError
    from favbot_rl.physics.params import load_robot

    parsed = parse_sets(sets)
    other = sorted(k for k in parsed if not k.startswith("robot."))
    if other:
        raise ConfigError(f"sweep --set takes robot.* keys only (robot.<field>, robot.f0_scale, "
                          f"robot.f0_shift); got {other}: a sweep has no env, scenario or camera")
    nested = split_overrides(parsed)
    return derived_robot(robot, nested["robot"]) if nested["robot"] else load_robot(robot)


def run(args) -> int:
    from favbot_rl.analysis.characterise import run_sweep

    if args.trials < 1:
        raise ValueError(f"--trials must be >= 1, got {args.trials}")
    cfg = sweep_robot(args.robot, args.sets)   # bad keys / values refused before the folder is claimed
    if args.noise_free and not 0.0 < args.step_khz <= 1.0:
        raise ValueError(f"--step-khz must be in (0, 1] kHz, got {args.step_khz!r}")
    from favbot_rl.io import claim_out_dir
    claim_out_dir(args.out, "sweep")
    if args.sets:
        from favbot_rl.config import save
        save(cfg, args.out / "robot.yaml")
    if args.noise_free:
        return run_noise_free(cfg, args)
    t0 = time.perf_counter()
    result = run_sweep(cfg, trials=args.trials, seed=args.seed)
    elapsed = time.perf_counter() - t0
    write_outputs(result, args.out, plots=not args.no_plots)
    rec = result["records"]
    best_v = max(rec, key=lambda r: r["v"])
    best_w = max(rec, key=lambda r: abs(r["omega"]))
    print(f"sweep of {cfg.name!r}: {args.trials} trials x 100 frequencies in {elapsed:.1f} s "
          f"(incl. compile) -> {args.out}")
    print(f"  max v {best_v['v']:.2f} cm/s at {best_v['freq_khz']} kHz; "
          f"max |omega| {abs(best_w['omega']):.3f} rad/s at {best_w['freq_khz']} kHz "
          f"({'CCW' if best_w['omega'] > 0 else 'CW'})")
    return 0
