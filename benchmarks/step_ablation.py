"""What each part of an env step costs inside a rollout: the training path's step with one part
replaced by a cheap stand-in, against the whole step, in one process.

    JAX_PLATFORMS=cpu python benchmarks/step_ablation.py [--batch 1024] [--steps 64] [--rounds 4]

``benchmarks/step_breakdown.py`` times each part as its own jitted call, so a part that returns
the env state also pays for handing back its 178 arrays (``state handed back`` there, a jitted
identity on the state: 0.28x a step at batch 512 in one run). Here every variant is a whole
``AutoReset`` rollout of ``--steps`` steps in ``jit`` + ``lax.scan`` (one device, random actions,
as ``benchmarks/throughput.py``), and the part's share is ``1 - rate(whole) / rate(without it)``:
- ``camera``: ``observe`` returns a constant frame (plus the step count, so it is not folded away);
- ``fresh scenarios``: finished episodes keep their state instead of a new scenario;
- ``swept-path test``: ``first_hit`` is not run (no drive reaches the star), nor are the drives
  that used every first-pass kick slot run again (``transition_batch``'s second pass: each drive
  keeps its ``FIRST_KICK_SLOTS`` kicks);
- ``bearing metric``: the star's bearing in every step's metrics (``camera.bearing``) is 0.
The rounds alternate the variants; each keeps its best round. The last line is JSON.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import throughput  # noqa: E402  (benchmarks/throughput.py: its constant-frame env)


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--batch", type=int, default=1024)
    ap.add_argument("--steps", type=int, default=64)
    ap.add_argument("--rounds", type=int, default=4)
    args = ap.parse_args(argv)
    for name in ("batch", "steps", "rounds"):
        if getattr(args, name) < 1:
            ap.error(f"--{name} must be >= 1, got {getattr(args, name)}")
    os.environ["XLA_FLAGS"] = (os.environ.get("XLA_FLAGS", "") + " --xla_force_host_platform_device_count=1").strip()

    import jax
    import jax.numpy as jnp

    from favbot_rl.envs.config import EnvConfig
    from favbot_rl.envs.core import FIRST_KICK_SLOTS, FavbotEnv
    from favbot_rl.envs.wrappers import AutoReset

    n, steps = args.batch, args.steps

    class NoHit(FavbotEnv):
        def transition_batch(self, sims, actions, live=None, caps=None):
            d = jax.vmap(lambda sim, a: self.drive(sim, a, slots=FIRST_KICK_SLOTS))(sims, actions)
            none = (jnp.zeros((n,), bool), jnp.zeros((n,), d.end.dtype), d.end)
            return jax.vmap(self.conclude)(sims, d, none)

    class NoBearing(FavbotEnv):
        def metrics_of(self, sim, **extra):
            return {**super().metrics_of(sim, **extra), "bearing_rad": 0.0 * sim.time}

    class NoFresh(AutoReset):
        def fresh_sims(self, done, keys, sim):
            return sim

    cfg = EnvConfig()
    variants = {"whole step": AutoReset(FavbotEnv(cfg), n), "camera": AutoReset(throughput.constant_frame_env(cfg), n),
                "fresh scenarios": NoFresh(FavbotEnv(cfg), n), "swept-path test": AutoReset(NoHit(cfg), n),
                "bearing metric": AutoReset(NoBearing(cfg), n)}

    def rollout(ar):
        nvec = ar.env.action_nvec

        def roll(key):
            def body(s, k):
                a = throughput.random_actions(k, n, nvec)
                s = ar.step(s, a[:, 0] if len(nvec) == 1 else a)
                return s, s.done.sum()
            s, done = jax.lax.scan(body, ar.reset(key), jax.random.split(key, steps))
            return done.sum() + s.metrics["bearing_rad"].sum(), s.obs.astype(jnp.uint32).sum()
        return jax.jit(roll)

    rolls = {name: rollout(ar) for name, ar in variants.items()}
    for roll in rolls.values():
        jax.block_until_ready(roll(jax.random.PRNGKey(0)))
    best = dict.fromkeys(rolls, 0.0)
    for r in range(args.rounds):
        for name, roll in rolls.items():
            t0 = time.perf_counter()
            jax.block_until_ready(roll(jax.random.PRNGKey(r + 1)))
            best[name] = max(best[name], n * steps / (time.perf_counter() - t0))
    whole = best["whole step"]
    share = {name: 1.0 - whole / rate for name, rate in best.items() if name != "whole step"}
    print(f"whole step           {whole / 1e3:8.1f} k env-steps/s (batch {n}, one device)")
    for name, f in share.items():
        print(f"without the {name:17s} {best[name] / 1e3:8.1f} k env-steps/s: {100 * f:5.1f} % of a step")
    out = {"batch": n, "steps": steps, "rounds": args.rounds,
           "steps_per_s": {k: round(v) for k, v in best.items()}, "share": {k: round(v, 3) for k, v in share.items()}}
    print(json.dumps(out))
    return out


if __name__ == "__main__":
    main()
