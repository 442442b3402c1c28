"""``jnp.arctan2`` / ``jnp.arccos`` / ``jnp.mod`` / ``jnp.cos`` + ``jnp.sin`` against ``physics.fastmath``'s
replacements on XLA:CPU, and a multiply-add for scale: seconds per value of a jitted batch, in
one process.

    JAX_PLATFORMS=cpu python benchmarks/fastmath_bench.py [--n 17408] [--reps 50]

17,408 = 1,024 envs x 17 arcs (one piece, 16 kick slots): one ``first_hit`` pass. The last
line is JSON.
"""

from __future__ import annotations

import argparse
import json
import time


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--n", type=int, default=17408)
    ap.add_argument("--reps", type=int, default=50)
    args = ap.parse_args(argv)

    import jax
    import jax.numpy as jnp

    from favbot_rl.physics import fastmath

    ky, kx = jax.random.split(jax.random.PRNGKey(0))
    y, x = jax.random.normal(ky, (args.n,)), jax.random.normal(kx, (args.n,))
    c = jnp.tanh(y)
    parts = {"jnp.arctan2": (jnp.arctan2, (y, x)), "fastmath.atan2": (fastmath.atan2, (y, x)),
             "jnp.arccos": (jnp.arccos, (c,)), "fastmath.arccos": (fastmath.arccos, (c,)),
             "jnp.mod": (jnp.mod, (8.0 * y, 2.0 * jnp.pi)), "fastmath.mod": (fastmath.mod, (8.0 * y, 2.0 * jnp.pi)),
             "jnp.cos+jnp.sin": (lambda a: (jnp.cos(a), jnp.sin(a)), (8.0 * y,)),
             "fastmath.sincos": (fastmath.sincos, (8.0 * y,)),
             "multiply-add": (lambda a, b: a * b + a, (y, x))}
    ns = {}
    for name, (f, a) in parts.items():
        g = jax.jit(f)
        jax.block_until_ready(g(*a))
        best = float("inf")
        for _ in range(5):                # best of 5 blocks: the least disturbed
            t0 = time.perf_counter()
            for _ in range(args.reps):
                out = g(*a)
            jax.block_until_ready(out)
            best = min(best, (time.perf_counter() - t0) / args.reps)
        ns[name] = 1e9 * best / args.n
        print(f"{name:16s} {ns[name]:6.2f} ns a value  {ns[name] / ns['jnp.arctan2']:5.3f} x jnp.arctan2", flush=True)
    print(json.dumps({"n": args.n, "ns_per_value": ns}))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
