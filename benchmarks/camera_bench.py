"""Frames per second of the camera renderer: jitted+vmapped JAX vs the numpy/OpenCV twin.

    JAX_PLATFORMS=cpu python benchmarks/camera_bench.py [--batches 1024 4096] [--devices 2] [--reference]

Poses are random with the star in view (5-80 cm, within +-25 deg); every call gets new
seeds so the noise is really computed. Compile time is reported apart. Throughput is the
best of short timing windows (robust to other jobs on a shared machine), by wall clock
and by this process's CPU time. ``--devices N`` splits each batch over N host-CPU
devices (XLA runs one frame batch on one core; this is how to use several cores). The
last line is JSON: {"jax_frames_per_s": best wall-clock rate over the batch sizes,
"reference_frames_per_s": ..., "ratio": ...} (+ "speedup_vs_render_reference" per batch with
``--reference``: the renderer before the issue-3 speed-up, timed in interleaved windows).
"""

from __future__ import annotations

import argparse
import functools
import json
import os
import time


def scenes(n: int, seed: int = 0):
    """n random (pose, target) pairs, star in view, card facing the robot +-57 deg."""
    import numpy as np

    rng = np.random.default_rng(seed)
    th = rng.uniform(-np.pi, np.pi, n)
    dist, bear = rng.uniform(5, 80, n), rng.uniform(-0.45, 0.45, n)
    xy = rng.uniform(-30, 30, (n, 2))
    poses = np.stack([xy[:, 0], xy[:, 1], th], -1)
    targets = np.stack([xy[:, 0] + dist * np.cos(th + bear), xy[:, 1] + dist * np.sin(th + bear),
                        th + np.pi + rng.uniform(-1.0, 1.0, n)], -1)
    return poses.astype(np.float32), targets.astype(np.float32)


def _render_fn(name: str):
    if name == "reference":  # the renderer before the issue-3 speed-up, frozen
        import sys
        sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
        from render_reference import render_reference
        return render_reference
    from favbot_rl import camera
    return camera.render


def bench_jax(params, static, batch: int, seconds: float, devices: int, names=("render",)):
    """Best frames/s (wall, CPU) of each renderer in ``names``, timing windows interleaved
    (robust to other jobs: the ratio compares windows taken at the same time)."""
    import jax
    import jax.numpy as jnp
    from jax.sharding import Mesh, NamedSharding, PartitionSpec

    poses, targets = (jnp.asarray(a) for a in scenes(batch))
    seeds = jnp.arange(batch, dtype=jnp.uint32)
    fns = {}
    for name in names:
        fn = jax.vmap(functools.partial(_render_fn(name), static=static), in_axes=(0, 0, None, 0))
        if devices > 1:
            mesh = Mesh(jax.devices()[:devices], ("env",))
            shard = NamedSharding(mesh, PartitionSpec("env"))
            poses, targets, seeds = (jax.device_put(a, shard) for a in (poses, targets, seeds))
            fns[name] = jax.jit(fn, out_shardings=shard)
        else:
            fns[name] = jax.jit(fn)
    compile_s = {}
    for name, fn in fns.items():
        t0 = time.perf_counter()
        fn(poses, targets, params, seeds).block_until_ready()
        compile_s[name] = time.perf_counter() - t0
    best_wall = dict.fromkeys(fns, 0.0)
    best_cpu = dict.fromkeys(fns, 0.0)
    calls, reps, t_end = 0, max(1, 8192 // batch), time.perf_counter() + seconds * len(fns)
    while time.perf_counter() < t_end or calls < 3:
        for name, fn in fns.items():
            w0, c0 = time.perf_counter(), time.process_time()
            for i in range(reps):
                out = fn(poses, targets, params, seeds + jnp.uint32(batch * (calls * reps + i)))
            out.block_until_ready()
            frames = reps * batch
            best_wall[name] = max(best_wall[name], frames / (time.perf_counter() - w0))
            best_cpu[name] = max(best_cpu[name], frames / max(time.process_time() - c0, 1e-9))
        calls += 1
    return compile_s, best_wall, best_cpu


def bench_ref(params, static, frames: int) -> float:
    from favbot_rl.camera import twin as camera_ref

    poses, targets = scenes(frames)
    t0 = time.perf_counter()
    for i in range(frames):
        camera_ref.render_np(poses[i], targets[i], params, i, static)
    return frames / (time.perf_counter() - t0)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--batches", type=int, nargs="+", default=[1024, 4096])
    parser.add_argument("--seconds", type=float, default=2.0, help="timing per batch size")
    parser.add_argument("--devices", type=int, default=1, help="host-CPU devices to shard over")
    parser.add_argument("--ref-frames", type=int, default=200)
    parser.add_argument("--config", default="default", help="camera config name or YAML path")
    parser.add_argument("--reference", action="store_true",
                        help="also time the frozen reference renderer (benchmarks/render_reference.py)"
                             " in interleaved windows and print the speed-up")
    args = parser.parse_args()
    if args.devices > 1:  # must be set before JAX starts
        flag = f"--xla_force_host_platform_device_count={args.devices}"
        os.environ["XLA_FLAGS"] = (os.environ.get("XLA_FLAGS", "") + " " + flag).strip()

    import jax

    from favbot_rl import camera
    from favbot_rl.config import load

    cfg = load(camera.CameraConfig, args.config, "camera")
    params, static = cfg.params(), cfg.static()
    print(f"jax {jax.__version__} on {jax.devices()[0].platform} ({len(jax.devices())} devices), "
          f"{os.cpu_count()} CPUs, XLA_FLAGS={os.environ.get('XLA_FLAGS', '')!r}, {static}")
    names = ("render", "reference") if args.reference else ("render",)
    best, speedup = 0.0, {}
    for batch in args.batches:
        compile_s, wall, cpu = bench_jax(params, static, batch, args.seconds, args.devices, names)
        best = max(best, wall["render"])
        for name in names:
            print(f"jax  {name:9s} batch {batch:5d}: compile {compile_s[name]:.2f} s, "
                  f"{wall[name]:,.0f} frames/s "
                  f"wall ({1e6 / wall[name]:.2f} us/frame), {cpu[name]:,.0f} frames per CPU-second")
        if args.reference:
            speedup[batch] = round(wall["render"] / wall["reference"], 2)
            print(f"     speed-up over the reference at batch {batch}: {speedup[batch]:.2f}x wall, "
                  f"{cpu['render'] / cpu['reference']:.2f}x CPU")
    ref = bench_ref(params, static, args.ref_frames)
    print(f"numpy/opencv twin, python loop: {ref:,.0f} frames/s")
    out = {"jax_frames_per_s": round(best), "reference_frames_per_s": round(ref),
           "ratio": round(best / ref, 1)}
    if speedup:
        out["speedup_vs_render_reference"] = speedup
    print(json.dumps(out))


if __name__ == "__main__":
    main()
