"""End-to-end training throughput of the RECURRENT JAX PPO, and its ratio to the memoryless one.

    python benchmarks/train_throughput_recurrent.py [--config adaptive_duration]
        [--baseline randomised_duration] [--chunks 3] [--updates-per-chunk 2] [--num-envs N]

Times jitted chunks of ``ppo.make_trainer(cfg, env_cfg).run_chunk`` (rollout + GAE + epochs x
minibatches, all in one ``jit``) for the recurrent config and, in the same process on the
same machine, for the memoryless baseline (same env, randomisation and sizes; by default
``randomised_duration``, which differs from ``adaptive_duration`` only by ``recurrent``).
Compile reported apart; the median of ``--chunks`` timed chunks (robust to other jobs on a
shared machine), best too; the two trainers alternate chunk by chunk so that a change in the
machine's load hits both. Issue 14's target: >= 5,000 env steps/s on the 2-core CPU. The last
line is JSON.
"""

from __future__ import annotations

import argparse
import json
import os
import time


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--config", default="adaptive_duration")
    ap.add_argument("--baseline", default="randomised_duration")
    ap.add_argument("--chunks", type=int, default=3)
    ap.add_argument("--updates-per-chunk", type=int, default=2)
    ap.add_argument("--num-envs", type=int, default=None)
    args = ap.parse_args(argv)
    if args.chunks < 1 or args.updates_per_chunk < 1:
        ap.error(f"--chunks and --updates-per-chunk must be >= 1, got {args.chunks}, {args.updates_per_chunk}")

    import jax
    import jax.numpy as jnp

    from favbot_rl.agents import ppo
    from favbot_rl.agents.config import load_ppo_config, resolve_env_config

    over = {"updates_per_chunk": args.updates_per_chunk}
    if args.num_envs is not None:
        over["num_envs"] = args.num_envs
    cfgs = {"recurrent": load_ppo_config(args.config, **over),
            "memoryless": load_ppo_config(args.baseline, **over)}
    if not cfgs["recurrent"].recurrent or cfgs["memoryless"].recurrent:
        ap.error(f"--config {args.config!r} must be recurrent and --baseline {args.baseline!r} memoryless")
    limit = jnp.int32(10 ** 9)
    runs = {}
    for name, cfg in cfgs.items():
        trainer = ppo.make_trainer(cfg, resolve_env_config(cfg))
        runner = trainer.init(jax.random.PRNGKey(0))
        t0 = time.perf_counter()
        chunk = trainer.run_chunk.lower(runner, limit).compile()
        runs[name] = {"cfg": cfg, "chunk": chunk, "runner": runner, "compile_s": time.perf_counter() - t0,
                      "times": []}
    for _ in range(args.chunks):      # alternate: the same load for both
        for run in runs.values():
            t0 = time.perf_counter()
            run["runner"], m = run["chunk"](run["runner"], limit)
            jax.block_until_ready(m)
            run["times"].append(time.perf_counter() - t0)
    res = {"cpus": os.cpu_count(), "load_avg_1min": round(os.getloadavg()[0], 2), "backend": jax.default_backend()}
    for name, run in runs.items():
        cfg, times = run["cfg"], sorted(run["times"])
        steps = cfg.updates_per_chunk * cfg.batch_size
        res[name] = {"config": args.config if name == "recurrent" else args.baseline, "env_id": cfg.env_id,
                     "num_envs": cfg.num_envs, "num_steps": cfg.num_steps, "epochs": cfg.epochs,
                     "minibatches": cfg.minibatches, "gru_size": cfg.gru_size if cfg.recurrent else None,
                     "compile_s": round(run["compile_s"], 1),
                     "steps_per_s_median": round(steps / times[len(times) // 2]),
                     "steps_per_s_best": round(steps / times[0])}
    rec, mem = res["recurrent"], res["memoryless"]
    res["ratio_recurrent_to_memoryless"] = round(rec["steps_per_s_median"] / mem["steps_per_s_median"], 3)
    res["target_steps_per_s"] = 5000
    print(f"recurrent ({args.config}, GRU {rec['gru_size']}): {rec['steps_per_s_median']:,} env steps/s end "
          f"to end (median of {args.chunks} chunks; best {rec['steps_per_s_best']:,}); memoryless "
          f"({args.baseline}): {mem['steps_per_s_median']:,}/s; ratio {res['ratio_recurrent_to_memoryless']}; "
          f"target 5,000/s {'met' if rec['steps_per_s_median'] >= 5000 else 'NOT met'}; "
          f"load {res['load_avg_1min']} on {res['cpus']} CPUs")
    print(json.dumps(res))
    return res


if __name__ == "__main__":
    main()
