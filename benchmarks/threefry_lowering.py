"""The env step with JAX's CPU lowering of threefry (a 5-trip loop) against ``favbot_rl.physics.xla_cpu``'s
(the same rounds unrolled), paired in one process.

    JAX_PLATFORMS=cpu python benchmarks/threefry_lowering.py [--batch 1024] [--rounds 12] [--no-camera]

Both rollouts are ``throughput.make_rollout`` (``AutoReset(FavbotEnv(), n)``, random actions
drawn without ``jax.random``, one device), compiled once each: the first with the loop
(``xla_cpu.rolled_threefry``), the second unrolled. Their outputs (done count, frame checksum)
must agree: the two lowerings draw the same numbers. Then for ``--rounds`` rounds each is timed
(best of two rollouts), the first of them alternating, and the round's speedup is the loop's
time over the unrolled one's. Prints each round and the median speedup with its quartiles; the
last line is JSON.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import throughput  # noqa: E402


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--batch", type=int, default=1024)
    ap.add_argument("--steps", type=int, default=32, help="scan length per rollout")
    ap.add_argument("--rounds", type=int, default=12)
    ap.add_argument("--no-camera", action="store_true", help="a constant frame for every observation")
    args = ap.parse_args(argv)
    for flag in ("batch", "steps", "rounds"):
        if getattr(args, flag) < 1:
            ap.error(f"--{flag} must be >= 1, got {getattr(args, flag)}")

    import jax

    import favbot_rl.envs.core  # noqa: F401  (unrolls threefry on import: before the loop is put back)
    from favbot_rl.physics import xla_cpu
    from favbot_rl.envs.config import EnvConfig

    rolls, outs = {}, {}
    for name, lower in (("loop", xla_cpu.rolled_threefry), ("unrolled", xla_cpu.unroll_threefry)):
        lower()
        rolls[name] = throughput.make_rollout(EnvConfig(), args.batch, args.steps, 1, camera=not args.no_camera)
        outs[name] = [int(x.sum()) for x in jax.block_until_ready(rolls[name](jax.random.PRNGKey(0)))]
    xla_cpu.unroll_threefry()
    if outs["loop"] != outs["unrolled"]:
        raise SystemExit(f"the two lowerings disagree: {outs}")
    print(f"done count, frame checksum, non-finite: {outs['loop']} under both lowerings")

    speedups = []
    for r in range(args.rounds):
        secs = {}
        for name in (list(rolls) if r % 2 == 0 else list(rolls)[::-1]):
            best = float("inf")
            for seed in (1, 2):
                t0 = time.perf_counter()
                jax.block_until_ready(rolls[name](jax.random.PRNGKey(seed)))
                best = min(best, time.perf_counter() - t0)
            secs[name] = best
        speedups.append(secs["loop"] / secs["unrolled"])
        rate = {k: args.batch * args.steps / v for k, v in secs.items()}
        print(f"round {r + 1}: loop {rate['loop']:,.0f} env-steps/s, unrolled {rate['unrolled']:,.0f}, "
              f"speedup {speedups[-1]:.3f}", flush=True)
    q = statistics.quantiles(speedups, n=4) if len(speedups) > 1 else [speedups[0]] * 3
    out = {"batch": args.batch, "camera": not args.no_camera, "speedups": speedups,
           "median": round(statistics.median(speedups), 3), "quartiles": [round(x, 3) for x in q]}
    print(f"median speedup {out['median']} (quartiles {out['quartiles'][0]}-{out['quartiles'][2]}, "
          f"{args.rounds} rounds)")
    print(json.dumps(out))
    return out


if __name__ == "__main__":
    main()
