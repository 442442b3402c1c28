"""Env steps per second through the gymnasium VectorEnv and the SB3 VecEnv (random actions).

    python benchmarks/adapter_throughput.py [--num-envs 1024] [--steps 20] [--windows 3]
                                            [--env-id favbot/FAVbot-v0]

Measures, for one batch size, with compile time reported apart and the best of
``--windows`` timing windows of ``--steps`` steps (robust to other jobs on a shared
machine):

- ``jax_loop``: the SB3 adapter's jitted batched ``AutoReset`` step in a Python loop, no
  host transfer, no validation, no info dicts (what the adapters add their overhead to);
- ``gym_vector``: ``gymnasium.make_vec(..., vectorization_mode="vector_entry_point")``,
  JAX arrays out (synchronised at the end of each window). Its NEXT_STEP kernel renders
  one frame per env and step; SB3's ``AutoReset(terminal_obs=True)`` renders two (the
  terminal frame of every env, done or not), hence the gap;
- ``gym_vector_numpy``: the same with ``to_numpy=True`` (one host transfer per step);
- ``sb3_vec``: ``FavbotSB3VecEnv`` (numpy out, a list of per-env info dicts, terminal frames);
- ``sb3_vec_no_info``: the same with ``info_keys=()`` (only the SB3-required infos).

Actions are drawn on the host with numpy beforehand (as a policy's would arrive) and
pass the adapters' host-side validation. The last line is JSON with steps/s of each.
"""

from __future__ import annotations

import argparse
import json
import time


def random_actions(space, steps: int, num_envs: int, rng):
    """(steps, num_envs, *space.shape) ints of a Discrete or MultiDiscrete ``space``."""
    from gymnasium import spaces

    if isinstance(space, spaces.Discrete):
        return rng.integers(space.start, space.start + space.n, (steps, num_envs))
    return rng.integers(space.start, space.start + space.nvec, (steps, num_envs, len(space.nvec)))


def best_rate(step, n_steps: int, num_envs: int, windows: int, sync=lambda: None) -> float:
    best = float("inf")
    for _ in range(windows):
        t = time.perf_counter()
        for i in range(n_steps):
            step(i)
        sync()
        best = min(best, time.perf_counter() - t)
    return n_steps * num_envs / best


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--num-envs", type=int, default=1024)
    ap.add_argument("--steps", type=int, default=20, help="steps per timing window")
    ap.add_argument("--windows", type=int, default=3)
    ap.add_argument("--env-id", default="favbot/FAVbot-v0")
    args = ap.parse_args(argv)

    import gymnasium as gym
    import jax
    import numpy as np

    from favbot_rl.envs.adapters.sb3_vec_env import make_sb3_vec_env
    from favbot_rl.envs.registration import register_envs

    register_envs()
    n = args.num_envs
    rng = np.random.default_rng(0)
    results, compile_s = {}, {}

    def timed_first(fn):
        t = time.perf_counter()
        jax.block_until_ready(fn())
        return time.perf_counter() - t

    # ---- gymnasium VectorEnv (JAX arrays out), then to_numpy
    for name, kw in (("gym_vector", {}), ("gym_vector_numpy", {"to_numpy": True})):
        venv = gym.make_vec(args.env_id, num_envs=n, vectorization_mode="vector_entry_point", **kw)
        acts = random_actions(venv.single_action_space, args.steps, n, rng)
        c = timed_first(lambda: venv.reset(seed=0)[0])
        c += timed_first(lambda: venv.step(acts[0])[0])
        out = {}

        def step(i, venv=venv, acts=acts, out=out):
            out["obs"] = venv.step(acts[i])[0]
        results[name] = best_rate(step, args.steps, n, args.windows, lambda: jax.block_until_ready(out["obs"]))
        compile_s[name] = round(c, 2)
        venv.close()

    # ---- SB3 VecEnv, with and without the per-env metric infos
    for name, kw in (("sb3_vec", {}), ("sb3_vec_no_info", {"info_keys": ()})):
        venv = make_sb3_vec_env(args.env_id, n, seed=0, **kw)
        acts = random_actions(venv.action_space, args.steps, n, rng)
        c = timed_first(venv.reset) + timed_first(lambda: venv.step(acts[0])[0])
        results[name] = best_rate(lambda i, venv=venv, acts=acts: venv.step(acts[i]), args.steps, n, args.windows)
        compile_s.setdefault("sb3_vec", round(c, 2))
        kernels = venv.kernels
        venv.close()

    # ---- the jitted AutoReset step the SB3 adapter calls (compiled there), without the
    #      host transfer, the info dicts and the action checks
    auto_step = kernels.same_step
    state, _ = kernels.reset(jax.random.PRNGKey(0))
    acts_dev = jax.device_put(acts.astype(np.int32))
    box = {"s": state}
    jax.block_until_ready(auto_step(state, acts_dev[0]))

    def raw(i):
        box["s"] = auto_step(box["s"], acts_dev[i])[0]
    results["jax_loop"] = best_rate(raw, args.steps, n, args.windows, lambda: jax.block_until_ready(box["s"]))

    summary = {f"{k}_steps_per_s": round(v) for k, v in results.items()}
    summary.update(num_envs=n, env_id=args.env_id, compile_s=compile_s,
                   sb3_over_jax_loop=round(results["sb3_vec"] / results["jax_loop"], 3))
    for k, v in results.items():
        print(f"{k:>18}: {v:12,.0f} env-steps/s")
    print(json.dumps(summary))
    return summary


if __name__ == "__main__":
    main()
