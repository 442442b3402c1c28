"""Do closed-loop results depend on the integration step? Set 1, Set 2 and every shipped
policy at the default ``env.substep_s`` and at a quarter of it, on the same episodes.

    JAX_PLATFORMS=cpu python experiments/substep_convergence.py [--episodes 1000] [--seed 1000]
        [--fine 1.25] [--out experiments/results/substep]

A drive of T seconds is integrated in ceil(T / substep_s) pieces; the default (5 s) is
one piece for every action. Writes ``summary.json`` and ``summary.md``: success (Wilson
95 % CI) and mission time over successes (95 % CI) at both steps, and whether the CIs
overlap.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

from favbot_rl.analysis.evaluate import evaluate, load_scenario
from favbot_rl.analysis.stats import format_ci
from favbot_rl.control.learned import policy_controller, shipped_policies
from favbot_rl.control.registry import make_controller
from favbot_rl.envs.config import EnvConfig
from favbot_rl.io import atomic_write_json, atomic_write_text


def overlap(a: dict, b: dict) -> bool:
    (lo_a, hi_a), (lo_b, hi_b) = a["ci95"], b["ci95"]
    if None in (lo_a, hi_a, lo_b, hi_b):
        return a["mean"] == b["mean"]
    return lo_a <= hi_b and lo_b <= hi_a


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--episodes", type=int, default=1000)
    ap.add_argument("--seed", type=int, default=1000)
    ap.add_argument("--fine", type=float, default=EnvConfig().substep_s / 4)
    ap.add_argument("--scenario", default="static")
    ap.add_argument("--out", default=str(Path(__file__).resolve().parent / "results" / "substep"))
    args = ap.parse_args(argv)
    scenario = load_scenario(args.scenario)
    table = make_controller("table")
    entries = [("Set 1", table, "set1", EnvConfig()), ("Set 2", table, "set2", EnvConfig())]
    for name in shipped_policies():
        ctrl, pol = policy_controller(name)
        entries.append((name, ctrl, "set1", pol.env_cfg))
    rows, t0, model = [], time.perf_counter(), None
    for label, ctrl, tab, env_cfg in entries:
        res = {}
        for step in (env_cfg.substep_s, args.fine):
            m = evaluate(ctrl, tab, args.episodes, args.seed, scenario, env_cfg.replace(substep_s=step))
            res[step] = {"success_rate": m["success_rate"], "mission_time_s": m["mission_time_s"]}
            model = m["model"]
        coarse, fine = res[env_cfg.substep_s], res[args.fine]
        row = {"controller": label, "coarse_substep_s": env_cfg.substep_s, "fine_substep_s": args.fine,
               "coarse": coarse, "fine": fine,
               "success_overlap": overlap(coarse["success_rate"], fine["success_rate"]),
               "time_overlap": overlap(coarse["mission_time_s"], fine["mission_time_s"])}
        rows.append(row)
        print(f"{label:<26} success {format_ci(coarse['success_rate'], 3)} vs {format_ci(fine['success_rate'], 3)}; "
              f"time {format_ci(coarse['mission_time_s'], 1)} vs {format_ci(fine['mission_time_s'], 1)} s", flush=True)
    out = Path(args.out)
    summary = {"episodes": args.episodes, "seed": args.seed, "scenario": args.scenario, "model": model, "rows": rows,
               "all_agree": all(r["success_overlap"] and r["time_overlap"] for r in rows),
               "seconds": time.perf_counter() - t0}
    atomic_write_json(out / "summary.json", summary)
    lines = [f"# Closed loop at substep_s {EnvConfig().substep_s:g} s vs {args.fine:g} s ({args.episodes} "
             f"episodes, seed {args.seed}, scenario {args.scenario})", "",
             f"Regenerate: `python experiments/substep_convergence.py --episodes {args.episodes} --seed {args.seed} --fine {args.fine}`, model `{model}`", "",
             "| controller | success, coarse | success, fine | mission time (s), coarse | fine | CIs overlap |",
             "|---|---|---|---|---|---|"]
    for r in rows:
        c, f = r["coarse"], r["fine"]
        lines.append(f"| {r['controller']} | {format_ci(c['success_rate'], 3)} | {format_ci(f['success_rate'], 3)} | "
                     f"{format_ci(c['mission_time_s'], 1)} | {format_ci(f['mission_time_s'], 1)} | "
                     f"{'yes' if r['success_overlap'] and r['time_overlap'] else 'NO'} |")
    atomic_write_text(out / "summary.md", "\n".join(lines + [""]))
    return summary


if __name__ == "__main__":
    main()
