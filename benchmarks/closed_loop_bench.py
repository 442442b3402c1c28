"""Closed-loop throughput: N episodes of the paper's CNN + table controller, batched.

    python benchmarks/closed_loop_bench.py [--episodes 1000] [--actuation set1] [--scenario static]

Times ``favbot_rl.analysis.evaluate.evaluate`` (vmapped env, one ``lax.while_loop`` over cycles,
camera render + CNN + physics every cycle) after a first, compiling call with the same
shapes; the timed calls use fresh seeds. Target (issue 4): 1,000 episodes in under 20 s.
The last line is JSON.
"""

from __future__ import annotations

import argparse
import json
import os
import time


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--episodes", type=int, default=1000)
    ap.add_argument("--actuation", default="set1")
    ap.add_argument("--scenario", default="static")
    ap.add_argument("--repeats", type=int, default=2)
    args = ap.parse_args()
    from favbot_rl.analysis.evaluate import evaluate

    load0 = os.getloadavg()[0]
    t0 = time.perf_counter()
    evaluate("table", args.actuation, args.episodes, 0, args.scenario)
    compile_s = time.perf_counter() - t0
    runs = []
    for r in range(args.repeats):
        t0 = time.perf_counter()
        m = evaluate("table", args.actuation, args.episodes, 1 + r, args.scenario)
        runs.append(time.perf_counter() - t0)
    cycles = m["cycles"]["mean"] * args.episodes
    res = {"episodes": args.episodes, "actuation": args.actuation, "scenario": args.scenario,
           "first_call_incl_compile_s": round(compile_s, 2), "seconds": round(min(runs), 3),
           "all_runs_s": [round(x, 3) for x in runs], "control_cycles_last_run": int(cycles),
           "cycles_per_s": round(cycles / runs[-1]), "success_rate": m["success_rate"]["mean"],
           "target_s": 20.0, "meets_target": min(runs) < 20.0, "cpus": os.cpu_count(),
           "load_average_1min_start": load0}
    print(json.dumps(res))


if __name__ == "__main__":
    main()
