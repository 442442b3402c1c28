"""``favbot-rl compare``: the paper's controller against the learned policies, same scenarios.

    favbot-rl compare --out results/compare            # 1,000 episodes each, seed 1000

Every controller runs the same held-out episodes (``favbot_rl.evaluate.evaluate`` with the
same seed and scenario, so the same start poses, robot perturbations and noise draws per
episode index), on two robots:

* ``nominal``: ``configs/robot/favbot.yaml`` (the robot the policies were trained on);
* ``f0-5%``: every resonance shifted by ``--f0-shift`` (default -5 %; each mode's
  ``calib`` scaled), a robot no policy has seen. (Upward shifts of 3 % or more leave the
  simulated robot immobile under every controller, paper's included: success 0.)

Controllers: Set 1 and Set 2 (the paper's CNN + table), the oracle (true class + Set 1) and
every shipped policy (``favbot-rl policies``) or those given with ``--policy``. Writes
``results.json`` (the full metrics per row), ``results.md`` (success rate, mission time,
energy, cycles with 95 % CIs) and ``results.png``.

Policies of one kind trained with different seeds (the shipped ``ppo-freq``,
``ppo-freq-seed1``, ... : ``info.json`` ``kind`` / ``train_seed``) get one row each and,
in a second table, one row per kind: the mean over training seeds of each seed's success
rate and mission time, a Student-t 95 % CI across seeds, the worst and best seed, and the
mean change of mission time against Set 1 on the same episodes.
"""

from __future__ import annotations

import re
import time
from pathlib import Path


def register(sub) -> None:
    p = sub.add_parser("compare", help="Set 1, Set 2, oracle and the shipped policies on the same "
                                       "held-out episodes, nominal and perturbed robot")
    p.add_argument("--out", required=True, type=Path, help="output directory")
    p.add_argument("--episodes", type=int, default=1000)
    p.add_argument("--seed", type=int, default=1000,
                   help="evaluation seed (training runs use their own seeds 0, 1, ...)")
    p.add_argument("--scenario", default="static", help="static | moving | a ScenarioConfig YAML")
    p.add_argument("--policy", action="append", default=None, metavar="NAME|PATH",
                   help="policies to compare (repeatable; default: every shipped policy)")
    p.add_argument("--f0-shift", type=float, default=-0.05,
                   help="relative resonance shift of the perturbed robot (default -0.05: 5 %% lower; "
                        "at +3 %% and above the simulated robot no longer moves for any controller)")
    p.set_defaults(func=run)


def perturbed_robot(shift: float, path: Path, base: str = "favbot") -> Path:
    """Write a robot config with every mode's resonance scaled by ``1 + shift``."""
    from favbot_rl.config import save
    from favbot_rl.physics.params import load_robot, shift_resonances

    save(shift_resonances(load_robot(base), shift), path)
    return path


def _ci(stat: dict, digits: int) -> str:
    from favbot_rl.evaluate import format_ci
    return format_ci(stat, digits)


