"""What the heading-kick slots cost: env throughput at ``kick_slots`` 16 (the default since
the refitted robot) against 12 (the earlier default), in the same process.

    JAX_PLATFORMS=cpu python benchmarks/kick_slots.py [--n 1024] [--steps 64] [--devices 2] [--rounds 3]

Both configs are compiled first; then the rounds alternate between them (best of three
rollouts each per round), so load changes on a shared machine hit both alike. The last
line is JSON: {"steps_per_s": {"12": ..., "16": ...}, "ratio_16_to_12": ...}.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from throughput import _setup, make_rollout  # noqa: E402


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--n", type=int, default=1024)
    ap.add_argument("--steps", type=int, default=64)
    ap.add_argument("--devices", type=int, default=2)
    ap.add_argument("--rounds", type=int, default=3)
    args = ap.parse_args(argv)
    _setup(args.devices)
    import jax

    from favbot_rl.envs.config import EnvConfig

    slots = (12, 16)
    rolls = {k: make_rollout(EnvConfig(kick_slots=k), args.n, args.steps, args.devices) for k in slots}
    for k in slots:
        jax.block_until_ready(rolls[k](jax.random.PRNGKey(0)))       # compile
    best = {k: 0.0 for k in slots}
    for r in range(args.rounds):
        for k in slots:
            for s in range(3):
                t0 = time.perf_counter()
                jax.block_until_ready(rolls[k](jax.random.PRNGKey(1 + 3 * r + s)))
                best[k] = max(best[k], args.n * args.steps / (time.perf_counter() - t0))
    out = {"n": args.n, "steps_per_s": {str(k): round(v) for k, v in best.items()},
           "ratio_16_to_12": round(best[16] / best[12], 3)}
    for k in slots:
        print(f"kick_slots {k}: {best[k]:,.0f} env-steps/s (batch {args.n}, {args.devices} host devices)")
    print(json.dumps(out))
    return out


if __name__ == "__main__":
    main()
