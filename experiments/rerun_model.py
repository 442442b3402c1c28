"""Every result that depends on the model, the command that makes it, and whether it names
today's model: what to rerun when the robot is refitted or the dynamics revised.

    JAX_PLATFORMS=cpu python experiments/rerun_model.py                 # status of every step
    JAX_PLATFORMS=cpu python experiments/rerun_model.py --run [--jobs 2] [--only NAME ...]
    JAX_PLATFORMS=cpu python experiments/rerun_model.py --dry-run       # what --run would start

A step is a command and the files it writes; each file names the model it was produced on
(``dynamics.model_version``: a results file's ``model`` field, a table's ``Model:`` line, an
ablation cell's ``metrics.json``, a training run's ``metrics.json``). A step is ``current``
when all of them name the model they would be produced on today, ``stale`` when one names
another, ``missing`` when one is absent. ``--run`` starts the steps that are not current, in
order, each once every step it needs is current (policies before the benchmark, the tuned
table before what compares against it), at most ``--jobs`` at a time (each command may use
both cores itself: ``--jobs 1`` is the safe default on two), logging to ``runs/rerun/NAME.log``.
A step whose files still do not name today's model after its command ran is a failure, and
what needs it does not start. The shipped policies train into ``runs/ship/<model hash>/``, so
a refit never reuses a run of another model (``ship_policies`` refuses one anyway).

The times (``minutes``) are rough wall times of each command on the 2-core development
machine, one at a time, from its earlier runs: a plan, not a measurement.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import re
import subprocess
import sys
import time
from pathlib import Path
from typing import Callable

ROOT = Path(__file__).resolve().parent.parent
PY = sys.executable
CLI = [PY, "-m", "favbot_rl.cli"]
POLICY_SEEDS = (0, 1, 2)
POLICY_KINDS = ("ppo-freq", "ppo-freq-duration", "ppo-gru-duration", "ppo-wide-duration", "ppo-sb3")
ABLATIONS = ("robustness", "observation", "action_space", "actuation", "vision_latency")
ADAPTIVE_RUNS = (("ppo-adaptive", "adaptive_duration", (0, 1, 2)),
                 ("ppo-randomised-duration", "randomised_duration", (0, 1)))


def nominal_model() -> str:
    """Today's model of the nominal robot, ``favbot``."""
    from favbot_rl.physics.dynamics import model_version
    from favbot_rl.physics.params import load_robot

    return model_version(load_robot("favbot"))


def model_hash() -> str:
    return nominal_model().rsplit("@", 1)[1]


# ---------------------------------------------------------------- PROBES: what a file names

def _dig(data, keys: tuple):
    for k in keys:
        if isinstance(data, dict):
            data = data.get(k)
        elif isinstance(data, list) and isinstance(k, int) and -len(data) <= k < len(data):
            data = data[k]
        else:
            return None
    return data


@dataclasses.dataclass(frozen=True)
class Json:
    """``path``'s value at ``keys`` must be the nominal model (or ``expect()``)."""
    path: str
    keys: tuple
    expect: Callable[[], str] | None = None

    def state(self) -> str:
        p = ROOT / self.path
        if not p.exists():
            return "missing"
        named = _dig(json.loads(p.read_text()), self.keys)
        return "current" if named == (self.expect or nominal_model)() else "stale"

    def __str__(self) -> str:
        return f"{self.path} [{'.'.join(map(str, self.keys))}]"


@dataclasses.dataclass(frozen=True)
class Text:
    """``path`` holds a line ``Model: <nominal model>.`` (a generated table's header)."""
    path: str

    def state(self) -> str:
        p = ROOT / self.path
        if not p.exists():
            return "missing"
        m = re.search(r"^# Model: (\S+)\.$", p.read_text(), re.M)
        return "current" if m and m.group(1) == nominal_model() else "stale"

    def __str__(self) -> str:
        return f"{self.path} [Model:]"


@dataclasses.dataclass(frozen=True)
class Grid:
    """Every cell of an ablation grid done on today's model (``ablate.cells.cell_state``)."""
    config: str
    out: str

    def state(self) -> str:
        from favbot_rl.analysis.ablate import expand, load_grid
        from favbot_rl.analysis.ablate.cells import cell_state

        states = {cell_state(c, ROOT / self.out) for c in expand(load_grid(ROOT / self.config))}
        if not (ROOT / self.out / "summary.json").exists():
            states.add("todo")
        return "current" if states == {"done"} else "missing" if "todo" in states else "stale"

    def __str__(self) -> str:
        return f"{self.out}/cells/*/metrics.json"


