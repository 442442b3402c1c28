"""Where an env step's time goes (issue 12's throughput regression): the parts of
``FavbotEnv.step`` timed alone, each as a fraction of the whole step, in one process.

    JAX_PLATFORMS=cpu python benchmarks/step_breakdown.py [--batch 1024] [--reps 20]

Parts (each jitted and vmapped over the batch, random duration-mode actions, one device):
the step; its ``transition`` (physics, success test, rewards); ``transition_batch``, the
batched transition that ``AutoReset`` (training) runs, with the success test only on the
drives that came near their star; inside ``transition`` the random draws,
``dynamics.integrate`` (the drive's arcs, with the draws), ``integrate`` + ``first_hit`` (the
swept-path success test) and ``model.twist_and_bounce`` (the frequency response); and
``observe`` (the camera frame); and ``state handed back``, a jitted identity on the state.
Parts overlap (integrate contains the twist), so the fractions do not add up to 1. Each part is
its own jitted call, so a part that returns the env state also pays for handing back its 178
arrays (``state handed back``: 0.34 ms, 0.28x a step, at batch 512 in one run);
``benchmarks/step_ablation.py`` measures the parts' shares inside a rollout. The last line is
JSON.
"""

from __future__ import annotations

import argparse
import json
import time


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--batch", type=int, default=1024)
    ap.add_argument("--reps", type=int, default=20)
    args = ap.parse_args(argv)

    import jax
    import jax.numpy as jnp

    from favbot_rl.envs.config import EnvConfig
    from favbot_rl.envs.core import FavbotEnv
    from favbot_rl.physics import dynamics, model, passage

    n = args.batch
    env = FavbotEnv(EnvConfig(action_mode="duration"))
    state = jax.vmap(env.reset)(jax.random.split(jax.random.PRNGKey(0), n))
    act = jnp.stack([jax.random.randint(jax.random.PRNGKey(1), (n,), 0, 100),
                     jax.random.randint(jax.random.PRNGKey(2), (n,), 0, 50)], -1)
    sim = state.pipeline_state

    def integ(sim, a):
        freq, dur, _ = env.decode_action(a, sim.params)
        draws, _, _ = env.draws(sim)
        h, start = dynamics.drive_pieces(dur, env.static.substep_s, env.static.pieces)
        return dynamics.integrate(sim.pose, sim.noise, freq, h, start, sim.robot, sim.derived, draws)

    def hit(sim, a):
        return passage.first_hit(integ(sim, a)[3], env.target(sim), sim.params.success_radius_cm)

    def twist(sim, a):
        freq, _, _ = env.decode_action(a, sim.params)
        return model.twist_and_bounce(freq, sim.robot, sim.derived, f0_jitter=sim.noise.f0, mu_jitter=sim.noise.mu)

    parts = {"step": (env.step, (state, act)), "transition": (env.transition, (sim, act)),
             "transition_batch": (env.transition_batch, (sim, act)),
             "draws": (lambda s: env.draws(s), (sim,)), "integrate": (integ, (sim, act)),
             "integrate+first_hit": (hit, (sim, act)), "twist_and_bounce": (twist, (sim, act)),
             "observe": (env.observe, (sim,)),
             "state handed back": (lambda s: s, (sim,))}     # an identity: the cost of returning the state
    secs = {}
    for name, (f, a) in parts.items():
        g = jax.jit(f if name == "transition_batch" else jax.vmap(f))   # batched already
        jax.block_until_ready(g(*a))
        best = float("inf")
        for _ in range(3):               # best of 3 blocks of reps: the least disturbed
            t0 = time.perf_counter()
            for _ in range(args.reps):
                out = g(*a)
            jax.block_until_ready(out)
            best = min(best, (time.perf_counter() - t0) / args.reps)
        secs[name] = best
    for name, s in secs.items():
        print(f"{name:22s} {1e3 * s:7.2f} ms  {n / s / 1e3:7.1f} k env-steps/s  "
              f"{s / secs['step']:5.2f} x step", flush=True)
    print(json.dumps({"batch": n, "pieces": env.static.pieces, "kick_slots": env.static.kick_slots,
                      "seconds": secs, "fraction_of_step": {k: v / secs["step"] for k, v in secs.items()}}))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
