"""``favbot-rl evaluate``: a controller in closed loop, N episodes batched: the paper's
fixed table (CNN or oracle classes), the random baseline, or a learned policy (``--controller policy --policy
NAME|PATH``: a shipped policy, ``favbot-rl policies``, or a ``favbot-rl train`` run directory).

``--set KEY=VALUE`` (repeatable) changes the env, scenario, robot or camera of the evaluation
(``favbot_rl.envs.overrides``): ``--set robot.f0_scale=0.95``, ``--set
robot.substrate=teflon``, ``--set env.scenario.distance_cm=[60,90]``, ``--set env.max_time_s=120``."""

from __future__ import annotations

import time
from pathlib import Path


def register(sub) -> None:
    p = sub.add_parser("evaluate", help="run the table (CNN), oracle or a learned policy for N "
                                        "episodes, write metrics.json")
    p.add_argument("--controller", default="table",
                   help="table (CNN + table, the paper's) | oracle (true class + table) | "
                        "random (uniform frequency and duration) | policy (a learned policy, --policy)")
    p.add_argument("--policy", default=None, metavar="NAME|PATH",
                   help="with --controller policy: a shipped policy name (favbot-rl policies) or "
                        "a run directory of favbot-rl train (its latest checkpoint)")
    p.add_argument("--actuation", default="set1", help="set1 | set2 | a table YAML path "
                                                       "(ignored by --controller policy)")
    p.add_argument("--episodes", type=int, default=100)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--scenario", default=None,
                   help="static | moving | a ScenarioConfig YAML path (configs/scenario/); default: "
                        "static, or with --controller policy the scenario the policy was trained on")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", dest="sets",
                   help="override (repeatable): env.<field>, env.scenario.<field>, robot.<field>, "
                        "robot.f0_scale, camera.<field>; e.g. robot.f0_scale=0.95, "
                        "env.scenario.distance_cm=[60,90]")
    p.add_argument("--freq-scale", type=float, default=None, metavar="S",
                   help="drive every commanded frequency x S (rounded to a commandable kHz), for a "
                        "robot whose resonances are all x S: the table's ActuationTable.resonance_scaled, "
                        "a policy's control.rescale; e.g. with --set robot.f0_scale=0.9 --freq-scale 0.9 "
                        "(the scale told, not found). Not for --controller random")
    p.add_argument("--scale-filter", action="store_true",
                   help="find the robot's resonance scale online and drive the policy x it "
                        "(control.scale_filter; --controller policy with a memoryless policy; the "
                        "filter's model family is the robot the policy was trained on)")
    p.add_argument("--filter-builds", type=int, default=1, metavar="N",
                   help="with --scale-filter: robots per (floor, scale) hypothesis, the unperturbed one "
                        "and N - 1 drawn builds (control.scale_filter.twist_grid; default 1)")
    p.add_argument("--out", required=True, type=Path, help="output directory")
    p.set_defaults(func=run)


def _fmt(stat: dict, digits: int = 1) -> str:
    if stat["mean"] is None:
        return "n/a"
    lo, hi = stat["ci95"]
    ci = "" if lo is None else f" [{lo:.{digits}f}, {hi:.{digits}f}]"
    return f"{stat['mean']:.{digits}f}{ci}"


