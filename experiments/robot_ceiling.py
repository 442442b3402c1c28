"""Issue 14: what a controller tuned to each held-out robot itself reaches, the ceiling that an
adaptive controller's targets have to be read against.

    JAX_PLATFORMS=cpu python experiments/robot_ceiling.py --out experiments/results/adaptive/ceiling
        [--robots f0_-10 f0_+10 teflon] [--seeds 0 1] [--episodes 1000] [--seed 1000]
        [--finetune teflon] [--finetune-seeds 0] [--tune-budget 300] [--tune-episodes 200] [--runs runs/ceiling] [--jobs 2]

For each held-out robot of ``experiments/adaptive.py`` (``ROBOTS``: every resonance x0.90 or
x1.10 on glass, the nominal build on Teflon), two controllers that are *told* the robot, on the
same test episodes as the adaptive benchmark (static scenario, ``--seed``):

* ``policy-seed<S>``: ``ppo-freq-duration``'s recipe (``favbot-rl train --config
  static_duration_fast --seed S``) trained on that robot alone (``--set`` its overrides), last
  checkpoint, not selected. ``policy-finetuned-seed<S>`` (``--finetune`` robots, default Teflon):
  the same, started from the nominal ``ppo-freq-duration``'s params (``train --init-from``); on
  Teflon a run from a random init does not learn to find the star in 300 updates. The runs go to ``--runs/<nominal model hash>/<robot>-seed<S>``; a
  finished run (its last checkpoint is the config's last update) is reused, an unfinished one
  resumed.
* ``tuned-table``: ``favbot-rl tune-table`` on that robot (``--tune-budget`` optuna trials of
  ``--tune-episodes`` validation episodes, seed 5000, the CNN's classes), each mode searched
  within 6 kHz of the nominal tuned table's frequencies x the robot's resonance scale. The table
  goes to ``tables/<robot>.yaml`` (with its trials); one already there is reused.

Each is evaluated with ``favbot-rl evaluate`` on ``--episodes`` episodes (``<robot>/<row>/
metrics.json``). A policy's run already carries the robot's overrides, so its evaluation adds
none (``--set robot.f0_scale`` would compound them). Writes ``results.json`` and ``results.md``:
success with its Wilson 95 % CI, failures, mission time over successes and time with failures
(failures counted at the 300 s limit), and the model each row ran on.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import yaml

from favbot_rl.actuation import load_table
from favbot_rl.io import atomic_write_json, atomic_write_text
from favbot_rl.physics.dynamics import model_version
from favbot_rl.physics.params import load_robot

sys.path.insert(0, str(Path(__file__).resolve().parent))
from adaptive import ROBOTS, robot_scale  # noqa: E402

HELD_OUT = ("f0_-10", "f0_+10", "teflon")
TRAIN_CONFIG = "static_duration_fast"
#: the nominal policy the fine-tuned runs start from (``train --init-from``)
FINETUNE_FROM = "ppo-freq-duration"


def _cli(argv: list[str], log: Path) -> None:
    """``favbot-rl ARGV`` in its own process (JAX CPU), output to ``log``; raises on failure."""
    log.parent.mkdir(parents=True, exist_ok=True)
    with open(log, "w") as fh:
        rc = subprocess.call([sys.executable, "-m", "favbot_rl.cli", *argv], stdout=fh, stderr=subprocess.STDOUT,
                             env={**os.environ, "JAX_PLATFORMS": "cpu"})
    if rc != 0:
        raise SystemExit(f"favbot-rl {' '.join(argv)} failed (rc {rc}); see {log}")


def _sets(robot: str) -> list[str]:
    return [a for s in ROBOTS[robot] for a in ("--set", s)]


def run_finished(run: Path) -> bool:
    """Whether ``run`` holds the last checkpoint of its config's updates."""
    latest, cfg = run / "checkpoints" / "latest.json", run / "config.yaml"
    if not latest.is_file() or not cfg.is_file():
        return False
    c = yaml.safe_load(cfg.read_text())
    updates = c["total_timesteps"] // (c["num_envs"] * c["num_steps"])
    return json.loads(latest.read_text())["name"] == f"ckpt_{updates:08d}"


def train(robot: str, seed: int, runs: Path, logs: Path, init_from: str | None = None) -> Path:
    """The run of ``robot`` and ``seed`` (from ``init_from``'s params: ``<robot>-finetuned-seed<S>``)."""
    name = f"{robot}-{'finetuned-' if init_from else ''}seed{seed}"
    run = runs / name
    if run_finished(run):
        return run
    if (run / "checkpoints" / "latest.json").is_file():
        argv = ["train", "--resume", str(run)]
    else:
        argv = ["train", "--config", TRAIN_CONFIG, "--seed", str(seed), "--out", str(run), *_sets(robot)]
        argv += ["--init-from", init_from] if init_from else []
    _cli(argv + ["--no-progress", "--no-tensorboard"], logs / f"train-{name}.log")
    return run


def tuned_table(robot: str, out: Path, budget: int, episodes: int, logs: Path) -> Path:
    path = out / "tables" / f"{robot}.yaml"
    if path.is_file():
        return path
    around = out / "tables" / f"{robot}-around.yaml"
    scale = robot_scale(ROBOTS[robot]) or 1.0
    around.parent.mkdir(parents=True, exist_ok=True)
    atomic_write_text(around, f"# The tuned table x {scale:g}: the centre of {robot}'s search "
                              "(experiments/robot_ceiling.py)\n"
                      + yaml.safe_dump(load_table("tuned").resonance_scaled(scale).to_dict(), sort_keys=False))
    _cli(["tune-table", "--out", str(path), "--budget", str(budget), "--seed", "0", "--episodes", str(episodes),
          "--controller", "table", "--freq-window", "6", "--around", str(around), "--task", "static",
          *_sets(robot)], logs / f"tune-{robot}.log")
    return path