@dataclasses.dataclass(frozen=True)
class Run:
    """A finished ``favbot-rl train`` run on today's model of its own training env."""
    path: str

    def state(self) -> str:
        from favbot_rl.agents.config import PPOConfig
        from favbot_rl.config import load
        from favbot_rl.envs.config import load_env_config
        from favbot_rl.envs.core import robot_configs
        from favbot_rl.physics.dynamics import model_version

        run = ROOT / self.path
        if not (run / "metrics.json").exists():
            return "missing"
        data = json.loads((run / "metrics.json").read_text())
        today = model_version(*robot_configs(load_env_config(run / "env_config.yaml")))
        if data.get("model") != today:
            return "stale"
        total = load(PPOConfig, run / "config.yaml", "train").num_updates
        return "current" if data["rows"] and data["rows"][-1]["update"] == total else "missing"

    def __str__(self) -> str:
        return f"{self.path}/metrics.json"


# ---------------------------------------------------------------- STEPS

@dataclasses.dataclass(frozen=True)
class Step:
    name: str
    commands: tuple          # argv lists, run in order
    probes: tuple            # Json | Text | Grid | Run
    needs: tuple = ()        # step names (or prefixes ending in ':') that must be current first
    minutes: float = 0.0

    def state(self) -> str:
        states = [p.state() for p in self.probes]
        return "missing" if "missing" in states else "stale" if "stale" in states else "current"


def _policy_name(kind: str, seed: int) -> str:
    return kind if seed == 0 else f"{kind}-seed{seed}"


