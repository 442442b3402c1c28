"""``favbot-rl compare``: the paper's controller against the learned policies, same scenarios.

    favbot-rl compare --out results/compare            # 1,000 episodes each, seed 1000

Every controller runs the same held-out episodes (``favbot_rl.analysis.evaluate.evaluate`` with the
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

import time
from pathlib import Path

from favbot_rl.analysis.compare import kind_summary, markdown, perturbed_robot, policy_kind
from favbot_rl.analysis.plots.compare import plot
from favbot_rl.analysis.stats import format_ci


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
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", dest="sets",
                   help="override of every row's evaluation (repeatable, as evaluate --set): env.<field>, "
                        "env.scenario.<field>, robot.<field> (both robots), robot.f0_scale, camera.<field>")
    p.set_defaults(func=run)


def run(args) -> int:
    import sys

    from favbot_rl.analysis.evaluate import evaluate, load_scenario
    from favbot_rl.control.learned import policy_controller, shipped_policies
    from favbot_rl.control.registry import make_controller
    from favbot_rl.envs.config import EnvConfig
    from favbot_rl.io import atomic_write_json, atomic_write_text

    if args.episodes < 1:
        raise ValueError(f"--episodes must be an integer >= 1, got {args.episodes}")
    if args.seed < 0:
        raise ValueError(f"--seed must be an integer >= 0, got {args.seed}")
    if not -0.5 < args.f0_shift < 0.5:
        raise ValueError(f"--f0-shift must be in (-0.5, 0.5), got {args.f0_shift}")
    scenario = load_scenario(args.scenario)
    from favbot_rl.envs.overrides import apply_overrides
    if args.sets:   # ConfigError (a ValueError) names a bad key and the valid ones: before any work
        import tempfile
        with tempfile.TemporaryDirectory() as tmp:
            apply_overrides(EnvConfig(), scenario, args.sets, tmp)
    policies = args.policy if args.policy is not None else shipped_policies()
    loaded = [policy_controller(p) for p in policies]   # ValueError lists the shipped ones
    from favbot_rl.io import claim_out_dir
    claim_out_dir(args.out, "compare")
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
            env_cfg, scen = apply_overrides(env_cfg, scenario, args.sets, args.out / "derived")
            m = evaluate(ctrl, tab, args.episodes, args.seed, scen, env_cfg)
            dt = time.perf_counter() - t0
            kind, seed = kinds.get(key, (None, None))
            rows.append({"robot": robot_name, "controller": key, "label": label, "wall_s": dt,
                         "kind": kind, "train_seed": seed, "metrics": m})
            print(f"{robot_name:>8} {label:<28} success {m['success_rate']['mean']:.3f}  mission "
                  f"{format_ci(m['mission_time_s'], 1)} s  ({dt:.0f} s)", flush=True)
    command = ("favbot-rl compare --out " + str(args.out) + f" --episodes {args.episodes} --seed "
               f"{args.seed} --scenario {args.scenario} --f0-shift {args.f0_shift}"
               + "".join(f" --policy {p}" for p in (args.policy or []))
               + "".join(f" --set {s}" for s in args.sets))
    meta = {"episodes": args.episodes, "seed": args.seed, "scenario": str(args.scenario),
            "robots": robots, "f0_shift": args.f0_shift, "overrides": list(args.sets), "policies": policies, "command": command,
            "wall_s": time.perf_counter() - t_all, "argv": sys.argv[1:],
            "model": rows[0]["metrics"].get("model") if rows else None}
    atomic_write_json(args.out / "results.json", {"meta": meta, "rows": rows,
                                                  "kinds": kind_summary(rows)})
    atomic_write_text(args.out / "results.md", markdown(rows, meta))
    plot(rows, args.out / "results.png")
    print(f"-> {args.out}/results.json, results.md, results.png ({meta['wall_s']:.0f} s)")
    return 0