def run(args) -> int:
    from favbot_rl.actuation import check_drivable_table, load_table
    from favbot_rl.analysis.evaluate import evaluate, load_scenario
    from favbot_rl.envs.overrides import apply_overrides
    from favbot_rl.envs.config import EnvConfig
    from favbot_rl.control.registry import make_controller
    from favbot_rl.io import atomic_write_json, claim_out_dir

    if args.episodes < 1:
        raise ValueError(f"--episodes must be an integer >= 1, got {args.episodes}")
    if args.seed < 0:
        raise ValueError(f"--seed must be an integer >= 0, got {args.seed}")
    if args.freq_scale is not None:
        from favbot_rl.actuation import check_scale
        check_scale(args.freq_scale, "--freq-scale")
        if args.controller == "random":
            raise ValueError("--freq-scale scales a table's or a policy's frequencies; "
                             "--controller random draws them uniformly (give table, oracle or policy)")
    if args.scale_filter and (args.controller != "policy" or args.freq_scale is not None):
        raise ValueError("--scale-filter finds the scale a policy's frequencies are multiplied by: give "
                         f"--controller policy (got {args.controller!r}) and no --freq-scale")
    if args.filter_builds < 1 or (args.filter_builds != 1 and not args.scale_filter):
        raise ValueError(f"--filter-builds must be an integer >= 1 and is for --scale-filter, got "
                         f"{args.filter_builds}{'' if args.scale_filter else ' without --scale-filter'}")
    env_cfg, extra = None, {}
    from favbot_rl.config import to_dict

    if args.controller == "policy":
        from favbot_rl.control.learned import policy_controller, shipped_policies

        if args.policy is None:
            raise ValueError("--controller policy needs --policy NAME|PATH; shipped policies: "
                             f"{shipped_policies()}")
        controller, pol = policy_controller(args.policy)
        env_cfg = pol.env_cfg        # the env it was trained in (and its scenario unless --scenario)
        extra = {"policy": pol.name, "policy_env_id": pol.cfg.env_id,
                 "policy_action_mode": pol.env_cfg.action_mode,
                 "policy_fixed_duration_s": pol.env_cfg.duration_s
                 if pol.env_cfg.action_mode == "frequency" else None,
                 "policy_training_scenario": to_dict(pol.env_cfg.scenario)}
    else:
        if args.policy is not None:
            raise ValueError("--policy is only for --controller policy")
        controller = make_controller(args.controller)   # ValueError lists the valid names
    if args.scale_filter and controller.init_memory is not None:
        raise ValueError(f"--scale-filter drives a memoryless policy; {args.policy!r} is recurrent")
    table = load_table(args.actuation)               # ConfigError (a ValueError) lists set1, set2
    if args.freq_scale is not None:
        if args.controller == "policy":
            from favbot_rl.control.rescale import resonance_rescaled
            controller = resonance_rescaled(controller, args.freq_scale)
        else:
            table = table.resonance_scaled(args.freq_scale)
    if args.controller != "policy":
        check_drivable_table(table, f"--actuation {args.actuation}")
    if args.controller == "policy" and args.scenario is None:
        scenario, scenario_name = pol.env_cfg.scenario, "the policy's training scenario"
        print(f"evaluate: scenario = the one {pol.name} was trained on (give --scenario to override)")
    else:
        scenario_name = args.scenario or "static"
        scenario = load_scenario(scenario_name)
        if args.controller == "policy" and scenario != pol.env_cfg.scenario:
            print(f"evaluate: scenario = --scenario {scenario_name}, not the one {pol.name} was trained on")
    if args.sets:   # ConfigError (a ValueError) names a bad key and the valid ones: checked first
        import tempfile
        with tempfile.TemporaryDirectory() as tmp:
            apply_overrides(env_cfg or EnvConfig(), scenario, args.sets, tmp)
    if args.controller == "policy":
        _warn_compounded_robot(args.sets, getattr(pol.cfg, "sets", None) or [], pol.name)
    claim_out_dir(args.out, "evaluate")   # before any work: a file, read-only or another run is refused
    env_cfg, scenario = apply_overrides(env_cfg or EnvConfig(), scenario, args.sets, args.out / "derived")
    if args.scale_filter:
        from favbot_rl.control.scale_filter import scale_filter_controller
        lo, hi = scenario.bearing_deg
        controller = scale_filter_controller(controller, pol.env_cfg.robot,
                                             bearing_deg=(max(lo - 10.0, -180.0), min(hi + 10.0, 180.0)),
                                             builds=args.filter_builds)
    t0 = time.perf_counter()
    metrics = evaluate(controller, table, args.episodes, args.seed, scenario, env_cfg)
    metrics.update(extra)
    metrics["wall_s_incl_compile"] = time.perf_counter() - t0
    metrics["actuation_name"] = str(args.actuation) if args.controller != "policy" else None
    metrics["scenario_name"] = str(scenario_name)
    metrics["overrides"] = list(args.sets)
    metrics["freq_scale"] = args.freq_scale
    metrics["scale_filter"] = bool(args.scale_filter)
    metrics["filter_builds"] = args.filter_builds if args.scale_filter else None
    path = atomic_write_json(args.out / "metrics.json", metrics)
    sr = metrics["success_rate"]
    what = controller.name if args.controller == "policy" else f"{args.controller} / {args.actuation}"
    print(f"evaluate {what} / {scenario_name}: {args.episodes} episodes "
          f"in {metrics['wall_s_incl_compile']:.1f} s (incl. compile) -> {path}")
    print(f"  model {metrics['model']}")
    print(f"  success {sr['mean']:.3f} [{sr['ci95'][0]:.3f}, {sr['ci95'][1]:.3f}]; mission time "
          f"{_fmt(metrics['mission_time_s'])} s (failures at the limit: "
          f"{_fmt(metrics['time_with_failures_s'])} s); energy {_fmt(metrics['energy_j'])} J; cycles "
          f"{_fmt(metrics['cycles'])} (search {_fmt(metrics['search_cycles'])}); turn reversals "
          f"{_fmt(metrics['turn_reversals_per_episode'], 2)}; final distance "
          f"{_fmt(metrics['final_distance_cm'])} cm")
    return 0


#: robot overrides that act on the robot they are given for (a scale multiplies, a shift adds)
_RELATIVE_ROBOT_KEYS = ("robot.f0_scale", "robot.f0_shift")


def _warn_compounded_robot(sets, trained_sets, policy_name) -> bool:
    """Say so when ``--set robot.f0_scale`` (or ``f0_shift``) is given for a policy whose run was
    trained with one: the override acts on the robot the policy was trained on, so the two
    compound (a run trained at ``robot.f0_scale=1.10`` evaluated with ``--set
    robot.f0_scale=1.10`` meets a robot x 1.21). Returns whether it warned."""
    def relative(items):
        return [s for s in items if s.split("=", 1)[0].strip() in _RELATIVE_ROBOT_KEYS]
    given, trained = relative(sets), relative(trained_sets)
    if given and trained:
        print(f"evaluate: {' '.join(given)} applies on top of the robot {policy_name} was trained on "
              f"({' '.join(trained)}): the two compound; leave it out to evaluate that robot")
    return bool(given and trained)