def steps() -> list[Step]:
    """Every step, in the order ``--run`` starts them."""
    h = model_hash()
    ship_runs = f"runs/ship/{h}"
    adaptive_runs = f"runs/adaptive/{h}"
    policy_minutes = {"ppo-freq": 5, "ppo-freq-duration": 7, "ppo-gru-duration": 8,
                      "ppo-wide-duration": 22, "ppo-sb3": 25}
    out = [
        Step("sweep", ([*CLI, "sweep", "--out", "experiments/results/sweep", "--no-plots"],),
             (Json("experiments/results/sweep/sweep.json", ("model",)),), minutes=1),
        Step("sweep-table", ([*CLI, "make-table", "--sweep", "experiments/results/sweep/sweep.json", "--out",
                              "favbot_rl/configs/actuation/sweep.yaml", "--straight-min-radius", "30",
                              "--turn-speed-fraction", "0.25", "--search-max-radius", "5",
                              "--search-direction", "cw", "--durations", "set1"],),
             (Text("favbot_rl/configs/actuation/sweep.yaml"),), needs=("sweep",), minutes=0.2),
        Step("tuned-table", ([*CLI, "tune-table", "--out", "favbot_rl/configs/actuation/tuned.yaml", "--budget",
                              "300", "--seed", "0", "--episodes", "200", "--val-seed", "5000", "--controller",
                              "table", "--freq-window", "6", "--around", "set1", "--task", "static"],),
             (Json("favbot_rl/configs/actuation/tuned.trials.json", ("models", 0)),
              Text("favbot_rl/configs/actuation/tuned.yaml")), minutes=40),
        Step("tolerances", ([PY, "experiments/tolerances.py", "--robots", "1000", "--trials", "8", "--seed", "0"],),
             (Json("experiments/results/robot/tolerances.json", ("model",)),), minutes=5),
    ]
    for kind in POLICY_KINDS:
        for s in POLICY_SEEDS:
            out.append(Step(f"policy:{_policy_name(kind, s)}",
                            ([PY, "experiments/ship_policies.py", "--kinds", kind, "--seeds", str(s),
                              "--runs", ship_runs],),
                            (Json(f"favbot_rl/data/policies/{_policy_name(kind, s)}/info.json", ("model",)),),
                            minutes=policy_minutes[kind]))
    for kind, config, seeds in ADAPTIVE_RUNS:
        for s in seeds:
            run = f"{adaptive_runs}/{kind}-seed{s}"
            killed = (ROOT / run / "checkpoints" / "latest.json").exists()   # a run cut short continues
            out.append(Step(f"run:{kind}-seed{s}",
                            ([*CLI, "train", "--resume", run] if killed else
                             [*CLI, "train", "--config", config, "--seed", str(s), "--out", run],),
                            (Run(run),), minutes=12))
    policies = ("policy:",)
    bench = "experiments/results/benchmark"
    out += [
        Step("benchmark", ([*CLI, "benchmark", "--out", "experiments/results/benchmark", "--episodes", "200",
                            "--jobs", "2"],),
             (Json(f"{bench}/meta.json", ("models", "in_distribution", "model", 0)),
              Json(f"{bench}/meta.json", ("models", "in_distribution", "trained_on", 0))),
             needs=(*policies, "tuned-table", "sweep-table"), minutes=30),
        Step("benchmark-1000", ([*CLI, "benchmark", "--out", "experiments/results/benchmark_1000", "--episodes",
                                 "1000", "--seed", "1000", "--test-set", "in_distribution", "--test-set", "far",
                                 "--controller", "tuned", "--controller", "ppo-gru-duration", "--controller",
                                 "ppo-freq-duration", "--jobs", "2"],),
             (Json("experiments/results/benchmark_1000/meta.json", ("models", "in_distribution", "model", 0)),
              Json("experiments/results/benchmark_1000/meta.json",
                   ("models", "in_distribution", "trained_on", 0))),
             needs=(*policies, "tuned-table"), minutes=25),
        Step("compare", ([*CLI, "compare", "--out", "experiments/results/compare", "--episodes", "1000", "--seed",
                          "1000", "--scenario", "static", "--f0-shift", "-0.05"],),
             (Json("experiments/results/compare/results.json", ("meta", "model")),), needs=policies, minutes=25),
        Step("paper", ([PY, "experiments/paper_experiments.py", "--episodes", "1000", "--seed", "0"],),
             (Json("experiments/results/paper.json", ("static", "table_set1", "model")),), minutes=20),
        Step("substep", ([PY, "experiments/substep_convergence.py", "--episodes", "1000", "--seed", "1000",
                          "--fine", "0.25"],),
             (Json("experiments/results/substep/summary.json", ("model",)),), needs=policies, minutes=30),
        Step("oracle-vs-cnn", ([PY, "experiments/oracle_vs_cnn.py", "--episodes", "300", "--seed", "0",
                                "--table", "set1"],),
             (Json("experiments/results/oracle_vs_cnn/summary.json", ("model",)),), minutes=5),
    ]
    for name in ABLATIONS:
        out.append(Step(f"ablation:{name}", ([*CLI, "ablate", f"configs/ablations/{name}.yaml", "--out",
                                              f"experiments/results/ablations/{name}", "--jobs", "2"],),
                        (Grid(f"configs/ablations/{name}.yaml", f"experiments/results/ablations/{name}"),),
                        needs=policies if name == "robustness" else (),
                        minutes={"robustness": 30, "observation": 12}.get(name, 8)))
    adaptive = [f"{adaptive_runs}/ppo-adaptive-seed{s}" for s in ADAPTIVE_RUNS[0][2]]
    memoryless = [f"{adaptive_runs}/ppo-randomised-duration-seed{s}" for s in ADAPTIVE_RUNS[1][2]]
    out += [
        Step("adaptive", ([PY, "experiments/adaptive.py", "--out", "experiments/results/adaptive", "--episodes",
                           "1000", "--jobs", "2", "--adaptive", *adaptive, "--memoryless", *memoryless],
                          [PY, "experiments/adaptive.py", "--out", "experiments/results/adaptive",
                           "--known-scale-only", "--jobs", "2"]),
             (Json("experiments/results/adaptive/results.json", ("meta", "model")),),
             needs=(*policies, "run:", "tuned-table"), minutes=60),
        Step("robot-ceiling", ([PY, "experiments/robot_ceiling.py", "--out", "experiments/results/adaptive/ceiling",
                                "--jobs", "2"],),
             (Json("experiments/results/adaptive/ceiling/results.json", ("meta", "nominal_model")),),
             needs=("tuned-table",), minutes=45),
        Step("blind-probe", ([PY, "experiments/blind_probe.py"],),
             (Json("experiments/results/adaptive/probe/results.json", ("meta", "model")),),
             needs=policies, minutes=15),
        Step("scale-filter", ([PY, "experiments/scale_filter.py"],),
             (Json("experiments/results/adaptive/filter/results.json", ("meta", "model")),),
             needs=(*policies, "adaptive"), minutes=15),
        Step("scale-filter-glass", ([PY, "experiments/scale_filter.py", "--substrates", "glass", "--out",
                                     "experiments/results/adaptive/filter-glass"],),
             (Json("experiments/results/adaptive/filter-glass/results.json", ("meta", "model")),),
             needs=(*policies, "adaptive"), minutes=10),
        Step("scale-filter-builds8", ([PY, "experiments/scale_filter.py", "--builds", "8", "--out",
                                       "experiments/results/adaptive/filter-builds8"],),
             (Json("experiments/results/adaptive/filter-builds8/results.json", ("meta", "model")),),
             needs=(*policies, "adaptive"), minutes=60),
        Step("scale-filter-builds8-restart", ([PY, "experiments/scale_filter.py", "--builds", "8", "--set",
                                               "restart=0.02", "--out",
                                               "experiments/results/adaptive/filter-builds8-restart"],),
             (Json("experiments/results/adaptive/filter-builds8-restart/results.json", ("meta", "model")),),
             needs=(*policies, "adaptive"), minutes=50),
    ]
    return out


