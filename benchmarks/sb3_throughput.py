"""End-to-end SB3 PPO training throughput: env steps per second including the PPO update.

    python benchmarks/sb3_throughput.py [--config ppo_sb3] [--num-envs 16 32 64] [--seconds 30]
                                        [--env favbot/FAVbot-v0] [--threads 1]

For each ``--num-envs``: SB3 PPO (CnnPolicy + SmallImageCNN, ``favbot_rl.agents.sb3_train``) on
``VecMonitor(FavbotSB3VecEnv)``; one update to compile the env kernels (reported apart),
one timed update to size the run, then ``model.learn`` for about ``--seconds`` (whole
updates: rollout + GAE + n_epochs x minibatches) timed as env steps / wall seconds. The
rollout alone (policy forward + env step, no update) is timed too for the split. The last
line is JSON.
"""

from __future__ import annotations

import argparse
import json
import math
import time


def bench(cfg, seconds: float) -> dict:
    from favbot_rl.agents import sb3_train

    venv = sb3_train.make_venv(cfg)
    model = sb3_train.make_model(cfg, venv)
    per_update = cfg.num_envs * cfg.n_steps
    t0 = time.perf_counter()
    model.learn(per_update, reset_num_timesteps=False)          # compile + first update
    compile_s = time.perf_counter() - t0
    t0 = time.perf_counter()
    model.learn(per_update, reset_num_timesteps=False)
    one = time.perf_counter() - t0
    updates = max(1, math.ceil(seconds / one))
    start = model.num_timesteps
    t0 = time.perf_counter()
    model.learn(updates * per_update, reset_num_timesteps=False)
    dt = time.perf_counter() - t0
    steps = model.num_timesteps - start
    # rollout only: collect_rollouts without train()
    from stable_baselines3.common.callbacks import BaseCallback

    class Nop(BaseCallback):
        def _on_step(self):
            return True
    cb = Nop()
    cb.init_callback(model)
    t1 = time.perf_counter()
    model.collect_rollouts(model.env, cb, model.rollout_buffer, n_rollout_steps=cfg.n_steps)
    roll = time.perf_counter() - t1
    venv.close()
    return dict(num_envs=cfg.num_envs, n_steps=cfg.n_steps, n_epochs=cfg.n_epochs, batch_size=cfg.batch_size,
                updates=updates, env_steps=steps, wall_s=round(dt, 2), env_steps_per_s=round(steps / dt, 1),
                rollout_only_steps_per_s=round(per_update / roll, 1), first_update_incl_compile_s=round(compile_s, 1))


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--config", default="ppo_sb3")
    ap.add_argument("--env", default=None)
    ap.add_argument("--num-envs", type=int, nargs="+", default=[16, 32, 64])
    ap.add_argument("--seconds", type=float, default=30.0)
    ap.add_argument("--threads", type=int, default=1, help="torch threads (<= 2 on the 2-core machine)")
    args = ap.parse_args(argv)

    import os

    import torch

    from favbot_rl.agents.sb3_train import load_sb3_config

    torch.set_num_threads(args.threads)
    base = load_sb3_config(args.config, **({"env_id": args.env} if args.env else {}))
    rows = []
    for n in args.num_envs:
        cfg = base.replace(num_envs=n, batch_size=min(base.batch_size, n * base.n_steps))
        row = bench(cfg, args.seconds)
        rows.append(row)
        print(f"{cfg.env_id} {n:3d} envs x {cfg.n_steps} steps, {cfg.n_epochs} epochs, minibatch "
              f"{cfg.batch_size}: {row['env_steps_per_s']:,.0f} env steps/s end to end "
              f"({row['env_steps']:,} steps in {row['wall_s']} s; rollout only "
              f"{row['rollout_only_steps_per_s']:,.0f}/s; compile+first update {row['first_update_incl_compile_s']} s)",
              flush=True)
    result = dict(benchmark="sb3_ppo_train_throughput", config=args.config, env_id=base.env_id,
                  torch_threads=args.threads, cpus=os.cpu_count(), rows=rows)
    print(json.dumps(result))
    return result


if __name__ == "__main__":
    main()
