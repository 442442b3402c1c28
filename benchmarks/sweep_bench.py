"""Time the full 100-frequency sweep (16 trials) and batched twist evaluation vs the numpy twin.

    JAX_PLATFORMS=cpu python benchmarks/sweep_bench.py

Last line is JSON. Compile time is reported apart from run time.
"""

import json
import time

import jax
import jax.numpy as jnp

from favbot_rl.analysis.characterise import SweepSettings, make_sweep_fn
from favbot_rl.physics import model, model_np
from favbot_rl.physics.params import load_robot


def main(trials: int = 16) -> dict:
    cfg = load_robot()
    params = cfg.params()
    sweep = make_sweep_fn(SweepSettings(), trials)
    t0 = time.perf_counter()
    jax.block_until_ready(sweep(jax.random.PRNGKey(0), params))
    first = time.perf_counter() - t0
    runs = []
    for seed in (1, 2, 3):
        t0 = time.perf_counter()
        jax.block_until_ready(sweep(jax.random.PRNGKey(seed), params))
        runs.append(time.perf_counter() - t0)
    sweep_s = min(runs)
    print(f"sweep {trials} trials x 100 freqs x 200 frames: compile+first {first:.2f} s, run {sweep_s:.3f} s")

    # batched twist: 100 frequencies x 256 perturbed robots, JAX vs the numpy twin
    from favbot_rl.physics import dynamics
    robots = jax.vmap(lambda k: dynamics.perturb(k, params))(jax.random.split(jax.random.PRNGKey(0), 256))
    freqs = jnp.arange(1, 101, dtype=jnp.float32)
    batched = jax.jit(jax.vmap(lambda p: jax.vmap(lambda f: model.twist(f, p))(freqs)))
    jax.block_until_ready(batched(robots))
    t0 = time.perf_counter()
    for _ in range(5):
        jax.block_until_ready(batched(robots))
    jax_rate = 5 * 256 * 100 / (time.perf_counter() - t0)
    pn = model_np.to_numpy(params)
    t0 = time.perf_counter()
    n_ref = 0
    while time.perf_counter() - t0 < 1.0:
        for f in range(1, 101):
            model_np.twist(f, pn)
        n_ref += 100
    ref_rate = n_ref / (time.perf_counter() - t0)
    print(f"twist evaluations/s: jax batched {jax_rate:,.0f}, numpy twin {ref_rate:,.0f}")
    out = {"sweep_compile_s": round(first - sweep_s, 2), "sweep_run_s": round(sweep_s, 3),
           "twist_jax_per_s": round(jax_rate), "twist_numpy_per_s": round(ref_rate),
           "ratio": round(jax_rate / ref_rate, 1)}
    print(json.dumps(out))
    return out


if __name__ == "__main__":
    main()