def _needs_met(step: Step, by_name: dict, state: dict) -> bool | None:
    """True: every step it needs is current; None: one failed (never); False: not yet."""
    for need in step.needs:
        names = [n for n in by_name if n.startswith(need)] if need.endswith(":") else [need]
        for n in names:
            if state[n] == "failed":
                return None
            if state[n] != "current":
                return False
    return True


def run(todo: list[Step], all_steps: list[Step], jobs: int, log_dir: Path, dry_run: bool = False) -> dict:
    """Start the steps of ``todo`` as their needs are met, ``jobs`` at a time; their states."""
    by_name = {s.name: s for s in all_steps}
    state = {s.name: s.state() for s in all_steps}
    pending = [s for s in todo if state[s.name] != "current"]
    if dry_run:
        for s in pending:
            print(f"would run {s.name} ({state[s.name]}, ~{s.minutes:g} min): "
                  + " && ".join(" ".join(c) for c in s.commands))
        return state
    log_dir.mkdir(parents=True, exist_ok=True)
    running: dict[str, tuple[subprocess.Popen, int, float]] = {}

    def start(s: Step, i: int, t0: float) -> None:
        with open(log_dir / f"{s.name.replace(':', '_')}.log", "a") as log:
            log.write(f"$ {' '.join(s.commands[i])}\n")
            log.flush()
            proc = subprocess.Popen(s.commands[i], cwd=ROOT, stdout=log, stderr=subprocess.STDOUT)
        running[s.name] = (proc, i, t0)
        print(f"start {s.name} ({i + 1}/{len(s.commands)})", flush=True)

    while pending or running:
        for name, (proc, i, t0) in list(running.items()):
            if proc.poll() is None:
                continue
            s = by_name[name]
            del running[name]
            if proc.returncode == 0 and i + 1 < len(s.commands):
                start(s, i + 1, t0)
                continue
            state[name] = s.state() if proc.returncode == 0 else "failed"
            if state[name] != "current":
                state[name] = "failed"
            print(f"{name}: {state[name]} (rc {proc.returncode}, {(time.time() - t0) / 60:.1f} min)", flush=True)
        for s in list(pending):
            if len(running) >= jobs:
                break
            met = _needs_met(s, by_name, state)
            if met is None:
                state[s.name] = "failed"
                pending.remove(s)
                print(f"{s.name}: not run (a step it needs failed)", flush=True)
            elif met:
                pending.remove(s)
                start(s, 0, time.time())
        if pending and not running and all(_needs_met(s, by_name, state) is False for s in pending):
            for s in pending:   # needs outside --only that are not current
                print(f"{s.name}: not run (needs a step that is not current and not selected)", flush=True)
                state[s.name] = "failed"
            break
        time.sleep(2)
    return state


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--run", action="store_true", help="run the steps that are not current")
    ap.add_argument("--dry-run", action="store_true", help="list what --run would start")
    ap.add_argument("--only", nargs="+", default=None, metavar="NAME",
                    help="these steps (a name, or a prefix ending in ':' such as policy:)")
    ap.add_argument("--jobs", type=int, default=1, help="steps at once (default 1)")
    ap.add_argument("--logs", type=Path, default=ROOT / "runs" / "rerun")
    args = ap.parse_args(argv)
    if args.jobs < 1:
        ap.error(f"--jobs must be >= 1, got {args.jobs}")
    all_steps = steps()
    names = [s.name for s in all_steps]
    todo = all_steps
    if args.only:
        bad = [o for o in args.only if not any(n == o or (o.endswith(":") and n.startswith(o)) for n in names)]
        if bad:
            ap.error(f"--only: no step {', '.join(map(repr, bad))}; steps: {', '.join(names)}")
        todo = [s for s in all_steps if any(s.name == o or (o.endswith(":") and s.name.startswith(o))
                                            for o in args.only)]
    print(f"today's model: {nominal_model()}")
    if args.run or args.dry_run:
        state = run(todo, all_steps, args.jobs, args.logs, args.dry_run)
        if args.dry_run:
            return 0
        failed = [s.name for s in todo if state[s.name] != "current"]
        print("all current" if not failed else f"not current: {', '.join(failed)}")
        return 1 if failed else 0
    states = {s.name: s.state() for s in todo}      # once each: a grid probe resolves every cell
    for s in todo:
        print(f"{states[s.name]:>8}  {s.name:<34} ~{s.minutes:>4g} min  " + "; ".join(map(str, s.probes)))
    behind = [s for s in todo if states[s.name] != "current"]
    print(f"{len(behind)} of {len(todo)} steps not current"
          + (f" (~{sum(s.minutes for s in behind):g} min)" if behind else ""))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