def markdown(rows: list[dict], meta: dict) -> str:
    lines = [f"# favbot-rl compare: {meta['episodes']} episodes per row, scenario "
             f"`{meta['scenario']}`, seed {meta['seed']}", "",
             "Success rate with Wilson 95 % CI; mission time (successful episodes), energy and "
             "cycles as mean [Student-t 95 % CI]. Same episodes (seed) for every row of a robot.", "",
             "| robot | controller | success | mission time (s) | energy (J) | cycles | vs Set 1 time |",
             "|---|---|---|---|---|---|---|"]
    base = {r["robot"]: r for r in rows if r["controller"] == "set1"}
    for r in rows:
        m = r["metrics"]
        t1 = base.get(r["robot"], {}).get("metrics", {}).get("mission_time_s", {}).get("mean")
        t = m["mission_time_s"]["mean"]
        rel = f"{100 * (t - t1) / t1:+.1f} %" if t1 and t is not None else "n/a"
        lines.append(f"| {r['robot']} | {r['label']} | {_ci(m['success_rate'], 3)} | "
                     f"{_ci(m['mission_time_s'], 1)} | {_ci(m['energy_j'], 1)} | "
                     f"{_ci(m['cycles'], 1)} | {rel} |")
    kinds = kind_summary(rows)
    if kinds:
        lines += ["", "Across training seeds: mean over seeds of each seed's metric, Student-t 95 % CI "
                  "across seeds, worst and best seed; vs Set 1: mean of the seeds' mission-time "
                  "changes.", "",
                  "| robot | policy kind | seeds | success | success worst / best | mission time (s) "
                  "| time worst / best | vs Set 1 time |", "|---|---|---|---|---|---|---|---|"]
        for k in kinds:
            sr, t = k["success_rate"], k["mission_time_s"]
            rel = "n/a" if k["vs_set1_time"]["mean"] is None else f"{k['vs_set1_time']['mean']:+.1f} %"
            tw = "n/a" if t["mean"] is None else f"{k['time_range'][1]:.1f} / {k['time_range'][0]:.1f}"
            lines.append(f"| {k['robot']} | {k['kind']} | {len(k['seeds'])} ({', '.join(map(str, k['seeds']))}) "
                         f"| {_ci(sr, 3)} | {k['success_range'][0]:.3f} / {k['success_range'][1]:.3f} "
                         f"| {_ci(t, 1)} | {tw} | {rel} |")
    lines += ["", "Regenerate: `" + meta["command"] + "`", ""]
    return "\n".join(lines)


def policy_kind(name: str, info: dict) -> str:
    """The kind of a policy (its ``info.json`` ``kind``, else its name without ``-seedN``)."""
    return info.get("kind") or re.sub(r"-seed\d+$", "", name)


def kind_summary(rows: list[dict]) -> list[dict]:
    """Per robot and policy kind with >= 2 training seeds: statistics across the seeds."""
    from favbot_rl.evaluate import mean_ci, rate_ci

    set1 = {r["robot"]: r["metrics"]["mission_time_s"]["mean"] for r in rows if r["controller"] == "set1"}
    groups: dict[tuple, list[dict]] = {}
    for r in rows:
        if r.get("kind"):
            groups.setdefault((r["robot"], r["kind"]), []).append(r)
    out = []
    for (robot, kind), rs in groups.items():
        if len(rs) < 2:
            continue
        sr = [r["metrics"]["success_rate"]["mean"] for r in rs]
        t = [r["metrics"]["mission_time_s"]["mean"] for r in rs
             if r["metrics"]["mission_time_s"]["mean"] is not None]
        rel = [100 * (x - set1[robot]) / set1[robot] for x in t] if set1.get(robot) else []
        out.append({"robot": robot, "kind": kind, "seeds": [r.get("train_seed") for r in rs],
                    "policies": [r["label"] for r in rs], "success_rate": rate_ci(sr),
                    "success_range": [min(sr), max(sr)], "mission_time_s": mean_ci(t),
                    "time_range": [min(t), max(t)] if t else [None, None],
                    "vs_set1_time": mean_ci(rel)})
    return out


