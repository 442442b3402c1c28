"""Issue 14: the nominal policy driven through a Bayesian filter on the resonance scale.

    JAX_PLATFORMS=cpu python experiments/scale_filter.py [--out experiments/results/adaptive/filter]
        [--episodes 1000] [--seed 1000] [--policies NAME ...] [--set FIELD=VALUE ...]
        [--substrates glass teflon] [--builds 1]

``favbot_rl.control.scale_filter``: the controller knows the nominal model family (the
noise-free twist of the nominal robot on each floor of ``--substrates`` with its resonances x
``s``, ``s`` on a grid 0.84-1.16) and not the robot. Until the star is first seen it plans 5 s turning drives on a belief over
(scale, star bearing), the bearing prior the task's start range +-10 degrees; after, it drives
the nominal ``ppo-freq-duration`` policy with every frequency x the posterior's MAP scale,
updating the posterior from the bearing the card moves between frames. ``--builds N`` adds, per
(floor, scale), N - 1 robots drawn from the per-episode randomisation to the hypotheses (the
build tolerances the robots carry; ``scale_filter.twist_grid``). ``--set`` changes a
``FilterSettings`` field (``identify=1``, ``research=1``: the ablations in the module's
docstring).

Held-out robots as in ``experiments/adaptive.py`` (``ROBOTS``), the same episodes (static
scenario, seed ``--seed``), the rows of ``experiments/adaptive.py`` and ``blind_probe.py`` beside
it. Writes ``results.json`` and ``results.md``: per robot, success and time with failures counted
at the 300 s limit, mean over the policies' training seeds with a Student-t 95 % CI across them,
and the issue's checks against the own-sweep table (``experiments/results/adaptive/results.json``).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import jax.numpy as jnp

ADAPTIVE_RESULTS = Path("experiments/results/adaptive/results.json")


def _settings(pairs: list[str]):
    from favbot_rl.control.scale_filter import FilterSettings

    out = {}
    for pair in pairs:
        key, sep, value = pair.partition("=")
        if not sep or key not in FilterSettings._fields:
            raise ValueError(f"--set takes FIELD=VALUE with FIELD one of {list(FilterSettings._fields)}; got {pair!r}")
        out[key] = float(value)
    return FilterSettings(**out)


def checks(rows: list[dict], adaptive: dict | None) -> list[dict]:
    """The issue's checks on the filter's rows: success >= 0.95 on the held-out robots, time with
    failures within 1.3x the own-sweep table's (from ``adaptive``'s rows), and on the nominal
    robot within 1.15x that of ``ppo-freq-duration``."""
    ref = {(robot, r["controller"]): r for robot, res in (adaptive or {}).get("results", {}).items()
           for r in res["rows"]}
    out = []
    for r in rows:
        robot, twf, succ = r["robot"], r["time_with_failures_s"]["mean"], r["success"]["mean"]
        if robot == "nominal":
            base = ref.get((robot, "ppo-freq-duration"))
            if base:
                ratio = twf / base["time_with_failures_s"]["mean"]
                out.append({"robot": robot, "check": "time with failures <= 1.15 x ppo-freq-duration's",
                            "value": round(ratio, 3), "passed": ratio <= 1.15})
            continue
        out.append({"robot": robot, "check": "success >= 0.95", "value": round(succ, 3), "passed": succ >= 0.95})
        sweep = ref.get((robot, "own-sweep"))
        if sweep:
            ratio = twf / sweep["time_with_failures_s"]["mean"]
            out.append({"robot": robot, "check": "time with failures <= 1.3 x own-sweep table's",
                        "value": round(ratio, 3), "passed": ratio <= 1.3})
    return out


def markdown(rows: list[dict], meta: dict, checked: list[dict]) -> str:
    from favbot_rl.analysis.benchmark import _fmt

    lines = [f"# The scale filter on held-out robots: {meta['episodes']} episodes per row and seed, seed {meta['seed']}",
             "", f"Model `{meta['model']}`. Static scenario. The nominal policies ({', '.join(meta['policies'])}) "
             "through `favbot_rl.control.scale_filter` (floors " + ", ".join(meta["substrates"]) +
             f"; {meta.get('builds', 1)} build(s) per floor and scale; settings: " +
             ", ".join(f"{k}={v:g}" for k, v in meta["settings"].items()) + "). Mean over the training seeds, "
             "Student-t 95 % CI across them; time with failures counted at the 300 s limit. First sight: the "
             "cycle at which the card is first in view, median over episodes and seeds.", "",
             "| robot | success | mission time (s) | time with failures (s) | first sight (cycle) |",
             "|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['robot']} | {_fmt(r['success'], 3)} | {_fmt(r['mission_time_s'], 1)} | "
                     f"{_fmt(r['time_with_failures_s'], 1)} | {r['first_sight_median']:g} |")
    if checked:
        lines += ["", "## The issue's checks", "", "| robot | check | value | passed |", "|---|---|---|---|"]
        lines += [f"| {c['robot']} | {c['check']} | {c['value']} | {'yes' if c['passed'] else 'NO'} |" for c in checked]
    lines += ["", "Regenerate: `" + meta["command"] + "`", ""]
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", type=Path, default=Path("experiments/results/adaptive/filter"))
    ap.add_argument("--episodes", type=int, default=1000)
    ap.add_argument("--seed", type=int, default=1000)
    ap.add_argument("--set", dest="sets", action="append", default=[], metavar="FIELD=VALUE")
    ap.add_argument("--policies", nargs="+", default=["ppo-freq-duration", "ppo-freq-duration-seed1",
                                                      "ppo-freq-duration-seed2"])
    ap.add_argument("--substrates", nargs="+", default=["glass", "teflon"],
                    help="the floors the filter's hypotheses cover (physics.params.SUBSTRATES names)")
    ap.add_argument("--builds", type=int, default=1,
                    help="robots per (floor, scale) hypothesis: the unperturbed one and builds - 1 drawn "
                         "from the per-episode randomisation (control.scale_filter.twist_grid)")
    args = ap.parse_args(argv)
    try:
        settings = _settings(args.sets)
    except ValueError as e:
        ap.error(str(e))

    import numpy as np

    from favbot_rl.analysis.benchmark import TestSet, across_seeds, test_set_env
    from favbot_rl.analysis.evaluate import evaluate
    from favbot_rl.analysis.tune_table import shortest_cap
    from favbot_rl.control.learned import policy_controller
    from favbot_rl.control.scale_filter import FilterSettings, scale_filter_controller
    from favbot_rl.io import atomic_write_json, atomic_write_text
    from favbot_rl.physics.dynamics import model_version
    from favbot_rl.physics.params import load_robot

    sys.path.insert(0, str(Path(__file__).resolve().parent))
    from adaptive import ROBOTS

    t0 = time.perf_counter()
    loaded = [policy_controller(name) for name in args.policies]
    rows = []
    for robot, sets in ROBOTS.items():
        env = test_set_env(TestSet(robot, "static", sets), args.out / "derived", interface=loaded[0][1].env_cfg)
        lo, hi = env.scenario.bearing_deg
        first = scale_filter_controller(loaded[0][0], "favbot", settings, (max(lo - 10.0, -180.0), min(hi + 10.0, 180.0)),
                                        tuple(args.substrates), args.builds)
        per, sight = [], []
        for ctrl, _ in loaded:        # one compile: every policy is a traced param
            c = first._replace(params=(ctrl.params,) + first.params[1:])
            m, ro = evaluate(c, "set1", args.episodes, args.seed, env.scenario, env, max_cycles=shortest_cap(env),
                             return_rollout=True)
            per.append(m)
            seen = (ro.classes >= 0) & (ro.classes < 3)
            sight += [int(np.argmax(s)) if s.any() else -1 for s in seen]
        sighted = [s for s in sight if s >= 0]
        rows.append({"robot": robot, "seeds": len(per), **across_seeds(per),
                     "per_seed_success": [m["success_rate"]["mean"] for m in per],
                     "first_sight_median": float(np.median(sighted)) if sighted else -1.0,
                     "never_seen": sum(s < 0 for s in sight)})
        print(f"{robot}: success {rows[-1]['success']['mean']:.3f}, "
              f"time with failures {rows[-1]['time_with_failures_s']['mean']:.1f} s", flush=True)
    adaptive = json.loads(ADAPTIVE_RESULTS.read_text()) if ADAPTIVE_RESULTS.is_file() else None
    checked = checks(rows, adaptive)
    meta = {"episodes": args.episodes, "seed": args.seed, "policies": args.policies,
            "settings": dict(zip(FilterSettings._fields, map(float, settings))), "substrates": args.substrates,
            "builds": args.builds,
            "model": model_version(load_robot("favbot")), "wall_s": time.perf_counter() - t0,
            "command": " ".join(["JAX_PLATFORMS=cpu python experiments/scale_filter.py", *sys.argv[1:]])}
    atomic_write_json(args.out / "results.json", {"meta": meta, "rows": rows, "checks": checked})
    atomic_write_text(args.out / "results.md", markdown(rows, meta, checked))
    print(f"-> {args.out}/results.md ({meta['wall_s']:.0f} s)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
