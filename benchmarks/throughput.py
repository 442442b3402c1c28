"""Env throughput: the JAX batch vs the numpy/opencv twin, plus the adapters; and a soak run.

    JAX_PLATFORMS=cpu python benchmarks/throughput.py [--steps 64] [--devices 2] [--warm 320]
    JAX_PLATFORMS=cpu python benchmarks/throughput.py --soak 100000000

(a) env steps/s of ``AutoReset(FavbotEnv(), n)`` for n = 1024 and 4096, random actions (``random_actions``),
    the whole rollout inside ``jit`` + ``lax.scan``, uint8 frames, compile time apart; the
    batch is split over ``--devices`` host devices with ``shard_map`` (one per core); with
    ``--warm N`` also batch 4096 from a state N steps in (auto-resets in every step);
(b) the gymnasium VectorEnv and SB3 VecEnv (``benchmarks/adapter_throughput.py``);
(c) the numpy/opencv twin (numpy physics + opencv camera) as one env in a Python loop (best
    of three 1.5 s windows, as (a) is the best of three rollouts).
The last line is JSON: {"jax_steps_per_s", "reference_steps_per_s", "ratio", ...}.
``--soak N`` instead runs N steps with randomisation at its extremes and counts NaN/inf in
observations, rewards and state.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time


def _setup(devices: int) -> None:
    flag = f"--xla_force_host_platform_device_count={devices}"
    if flag not in os.environ.get("XLA_FLAGS", ""):
        os.environ["XLA_FLAGS"] = (os.environ.get("XLA_FLAGS", "") + " " + flag).strip()


def constant_frame_env(env_cfg):
    """A ``FavbotEnv`` whose every observation is a constant frame plus the step count (so that
    it is not folded away): the step without the camera. Every revision's ``AutoReset`` calls
    ``observe``, so this works on older trees too (``throughput_vs_revision.py --no-camera``)."""
    import jax.numpy as jnp

    from favbot_rl.envs.core import FavbotEnv

    class ConstantFrame(FavbotEnv):
        def observe(self, sim):
            return jnp.zeros(self.observation_size, self.observation_dtype) + sim.steps.astype(self.observation_dtype)

    return ConstantFrame(env_cfg)


def random_actions(k, n: int, nvec):
    """Uniform random actions (n, len(nvec)) int32 from one step's raw key ``k`` (uint32 (2,)),
    by a murmur3-finaliser hash of (key, index), not ``jax.random``: the harness's draws then
    cost the same whatever the tree timed does with threefry (``favbot_rl/physics/xla_cpu.py`` changes
    its lowering on CPU), so a comparison of two trees times their env steps alone."""
    import jax.numpy as jnp
    import numpy as np

    c1, c2, golden = np.uint32(0x85EBCA6B), np.uint32(0xC2B2AE35), np.uint32(0x9E3779B9)

    def fmix(h):
        h = (h ^ (h >> 16)) * c1
        h = (h ^ (h >> 13)) * c2
        return h ^ (h >> 16)

    word = fmix(k[0] ^ (k[1] * golden))
    idx = jnp.arange(n * len(nvec), dtype=jnp.uint32).reshape(n, len(nvec))
    u = (fmix(fmix(idx * c1 + word) ^ k[1]) >> 8).astype(jnp.float32) * np.float32(2.0 ** -24)
    top = jnp.asarray(nvec, jnp.int32)
    return jnp.minimum((u * top.astype(jnp.float32)).astype(jnp.int32), top - 1)


def make_rollout(env_cfg, n: int, steps: int, devices: int, check_finite: bool = False, warm: int = 0,
                 camera: bool = True):
    """Jitted (key) -> (done count, obs checksum, nonfinite count) over a sharded batch.

    ``warm > 0``: the rollout starts from the state after ``warm`` untimed steps (drawn
    once, from key 0), so episodes are out of step and auto-resets happen all along, as in
    a long training run; from a fresh reset the first time-outs come after ~65 steps.
    ``camera=False``: the step without the camera (``constant_frame_env``).
    """
    import jax
    import jax.numpy as jnp
    from jax.sharding import Mesh
    from jax.sharding import PartitionSpec as P

    from favbot_rl.envs.core import FavbotEnv
    from favbot_rl.envs.wrappers import AutoReset

    local = n // devices
    env = AutoReset(FavbotEnv(env_cfg) if camera else constant_frame_env(env_cfg), local)
    nvec = env.env.action_nvec

    def nonfinite(tree):
        leaves = [x for x in jax.tree_util.tree_leaves(tree) if jnp.issubdtype(x.dtype, jnp.floating)]
        return sum(jnp.sum(~jnp.isfinite(x)) for x in leaves)

    def scan(state, key, length):
        def body(carry, k):
            state, bad = carry
            a = random_actions(k, local, nvec)
            a = a[:, 0] if len(nvec) == 1 else a
            state = env.step(state, a)
            if check_finite:
                bad = bad + nonfinite((state.reward, state.pipeline_state, state.metrics))
            return (state, bad), state.done.sum()
        return jax.lax.scan(body, (state, jnp.int32(0)), jax.random.split(key, length))

    def local_key(key):
        return jax.random.fold_in(key[0], jax.lax.axis_index("b"))

    def roll_local(key):
        key = local_key(key)
        (state, bad), done = scan(env.reset(key), key, steps)
        return done.sum()[None], state.obs.astype(jnp.uint32).sum()[None], bad[None]

    def warm_local(key):
        key = local_key(key)
        (state, _), _ = scan(env.reset(key), key, warm)
        return state

    def roll_from_local(state, key):
        (state, bad), done = scan(state, local_key(key), steps)
        return done.sum()[None], state.obs.astype(jnp.uint32).sum()[None], bad[None]

    mesh = Mesh(jax.devices()[:devices], ("b",))

    def shard(f, n_in):
        return jax.shard_map(f, mesh=mesh, in_specs=(P("b"),) * n_in, out_specs=P("b"), check_vma=False)

    def keys(key):
        return jnp.stack([key] * devices)

    if not warm:
        sharded = shard(roll_local, 1)
        return jax.jit(lambda key: sharded(keys(key)))
    state = jax.jit(lambda key: shard(warm_local, 1)(keys(key)))(jax.random.PRNGKey(0))
    roll_from = jax.jit(lambda state, key: shard(roll_from_local, 2)(state, keys(key)))
    return lambda key: roll_from(state, key)


def jax_rate(env_cfg, n: int, steps: int, devices: int, warm: int = 0) -> tuple[float, float]:
    import jax
    roll = make_rollout(env_cfg, n, steps, devices, warm=warm)
    t0 = time.perf_counter()
    jax.block_until_ready(roll(jax.random.PRNGKey(0)))
    compile_s = time.perf_counter() - t0
    best = 0.0
    for seed in (1, 2, 3):
        t0 = time.perf_counter()
        jax.block_until_ready(roll(jax.random.PRNGKey(seed)))
        best = max(best, n * steps / (time.perf_counter() - t0))
    return best, compile_s


def reference_rate(seconds: float = 1.5, windows: int = 3) -> float:
    """The numpy/opencv twin as one env in a Python loop: physics + camera per step; the best of
    ``windows`` windows of ``seconds``, as the JAX side is the best of three rollouts (this
    machine's noise slows a window, it never speeds one up: one 3 s mean varied 800-1230
    steps/s between runs)."""
    import numpy as np

    from favbot_rl.camera import twin as camera_ref
    from favbot_rl.envs.core import FavbotEnv
    from favbot_rl.physics import model_np

    env = FavbotEnv()
    p = model_np.to_numpy(env.nominal)
    cam = env.default_params.camera
    rng = np.random.default_rng(0)
    pose, ns = np.zeros(3), (0.0, np.zeros(3), np.zeros(3), 0.0)
    target = np.array([40.0, 5.0, np.pi])
    k = env.static.kick_slots
    best, total = 0.0, 0
    for _ in range(windows):
        steps, t0 = 0, time.perf_counter()
        while time.perf_counter() - t0 < seconds:
            freq = int(rng.integers(1, 101))
            pose, ns, _ = model_np.integrate(pose, ns, [freq], [1.0], [True], p, rng.standard_normal((1, 4)),
                                             rng.exponential(size=(1, k)), rng.standard_normal((1, k)),
                                             rng.standard_normal((1, 6)))
            ns = (ns[0], ns[1], ns[2], ns[3] + 3.59)                  # the vision pause
            camera_ref.render_np(pose, target, cam, np.uint32(total + steps), env.cam_static)
            steps += 1
        total += steps
        best = max(best, steps / (time.perf_counter() - t0))
    return best


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--steps", type=int, default=64, help="scan length per rollout")
    ap.add_argument("--devices", type=int, default=2, help="host devices (cores) to shard over")
    ap.add_argument("--soak", type=int, default=0, help="run this many steps at extreme randomisation")
    ap.add_argument("--skip-adapters", action="store_true")
    ap.add_argument("--warm", type=int, default=0,
                    help="also time batch 4096 from the state after this many steps (episodes out of step)")
    args = ap.parse_args(argv)
    _setup(args.devices)
    from favbot_rl.envs.config import EnvConfig, ScenarioConfig

    if args.soak:
        extreme = EnvConfig(scenario=ScenarioConfig(robot_randomization=3.0, brightness_jitter=0.3,
                                                    contrast_jitter=0.5, distance_cm=(5.0, 150.0),
                                                    bearing_deg=(-180.0, 180.0)),
                            max_time_s=120.0)
        import jax
        n, steps = 4096, 256
        roll = make_rollout(extreme, n, steps, args.devices, check_finite=True)
        chunks = max(1, args.soak // (n * steps))
        bad, done, t0 = 0, 0, time.perf_counter()
        for c in range(chunks):
            d, _, b = jax.device_get(roll(jax.random.PRNGKey(1000 + c)))
            bad += int(b.sum())
            done += int(d.sum())
        out = {"soak_steps": chunks * n * steps, "episodes_finished": done, "nonfinite": bad,
               "seconds": round(time.perf_counter() - t0, 1)}
        print(json.dumps(out))
        return out

    res = {}
    for n in (1024, 4096):
        rate, comp = jax_rate(EnvConfig(), n, args.steps, args.devices)
        res[n] = rate
        print(f"jax batch {n:5d} on {args.devices} device(s): {rate:,.0f} env-steps/s (compile {comp:.1f} s)")
    if args.warm:
        rate, comp = jax_rate(EnvConfig(), 4096, args.steps, args.devices, warm=args.warm)
        res["warm"] = rate
        print(f"jax batch  4096 on {args.devices} device(s), after {args.warm} warm-up steps: "
              f"{rate:,.0f} env-steps/s (compile {comp:.1f} s)")
    ref = reference_rate()
    print(f"numpy/opencv twin, single env, python loop: {ref:,.1f} env-steps/s")
    adapters = {}
    if not args.skip_adapters:
        sys.path.insert(0, os.path.dirname(__file__))
        import adapter_throughput
        adapters = adapter_throughput.main(["--num-envs", "1024", "--steps", "20", "--windows", "3"])
    best = max(res[1024], res[4096])
    out = {"jax_steps_per_s": round(best), "reference_steps_per_s": round(ref, 1),
           "ratio": round(best / ref, 1), "jax_1024": round(res[1024]), "jax_4096": round(res[4096]),
           "devices": args.devices, **({"jax_4096_warm": round(res["warm"]), "warm_steps": args.warm}
                                       if args.warm else {}),
           **{k: v for k, v in adapters.items() if k.endswith("steps_per_s")}}
    print(json.dumps(out))
    return out


if __name__ == "__main__":
    main()
