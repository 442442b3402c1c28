"""End-to-end JAX PPO training throughput: env steps per second including the update.

    python benchmarks/train_throughput.py [--config ppo_jax] [--chunks 3] [--updates-per-chunk 4]
                                          [--num-envs N] [--epochs E] [--minibatches M]

Times jitted chunks of ``ppo.make_trainer(cfg, env_cfg).run_chunk`` (rollout + GAE +
epochs x minibatches, all in one ``jit``), compile reported apart, best and median of
``--chunks`` timed chunks (robust to other jobs on a shared machine), plus the rollout alone
(policy forward + env step, no update) for the split. The last line is JSON.
"""

from __future__ import annotations

import argparse
import json
import os
import time


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--config", default="ppo_jax")
    ap.add_argument("--chunks", type=int, default=3)
    ap.add_argument("--updates-per-chunk", type=int, default=4)
    ap.add_argument("--num-envs", type=int, default=None)
    ap.add_argument("--epochs", type=int, default=None)
    ap.add_argument("--minibatches", type=int, default=None)
    args = ap.parse_args(argv)

    import jax
    import jax.numpy as jnp

    from favbot_rl.agents import losses, ppo
    from favbot_rl.agents.config import load_ppo_config, resolve_env_config

    over = {"updates_per_chunk": args.updates_per_chunk}
    for k in ("num_envs", "epochs", "minibatches"):
        if getattr(args, k) is not None:
            over[k] = getattr(args, k)
    cfg = load_ppo_config(args.config, **over)
    trainer = ppo.make_trainer(cfg, resolve_env_config(cfg))
    runner = trainer.init(jax.random.PRNGKey(0))
    limit = jnp.int32(10 ** 9)
    t0 = time.perf_counter()
    chunk = trainer.run_chunk.lower(runner, limit).compile()
    compile_s = time.perf_counter() - t0
    times = []
    for _ in range(args.chunks):
        t0 = time.perf_counter()
        runner, m = chunk(runner, limit)
        jax.block_until_ready(m)
        times.append(time.perf_counter() - t0)
    steps = cfg.updates_per_chunk * cfg.batch_size

    @jax.jit
    def rollout(runner):
        def step(carry, _):
            s, key = carry
            key, k = jax.random.split(key)
            logits, _ = trainer.network.apply(runner.params, s.obs)
            a = losses.multi_sample(k, logits)
            s = trainer.env.step(s, a[..., 0] if a.shape[-1] == 1 else a)
            return (s, key), s.reward
        return jax.lax.scan(step, (runner.env_state, runner.key), None, cfg.num_steps)[1]
    jax.block_until_ready(rollout(runner))
    rt = []
    for _ in range(5):
        t0 = time.perf_counter()
        jax.block_until_ready(rollout(runner))
        rt.append(time.perf_counter() - t0)
    times.sort()
    res = {"config": args.config, "env_id": cfg.env_id, "num_envs": cfg.num_envs, "num_steps": cfg.num_steps,
           "epochs": cfg.epochs, "minibatch_size": cfg.minibatch_size, "compile_s": round(compile_s, 1),
           "train_steps_per_s_best": round(steps / times[0]),
           "train_steps_per_s_median": round(steps / times[len(times) // 2]),
           "rollout_only_steps_per_s": round(cfg.batch_size / min(rt)),
           "cpus": os.cpu_count(), "load_avg_1min": round(os.getloadavg()[0], 2), "backend": jax.default_backend()}
    print(f"{cfg.env_id}: {res['train_steps_per_s_median']:,} env steps/s end to end (median of "
          f"{args.chunks} chunks of {steps:,} steps; best {res['train_steps_per_s_best']:,}); rollout alone "
          f"{res['rollout_only_steps_per_s']:,}/s; compile {compile_s:.1f} s; load {res['load_avg_1min']}")
    print(json.dumps(res))
    return res


if __name__ == "__main__":
    main()
