"""Vision benchmarks: synthetic generation images/s, LeNet training time per epoch at the
paper's 100k setting, and batched JAX inference frames/s (fused vs XLA conv, torch for
reference).

    python benchmarks/vision_bench.py [--images 100000] [--train-epochs 1] [--threads 1 2]
                                      [--skip generation|training|inference] [--out FILE.json]

The machine is shared: numbers are wall-clock and include other load (the 1-minute load
average is recorded next to them).
"""

from __future__ import annotations

import argparse
import os
import time


def _timeit(fn, repeat: int) -> float:
    fn()                                  # warm-up / compile
    best = float("inf")
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t)
    return best


def bench_generation(n: int) -> dict:
    from favbot_rl.vision import synth

    out = {}
    for workers in (1, 2):
        t = time.perf_counter()
        synth.generate(n, seed=0, workers=workers)
        dt = time.perf_counter() - t
        out[f"workers_{workers}"] = {"images": n, "seconds": dt, "images_per_s": n / dt}
    return out


def bench_training(n: int, epochs: int, threads_list=(1, 2)) -> dict:
    import torch

    from favbot_rl.vision import cnn, synth

    x, y = synth.generate(n, seed=0)
    k = int(n * 0.9)
    out = {}
    for threads in threads_list:
        for bf16 in (True, False):
            _, hist = cnn.train(x[:k], y[:k], epochs=epochs, seed=0, bf16=bf16, threads=threads)
            out[f"threads_{threads}_{'bf16' if bf16 else 'fp32'}"] = {
                "train_images": k, "epochs": epochs,
                "seconds_per_epoch": hist["train_seconds"] / epochs,
                "ms_per_step": 1e3 * hist["train_seconds"] / (epochs * -(-k // 64))}
    torch.set_num_threads(1)
    return out


def bench_inference(batches=(1, 64, 1024, 8192)) -> dict:
    import jax
    import jax.numpy as jnp
    import numpy as np
    import torch

    from favbot_rl.vision import cnn, cnn_jax

    model = cnn.load_shipped()
    params = cnn_jax.params_from_torch(model)
    out = {}
    rng = np.random.default_rng(0)
    for b in batches:
        frames = jnp.asarray(rng.integers(0, 256, (b, 30, 40), dtype=np.uint8))
        row = {}
        for impl in ("fused", "conv"):
            f = jax.jit(lambda p, x, impl=impl: cnn_jax.predict_class(p, x, impl=impl))
            reps = max(3, min(200, 20000 // b))
            dt = _timeit(lambda: f(params, frames).block_until_ready(), 3) if b > 4096 else \
                _timeit(lambda: [f(params, frames) for _ in range(reps)][-1].block_until_ready(), 3) / reps
            row[f"jax_{impl}_frames_per_s"] = b / dt
        vm = jax.jit(jax.vmap(lambda x: cnn_jax.predict_class(params, x)))
        dt = _timeit(lambda: vm(frames).block_until_ready(), 3)
        row["jax_vmap_single_frames_per_s"] = b / dt
        torch.set_num_threads(1)
        xt = cnn.to_input(np.asarray(frames))
        with torch.no_grad():
            dt = _timeit(lambda: model(xt).argmax(1), 3)
        row["torch_fp32_frames_per_s"] = b / dt
        out[f"batch_{b}"] = row
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--images", type=int, default=100_000)
    ap.add_argument("--gen-images", type=int, default=20_000)
    ap.add_argument("--train-epochs", type=int, default=1)
    ap.add_argument("--threads", type=int, nargs="+", default=[1, 2],
                    help="torch thread counts to time training with")
    ap.add_argument("--skip", nargs="*", default=[], choices=["generation", "training", "inference"])
    ap.add_argument("--out", default=None, help="also write the results as JSON here")
    args = ap.parse_args()
    res = {"load_average_1min_start": os.getloadavg()[0], "cpus": os.cpu_count()}
    if "generation" not in args.skip:
        res["generation"] = bench_generation(args.gen_images)
        print("generation", res["generation"], flush=True)
    if "inference" not in args.skip:
        res["inference"] = bench_inference()
        for k, v in res["inference"].items():
            print(k, {a: round(b) for a, b in v.items()}, flush=True)
    if "training" not in args.skip:
        res["training"] = bench_training(args.images, args.train_epochs, args.threads)
        print("training", res["training"], flush=True)
    res["load_average_1min_end"] = os.getloadavg()[0]
    if args.out:
        from favbot_rl.io import atomic_write_json

        atomic_write_json(args.out, res)


if __name__ == "__main__":
    main()
