"""``favbot-rl demo``: the short end-to-end job of README (CPU, about a minute).

1. the paper's characterisation sweep of the simulated robot (few trials);
2. on the same static-star scenarios (the star starts out of view): the paper's closed loop
   (CNN + table) with Set 1 and Set 2, the oracle (true bearing) with Set 1, and the
   shipped learned policy ``ppo-freq-duration`` (frequency and duration from the frame);
3. the comparison printed, metrics.json, trajectory plots and animated episodes.
"""

from __future__ import annotations

import time
from pathlib import Path

#: the shipped learned policy the demo puts beside the paper's controller
POLICY = "ppo-freq-duration"


def register(sub) -> None:
    p = sub.add_parser("demo", help="sweep + closed-loop evaluation of the paper's controller")
    p.add_argument("--out", type=Path, default=Path("runs/demo"), help="output directory")
    p.add_argument("--episodes", type=int, default=200, help="closed-loop episodes per controller")
    p.add_argument("--trials", type=int, default=4, help="sweep trials per frequency")
    p.add_argument("--seed", type=int, default=0)
    p.set_defaults(func=run)


def _row(name: str, m: dict) -> str:
    mt = m["mission_time_s"]
    mean = "   n/a" if mt["mean"] is None else f"{mt['mean']:6.1f}"
    return (f"  {name:22s} success {m['success_rate']['mean']:5.3f}   mission time {mean} s   "
            f"energy {m['energy_j']['mean']:6.1f} J   cycles {m['cycles']['mean']:5.1f}   "
            f"turn reversals {m['turn_reversals_per_episode']['mean']:4.2f}")


def run(args) -> int:
    from favbot_rl.analysis.characterise import run_sweep
    from favbot_rl.analysis.evaluate import evaluate
    from favbot_rl.analysis.plots import episode as episode_plots
    from favbot_rl.cli.sweep import write_outputs
    from favbot_rl.io import atomic_write_json
    from favbot_rl.physics.params import load_robot

    if args.episodes < 1:
        raise ValueError(f"--episodes must be >= 1, got {args.episodes}")
    out: Path = args.out
    from favbot_rl.io import claim_out_dir
    claim_out_dir(out, "demo")
    t0 = time.perf_counter()
    result = run_sweep(load_robot("favbot"), trials=args.trials, seed=args.seed)
    write_outputs(result, out)
    rec = result["records"]
    best_v = max(rec, key=lambda r: r["v"])
    best_w = max(rec, key=lambda r: abs(r["omega"]))
    still = [r["freq_khz"] for r in rec if r["v"] < 0.2 and abs(r["omega"]) < 0.01]
    print(f"[{time.perf_counter() - t0:5.1f} s] sweep ({args.trials} trials): max v {best_v['v']:.2f} cm/s "
          f"at {best_v['freq_khz']} kHz, max |omega| {abs(best_w['omega']):.3f} rad/s at "
          f"{best_w['freq_khz']} kHz, {len(still)} no-motion frequencies")

    from favbot_rl.control.learned import policy_controller

    policy, loaded = policy_controller(POLICY)
    runs = {}
    for name, ctrl, table, env_cfg in (("CNN + Set 1", "table", "set1", None),
                                       ("CNN + Set 2", "table", "set2", None),
                                       ("oracle + Set 1", "oracle", "set1", None),
                                       (f"PPO {POLICY}", policy, "set1", loaded.env_cfg)):
        want_frames = name in ("CNN + Set 1", f"PPO {POLICY}")
        metrics, ro = evaluate(ctrl, table, args.episodes, seed=args.seed, scenario="static",
                               env_cfg=env_cfg, return_rollout=True, record_frames=want_frames)
        runs[name] = (metrics, ro)
        print(f"[{time.perf_counter() - t0:5.1f} s] evaluated {name} on {args.episodes} episodes")
    print("closed loop, static star starting out of view (same scenarios for all):")
    for name, (m, _) in runs.items():
        print(_row(name, m))
    atomic_write_json(out / "metrics.json", {name: m for name, (m, _) in runs.items()})

    m1, mp = runs["CNN + Set 1"][0], runs[f"PPO {POLICY}"][0]
    t1, tp = m1["mission_time_s"]["mean"], mp["mission_time_s"]["mean"]
    if t1 and tp:
        print(f"learned policy vs the paper's Set 1: success {mp['success_rate']['mean']:.3f} vs "
              f"{m1['success_rate']['mean']:.3f}, mission time {100 * (tp - t1) / t1:+.1f} %")
    for name, tag in (("CNN + Set 1", "set1"), ("CNN + Set 2", "set2"), (f"PPO {POLICY}", "policy")):
        episode_plots.plot_trajectories(runs[name][1], [0, 1, 2], out / f"trajectories_{tag}.png",
                                        suptitle=f"{name}, static star (same scenarios)")
    frames = [episode_plots.episode_gif(runs[name][1], 0, out / f"episode_{tag}.gif")
              for name, tag in (("CNN + Set 1", "set1"), (f"PPO {POLICY}", "policy"))]
    print(f"[{time.perf_counter() - t0:5.1f} s] wrote {out}/: sweep.png, trajectories.png, metrics.json, "
          f"trajectories_{{set1,set2,policy}}.png, episode_set1.gif ({frames[0]} frames), "
          f"episode_policy.gif ({frames[1]} frames)")
    return 0