def plot(rows: list[dict], path: Path) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    robots = list(dict.fromkeys(r["robot"] for r in rows))
    labels = list(dict.fromkeys(r["label"] for r in rows))
    fig, axes = plt.subplots(1, 2, figsize=(11, 4))
    width = 0.8 / len(robots)
    for i, robot in enumerate(robots):
        sub = {r["label"]: r["metrics"] for r in rows if r["robot"] == robot}
        x = np.arange(len(labels)) + (i - (len(robots) - 1) / 2) * width
        for ax, key in zip(axes, ("success_rate", "mission_time_s")):
            mean = np.array([np.nan if sub.get(lb, {}).get(key, {}).get("mean") is None
                             else sub[lb][key]["mean"] for lb in labels], float)
            lo = np.array([sub[lb][key]["ci95"][0] if lb in sub and sub[lb][key]["ci95"][0] is not None
                           else np.nan for lb in labels], float)
            hi = np.array([sub[lb][key]["ci95"][1] if lb in sub and sub[lb][key]["ci95"][1] is not None
                           else np.nan for lb in labels], float)
            ax.bar(x, mean, width, label=robot,
                   yerr=np.clip(np.nan_to_num(np.stack([mean - lo, hi - mean])), 0, None), capsize=3)
    for ax, title in zip(axes, ("success rate (Wilson 95 % CI)", "mission time, s (successful, 95 % CI)")):
        ax.set_xticks(np.arange(len(labels)))
        ax.set_xticklabels(labels, rotation=20, ha="right", fontsize=8)
        ax.set_title(title)
        ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def run(args) -> int:
    import sys

    from favbot_rl.controllers import make_controller
    from favbot_rl.envs.config import EnvConfig
    from favbot_rl.evaluate import evaluate, load_scenario
    from favbot_rl.io import atomic_write_json, atomic_write_text
    from favbot_rl.policies import policy_controller, shipped_policies

    if args.episodes < 1:
        raise ValueError(f"--episodes must be an integer >= 1, got {args.episodes}")
    if args.seed < 0:
        raise ValueError(f"--seed must be an integer >= 0, got {args.seed}")
    if not -0.5 < args.f0_shift < 0.5:
        raise ValueError(f"--f0-shift must be in (-0.5, 0.5), got {args.f0_shift}")
    scenario = load_scenario(args.scenario)
    policies = args.policy if args.policy is not None else shipped_policies()
    loaded = [policy_controller(p) for p in policies]   # ValueError lists the shipped ones
    args.out.mkdir(parents=True, exist_ok=True)
    robot_path = perturbed_robot(args.f0_shift, args.out / "robot_perturbed.yaml")
    robots = {"nominal": "favbot", f"f0{100 * args.f0_shift:+.0f}%": str(robot_path)}
    table, oracle = make_controller("table"), make_controller("oracle")
    rows = []
    t_all = time.perf_counter()
    for robot_name, robot in robots.items():
        entries = [("set1", "Set 1 (paper)", table, "set1", EnvConfig(robot=robot)),
                   ("set2", "Set 2 (paper)", table, "set2", EnvConfig(robot=robot)),
                   ("oracle", "oracle + Set 1", oracle, "set1", EnvConfig(robot=robot))]
        for (ctrl, pol), name in zip(loaded, policies):
            entries.append((f"policy:{pol.name}", f"PPO {pol.name}", ctrl, "set1",
                            pol.env_cfg.replace(robot=robot)))
        kinds = {f"policy:{pol.name}": (policy_kind(str(name), pol.info), pol.info.get("train_seed", pol.cfg.seed))
                 for (_, pol), name in zip(loaded, policies)}
        for key, label, ctrl, tab, env_cfg in entries:
            t0 = time.perf_counter()
            m = evaluate(ctrl, tab, args.episodes, args.seed, scenario, env_cfg)
            dt = time.perf_counter() - t0
            kind, seed = kinds.get(key, (None, None))
            rows.append({"robot": robot_name, "controller": key, "label": label, "wall_s": dt,
                         "kind": kind, "train_seed": seed, "metrics": m})
            print(f"{robot_name:>8} {label:<28} success {m['success_rate']['mean']:.3f}  mission "
                  f"{_ci(m['mission_time_s'], 1)} s  ({dt:.0f} s)", flush=True)
    command = ("favbot-rl compare --out " + str(args.out) + f" --episodes {args.episodes} --seed "
               f"{args.seed} --scenario {args.scenario} --f0-shift {args.f0_shift}"
               + "".join(f" --policy {p}" for p in (args.policy or [])))
    meta = {"episodes": args.episodes, "seed": args.seed, "scenario": str(args.scenario),
            "robots": robots, "f0_shift": args.f0_shift, "policies": policies, "command": command,
            "wall_s": time.perf_counter() - t_all, "argv": sys.argv[1:]}
    atomic_write_json(args.out / "results.json", {"meta": meta, "rows": rows,
                                                  "kinds": kind_summary(rows)})
    atomic_write_text(args.out / "results.md", markdown(rows, meta))
    plot(rows, args.out / "results.png")
    print(f"-> {args.out}/results.json, results.md, results.png ({meta['wall_s']:.0f} s)")
    return 0
