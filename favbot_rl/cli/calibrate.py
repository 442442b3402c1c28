"""``favbot-rl calibrate``: fit the robot model to a measured frequency sweep.

Reads ``freq_khz,v,v_t,v_l,omega`` rows (the units and signs of ``sweep.csv``; missing
frequencies allowed), fits the modes (``favbot_rl.analysis.calibrate.fit``: optax Adam through the
JAX model, vmapped random starts) starting from --robot, and writes the fitted robot YAML
(loadable wherever a robot config is: ``favbot-rl sweep --robot ROBOT.yaml``), a report
``<ROBOT>.report.json`` (fit error per frequency) and a plot ``<ROBOT>.fit.png`` next to it.
"""

from __future__ import annotations

import argparse
import math
import time
from pathlib import Path


def register(sub) -> None:
    p = sub.add_parser("calibrate", help="fit the model's parameters to a measured sweep CSV",
                       description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--data", required=True, type=Path, help="measured sweep CSV")
    p.add_argument("--out", required=True, type=Path, help="fitted robot config (.yaml)")
    p.add_argument("--robot", default="favbot", help="base robot config (name or YAML path): "
                   "the starting point, and everything not fitted")
    p.add_argument("--starts", type=int, default=16, help="random starts, vmapped (default 16)")
    p.add_argument("--steps", type=int, default=3000, help="Adam steps per start (default 3000)")
    p.add_argument("--lr", type=float, default=0.01, help="Adam learning rate (default 0.01)")
    p.add_argument("--n-perturb", type=int, default=16,
                   help="perturbed robots the predicted mean twist averages over (default 16)")
    p.add_argument("--sensitive-khz", default="",
                   help="comma-separated frequencies observed to be erratic (e.g. 9,10,11): "
                        "the fit puts exactly those above the bounce threshold")
    p.add_argument("--name", default=None, help="name of the fitted robot (default: the file stem)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--no-plot", action="store_true", help="skip the plot")
    p.set_defaults(func=run)


def output_paths(out: Path) -> tuple[Path, Path]:
    """The report and plot written next to the fitted YAML ``out``."""
    stem = out.with_suffix("")
    return stem.with_name(stem.name + ".report.json"), stem.with_name(stem.name + ".fit.png")


def _sensitive(text: str) -> tuple[int, ...]:
    out = []
    for item in filter(None, (s.strip() for s in text.split(","))):
        try:
            f = int(item)
        except ValueError:
            f = None
        if f is None or not 1 <= f <= 100:
            raise ValueError(f"--sensitive-khz: {item!r} is not an integer frequency in 1..100 "
                             f"(give e.g. 9,10,11)")
        out.append(f)
    return tuple(sorted(set(out)))


def _check(args) -> None:
    if args.out.suffix not in (".yaml", ".yml"):
        raise ValueError(f"--out {str(args.out)!r} must end in .yaml or .yml (robot configs "
                         f"are loaded by that suffix)")
    if not args.data.is_file():
        raise ValueError(f"--data {str(args.data)!r}: no such file")
    for name in ("starts", "steps", "n_perturb"):
        if getattr(args, name) < 1:
            raise ValueError(f"--{name.replace('_', '-')} must be >= 1, got {getattr(args, name)}")
    if not (math.isfinite(args.lr) and args.lr > 0):
        raise ValueError(f"--lr must be a finite number > 0, got {args.lr}")


def run(args) -> int:
    import numpy as np

    from favbot_rl import config as cfgio
    from favbot_rl.analysis import calibrate as C
    from favbot_rl.analysis.plots.calibrate import plot_fit, twist_table
    from favbot_rl.io import atomic_write_json
    from favbot_rl.physics import model
    from favbot_rl.physics.params import load_robot

    _check(args)
    sensitive = _sensitive(args.sensitive_khz)
    sweep = C.read_sweep_csv(args.data)
    base = load_robot(args.robot)
    from favbot_rl.io import check_out_file
    check_out_file(args.out)   # before the fit: a folder or an unwritable place is refused
    t0 = time.perf_counter()
    fitted, rep = C.fit(base, sweep, starts=args.starts, steps=args.steps, lr=args.lr,
                        seed=args.seed, n_perturb=args.n_perturb, sensitive_khz=sensitive)
    elapsed = time.perf_counter() - t0
    fitted = fitted.replace(name=args.name or args.out.stem)
    cfgio.save(fitted, args.out)
    load_robot(args.out)   # the written file must load as a robot config

    report_path, plot_path = output_paths(args.out)
    measured = np.stack([sweep.v_t, sweep.v_l, sweep.omega], -1)
    base_pred = np.asarray(twist_table(base.params()))[sweep.freq_khz - 1]
    base_err = base_pred - measured
    for row, m in zip(rep["per_frequency"], measured):   # add measured and fitted values
        row.update({"v_t": float(m[0]), "v_l": float(m[1]), "omega": float(m[2]),
                    "fit_v_t": float(m[0] + row["err_v_t"]), "fit_v_l": float(m[1] + row["err_v_l"]),
                    "fit_omega": float(m[2] + row["err_omega"])})
    f0_base = np.asarray(model.mode_frequencies_khz(base.params()))
    f0_fit = np.asarray(model.mode_frequencies_khz(fitted.params()))
    report = {
        "data": str(args.data), "base_robot": base.name, "fitted": str(args.out),
        "n_frequencies": int(len(sweep.freq_khz)),
        "missing_khz": sorted(set(range(1, 101)) - set(int(f) for f in sweep.freq_khz)),
        "settings": {"starts": args.starts, "steps": args.steps, "lr": args.lr,
                     "n_perturb": args.n_perturb, "seed": args.seed,
                     "sensitive_khz": list(sensitive)},
        "elapsed_s": elapsed,
        "rms_v": rep["rms_v"], "rms_omega": rep["rms_omega"],
        "base_rms_v": float(np.sqrt(np.mean(base_err[:, :2] ** 2))),
        "base_rms_omega": float(np.sqrt(np.mean(base_err[:, 2] ** 2))),
        "units": {"v": "cm/s (rms over v_t and v_l)", "omega": "rad/s", "err": "fitted - measured"},
        "best_start": rep["best_start"], "loss": rep["loss"], "losses": rep["losses"],
        "modes": [{"index": k, "bristle": m.bristle, "boundary": m.boundary, "order": m.order,
                   "f0_khz_base": float(f0_base[k]), "f0_khz_fit": float(f0_fit[k]),
                   "calib_base": b.calib, "calib_fit": m.calib, "q_base": b.q, "q_fit": m.q,
                   "gain_base": b.gain, "gain_fit": m.gain}
                  for k, (m, b) in enumerate(zip(fitted.modes, base.modes))],
        "per_frequency": rep["per_frequency"],
    }
    atomic_write_json(report_path, report)
    if not args.no_plot:
        plot_fit(sweep, fitted, plot_path, base=base,
                 title=f"{args.data.name}: fitted {fitted.name!r} (from {base.name!r})")
    print(f"calibrated {base.name!r} to {args.data} ({len(sweep.freq_khz)} frequencies): "
          f"{args.starts} starts x {args.steps} steps in {elapsed:.1f} s (incl. compile) -> {args.out}")
    print(f"  rms error v {rep['rms_v']:.4f} cm/s (base {report['base_rms_v']:.4f}), "
          f"omega {rep['rms_omega']:.4f} rad/s (base {report['base_rms_omega']:.4f}); "
          f"report {report_path}" + ("" if args.no_plot else f", plot {plot_path}"))
    if rep["rms_v"] > report["base_rms_v"] and rep["rms_omega"] > report["base_rms_omega"]:
        print("  warning: the fit is worse than the base config on both; raise --steps / --starts")
    return 0
