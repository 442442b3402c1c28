"""Wall time until the JAX PPO policy first beats the paper's Set 1 (issue 5's criterion).

    python benchmarks/time_to_beat.py [--config static_duration_fast] [--seed 0] [--updates 120]
                                      [--val-episodes 300] [--test-episodes 1000] [--out DIR]

1. Trains ``--config`` (its recipe unchanged, learning-rate schedule included) and stops after
   ``--updates`` PPO updates (rounded up to a chunk), a checkpoint every jitted chunk
   (``updates_per_chunk`` updates), all kept; each metrics row carries ``perf/wall_s``, the
   training wall time so far (compile included).
2. Evaluates Set 1 (CNN + table) and each checkpoint in order on the same ``--val-episodes``
   validation episodes (seed ``--val-seed``, disjoint from the training seed and from the
   test seed) and stops at the first checkpoint with success >= Set 1's and a mean mission
   time at least 30 % shorter.
3. Confirms that checkpoint on ``--test-episodes`` held-out episodes (seed ``--test-seed``)
   against Set 1 on the same episodes.

The figure is the training wall time to that checkpoint; evaluation time is reported apart
(it is not training). A checkpoint is only every ``updates_per_chunk`` updates, so the time
is an upper bound at that resolution. Target (issue 5): < 15 min on the 2-core CPU. The
last line is JSON.
"""

from __future__ import annotations

import argparse
import json
import tempfile
import time
from pathlib import Path


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--config", default="static_duration_fast")
    ap.add_argument("--seed", type=int, default=0, help="training seed")
    ap.add_argument("--updates", type=int, default=120, help="PPO updates to train at most")
    ap.add_argument("--scenario", default="static")
    ap.add_argument("--val-episodes", type=int, default=300)
    ap.add_argument("--val-seed", type=int, default=5000)
    ap.add_argument("--test-episodes", type=int, default=1000)
    ap.add_argument("--test-seed", type=int, default=1000)
    ap.add_argument("--speedup", type=float, default=0.30, help="required mission-time reduction")
    ap.add_argument("--out", type=Path, default=None, help="run directory (default: a temp dir)")
    args = ap.parse_args(argv)

    from favbot_rl.agents import ppo
    from favbot_rl.agents.config import load_ppo_config, resolve_env_config
    from favbot_rl.analysis.evaluate import evaluate
    from favbot_rl.control.learned import load_policy, policy_controller
    from favbot_rl.envs.config import EnvConfig

    base = load_ppo_config(args.config)
    # the recipe unchanged (its total steps set the lr schedule); training stops early instead
    cfg = base.replace(seed=args.seed, checkpoint_every=1, keep_checkpoints=base.num_updates)
    chunks = -(-min(args.updates, cfg.num_updates) // cfg.updates_per_chunk)
    env_cfg = resolve_env_config(cfg)
    out = args.out or Path(tempfile.mkdtemp(prefix="time_to_beat_"))
    from favbot_rl.config import save
    out.mkdir(parents=True, exist_ok=True)
    save(cfg, out / "config.yaml")
    save(env_cfg, out / "env_config.yaml")
    print(f"training {args.config} seed {args.seed}: the first {chunks * cfg.updates_per_chunk} of its "
          f"{cfg.num_updates} updates x {cfg.batch_size} env steps, a checkpoint every "
          f"{cfg.updates_per_chunk} updates -> {out}", flush=True)
    t0 = time.perf_counter()
    _, rows = ppo.train_loop(cfg, env_cfg, out, progress=False, max_chunks=chunks)
    train_s = time.perf_counter() - t0
    wall = {r["update"]: r["perf/wall_s"] for r in rows}

    def metrics(m):
        return {"success_rate": m["success_rate"]["mean"], "mission_time_s": m["mission_time_s"]["mean"]}

    def beats(p, s):
        return (p["success_rate"] >= s["success_rate"] and p["mission_time_s"] is not None
                and p["mission_time_s"] <= (1.0 - args.speedup) * s["mission_time_s"])

    t_eval = time.perf_counter()
    set1_val = metrics(evaluate("table", "set1", args.val_episodes, args.val_seed, args.scenario,
                                EnvConfig()))
    print(f"Set 1 on {args.val_episodes} validation episodes: {set1_val}", flush=True)
    ckpts = sorted((out / "checkpoints").glob("ckpt_*.npz"))
    ctrl, pol = policy_controller(ckpts[-1])
    first, checked = None, []
    for c in ckpts:
        update = int(c.stem.split("_")[1])
        m = metrics(evaluate(ctrl._replace(params=load_policy(c).params), "set1", args.val_episodes,
                             args.val_seed, args.scenario, pol.env_cfg))
        checked.append({"update": update, "train_wall_s": wall[update], **m})
        print(f"  update {update:4d}  train wall {wall[update]:6.1f} s  success {m['success_rate']:.3f}  "
              f"mission {m['mission_time_s'] or float('nan'):.1f} s", flush=True)
        if beats(m, set1_val):
            first = c
            break
    result = {"config": args.config, "seed": args.seed, "batch_size": cfg.batch_size,
              "train_steps_per_s_median": sorted(r["perf/steps_per_s"] for r in rows)[len(rows) // 2],
              "train_wall_s_total": train_s, "set1_val": set1_val, "checked": checked}
    if first is None:
        result.update(time_to_beat_s=None, beat=False)
    else:
        update = checked[-1]["update"]
        pol_test = metrics(evaluate(ctrl._replace(params=load_policy(first).params), "set1",
                                    args.test_episodes, args.test_seed, args.scenario, pol.env_cfg))
        set1_test = metrics(evaluate("table", "set1", args.test_episodes, args.test_seed,
                                     args.scenario, EnvConfig()))
        result.update(beat=True, time_to_beat_s=wall[update], update=update,
                      env_steps=update * cfg.batch_size, policy_test=pol_test, set1_test=set1_test,
                      beats_on_test=beats(pol_test, set1_test))
        print(f"first beats Set 1 at update {update} ({update * cfg.batch_size:,} env steps) after "
              f"{wall[update]:.1f} s of training; held-out {args.test_episodes} episodes: policy "
              f"{pol_test}, Set 1 {set1_test}", flush=True)
    result["eval_wall_s"] = time.perf_counter() - t_eval
    print(json.dumps(result))
    return result


if __name__ == "__main__":
    main()