def evaluate(robot: str, row: str, argv: list[str], out: Path, episodes: int, seed: int, logs: Path) -> dict:
    dest = out / robot / row
    if not (dest / "metrics.json").is_file():
        _cli(["evaluate", *argv, "--episodes", str(episodes), "--seed", str(seed), "--scenario", "static",
              "--out", str(dest)], logs / f"eval-{robot}-{row}.log")
    m = json.loads((dest / "metrics.json").read_text())
    sr = m["success_rate"]
    return {"robot": robot, "row": row, "model": m["model"], "episodes": m["episodes"],
            "success": sr["mean"], "success_ci95": sr["ci95"], "failures": m["episodes"] - sr["successes"],
            "mission_time_s": m["mission_time_s"]["mean"], "mission_time_ci95": m["mission_time_s"]["ci95"],
            "time_with_failures_s": m["time_with_failures_s"]["mean"],
            "time_with_failures_ci95": m["time_with_failures_s"]["ci95"]}


def markdown(rows: list[dict], meta: dict) -> str:
    def ci(v, lo_hi, d):
        return "n/a" if v is None else f"{v:.{d}f}" + ("" if lo_hi[0] is None else f" [{lo_hi[0]:.{d}f}, {lo_hi[1]:.{d}f}]")

    lines = [f"# Controllers told the robot: {meta['episodes']} episodes per row, seed {meta['seed']}", "",
             "`python experiments/robot_ceiling.py` (its docstring). Static scenario; success with a Wilson 95 % "
             "CI; mission time over successes; time with failures counts each failure at the 300 s limit.", "",
             "| robot | controller | success | failures | mission time (s) | time with failures (s) | model |",
             "|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['robot']} | {r['row']} | {ci(r['success'], r['success_ci95'], 3)} | {r['failures']} | "
                     f"{ci(r['mission_time_s'], r['mission_time_ci95'], 1)} | "
                     f"{ci(r['time_with_failures_s'], r['time_with_failures_ci95'], 1)} | `{r['model']}` |")
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", type=Path, required=True)
    ap.add_argument("--robots", nargs="+", default=list(HELD_OUT), choices=HELD_OUT)
    ap.add_argument("--seeds", nargs="+", type=int, default=[0, 1])
    ap.add_argument("--episodes", type=int, default=1000)
    ap.add_argument("--seed", type=int, default=1000, help="seed of the test episodes")
    ap.add_argument("--finetune", nargs="*", default=["teflon"], choices=HELD_OUT,
                    help=f"robots also trained from {FINETUNE_FROM}'s params (train --init-from)")
    ap.add_argument("--finetune-seeds", nargs="+", type=int, default=[0])
    ap.add_argument("--tune-budget", type=int, default=300)
    ap.add_argument("--tune-episodes", type=int, default=200)
    ap.add_argument("--runs", type=Path, default=Path("runs/ceiling"))
    ap.add_argument("--jobs", type=int, default=2)
    args = ap.parse_args(argv)
    if args.episodes < 1 or args.tune_budget < 1 or args.tune_episodes < 1 or args.jobs < 1:
        ap.error(f"--episodes, --tune-budget, --tune-episodes and --jobs must be >= 1 (got {args.episodes}, "
                 f"{args.tune_budget}, {args.tune_episodes}, {args.jobs})")
    nominal = model_version(load_robot("favbot"))
    runs = args.runs / nominal.rsplit("@", 1)[1]
    logs = runs / "logs"                # each command's output (not a result: runs/ is not committed)

    def policy_rows(robot: str, seed: int, init_from: str | None = None) -> dict:
        run = train(robot, seed, runs, logs, init_from)
        row = f"policy-{'finetuned-' if init_from else ''}seed{seed}"
        return evaluate(robot, row, ["--controller", "policy", "--policy", str(run)],
                        args.out, args.episodes, args.seed, logs)

    def table_row(robot: str) -> dict:
        table = tuned_table(robot, args.out, args.tune_budget, args.tune_episodes, logs)
        return evaluate(robot, "tuned-table", ["--controller", "table", "--actuation", str(table), *_sets(robot)],
                        args.out, args.episodes, args.seed, logs)

    with ThreadPoolExecutor(args.jobs) as pool:
        futures = [pool.submit(table_row, r) for r in args.robots]
        futures += [pool.submit(policy_rows, r, s) for r in args.robots for s in args.seeds]
        futures += [pool.submit(policy_rows, r, s, FINETUNE_FROM) for r in args.finetune for s in args.finetune_seeds]
        rows = [f.result() for f in futures]
    rows.sort(key=lambda r: (HELD_OUT.index(r["robot"]), r["row"]))
    meta = {"episodes": args.episodes, "seed": args.seed, "nominal_model": nominal, "train_config": TRAIN_CONFIG,
            "tune_budget": args.tune_budget, "tune_episodes": args.tune_episodes}
    atomic_write_json(args.out / "results.json", {"meta": meta, "rows": rows})
    atomic_write_text(args.out / "results.md", markdown(rows, meta))
    print(markdown(rows, meta))
    return 0


if __name__ == "__main__":
    sys.exit(main())
