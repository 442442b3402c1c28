"""``favbot-rl train-cnn``: generate the synthetic star set, train the paper's LeNet, and
write ``lenet.safetensors`` + ``metrics.json`` (held-out synthetic accuracy, accuracy on
frames rendered by the environment camera, timings)."""

from __future__ import annotations

import argparse
import os
import platform
import sys
import time
from pathlib import Path

import numpy as np

from favbot_rl.io import atomic_write_json


def register(subparsers) -> None:
    p = subparsers.add_parser("train-cnn", help="train the star-classifier CNN (paper Sec. IV)",
                              description=__doc__)
    p.add_argument("--out", required=True, type=Path, help="output folder")
    p.add_argument("--images", type=int, default=100_000,
                   help="synthetic images to generate, validation split included (paper: 100k)")
    p.add_argument("--epochs", type=int, default=20, help="training epochs (paper: 20)")
    p.add_argument("--batch-size", type=int, default=64, help="mini-batch size (paper: 64)")
    p.add_argument("--seed", type=int, default=0, help="seed of data generation and training")
    p.add_argument("--val-fraction", type=float, default=0.1,
                   help="held-out fraction of the generated images (the last ones)")
    p.add_argument("--rendered", type=int, default=5000,
                   help="camera-rendered frames for rendered_accuracy (0: skip)")
    p.add_argument("--threads", type=int, default=1,
                   help="torch CPU threads (1 is fastest for this tiny net on a shared 2-core box)")
    p.add_argument("--workers", type=int, default=None,
                   help="data-generation processes (default: up to 2)")
    p.add_argument("--fp32", action="store_true", help="train in fp32 instead of bf16 autocast")
    p.add_argument("--quiet", action="store_true", help="no per-epoch log")
    p.set_defaults(func=run)


def _positive(name: str, value: int) -> None:
    if value is None or value <= 0:
        raise ValueError(f"{name} must be a positive integer, got {value}")


def _confusion(labels: np.ndarray, pred: np.ndarray) -> list[list[int]]:
    c = np.zeros((4, 4), np.int64)
    np.add.at(c, (labels, pred), 1)
    return c.tolist()


def _rendered_metrics(params: dict, n: int, seed: int) -> dict:
    """Accuracy on camera frames at random poses (config photometry, then randomised), with
    the confusion matrix and the accuracy per robot-star distance band."""
    from favbot_rl.vision import cnn_jax

    res = {"frames": n, "camera_config": cnn_jax.camera_setup()[2],
           "poses": "distance log-U[5, 100] cm; bearing U[-60, 60] deg (85 %) or any (15 %); "
                    "card face towards the robot +-40 deg"}
    for key, randomise in (("config", False), ("randomised", True)):
        frames, labels, (poses, _) = cnn_jax.rendered_eval_set(n, seed, randomise=randomise,
                                                               return_poses=True)
        pred = np.asarray(cnn_jax.predict_class(params, frames))
        ok = pred == labels
        dist = np.hypot(poses[:, 0], poses[:, 1])
        bands = {}
        for lo, hi in ((5, 10), (10, 20), (20, 40), (40, 100)):
            sel = (dist >= lo) & (dist < hi)
            bands[f"{lo}-{hi}cm"] = float(ok[sel].mean()) if sel.any() else None
        res[key] = {"accuracy": float(ok.mean()), "by_distance": bands,
                    "class_counts": np.bincount(labels, minlength=4).tolist(),
                    "confusion": _confusion(labels, pred)}
    res["accuracy"] = res["config"]["accuracy"]
    return res


def run(args: argparse.Namespace) -> int:
    _positive("--images", args.images)
    _positive("--epochs", args.epochs)
    _positive("--batch-size", args.batch_size)
    _positive("--threads", args.threads)
    if args.workers is not None:
        _positive("--workers", args.workers)
    if args.seed < 0:
        raise ValueError(f"--seed must be a non-negative integer, got {args.seed}")
    if not 0.0 < args.val_fraction < 1.0:
        raise ValueError(f"--val-fraction must lie strictly between 0 and 1, got {args.val_fraction}")
    if args.rendered < 0:
        raise ValueError(f"--rendered must be >= 0, got {args.rendered}")
    n_val = int(round(args.images * args.val_fraction))
    if n_val < 1 or args.images - n_val < 1:
        raise ValueError(f"--images {args.images} is too few for a {args.val_fraction} "
                         "validation split (need at least one image on each side)")
    out = Path(args.out)
    from favbot_rl.io import claim_out_dir
    claim_out_dir(out, "train-cnn")

    import torch

    from favbot_rl.vision import cnn, cnn_jax, synth

    load_start = os.getloadavg()[0]
    log = (lambda s: None) if args.quiet else (lambda s: print(s, file=sys.stderr, flush=True))
    t0 = time.perf_counter()
    images, labels = synth.generate(args.images, args.seed, workers=args.workers)
    gen_s = time.perf_counter() - t0
    log(f"generated {args.images} images in {gen_s:.1f} s ({args.images / gen_s:.0f} images/s)")
    k = args.images - n_val
    model, hist = cnn.train(images[:k], labels[:k], epochs=args.epochs,
                            batch_size=args.batch_size, seed=args.seed,
                            val_images=images[k:], val_labels=labels[k:],
                            bf16=not args.fp32, threads=args.threads, log=log)
    weights = cnn.save_weights(model, out / "lenet.safetensors")
    val_pred = cnn.predict_classes(model, images[k:])

    rendered = None
    if args.rendered:
        rendered = _rendered_metrics(cnn_jax.params_from_torch(model), args.rendered, args.seed)
        log(f"rendered accuracy {rendered['accuracy']:.4f} (randomised photometry "
            f"{rendered['randomised']['accuracy']:.4f}) on {args.rendered} camera frames")

    metrics = {
        "val_accuracy": float((val_pred == labels[k:]).mean()),
        "rendered_accuracy": None if rendered is None else rendered["accuracy"],
        "rendered_accuracy_randomised": None if rendered is None
        else rendered["randomised"]["accuracy"],
        "train_seconds": hist["train_seconds"],
        "images_per_s": args.images / gen_s,
        "generation_seconds": gen_s,
        "train_accuracy_last_epoch": hist["train_accuracy"][-1],
        "history": {key: hist[key] for key in ("loss", "train_accuracy", "val_accuracy")},
        "val_confusion": _confusion(labels[k:], val_pred),
        "rendered": rendered,
        "setting": {"images": args.images, "train_images": k, "val_images": n_val,
                    "epochs": args.epochs, "batch_size": args.batch_size, "seed": args.seed,
                    "optimizer": "Adam(lr=1e-3, betas=(0.9, 0.999), eps=1e-7)",
                    "precision": "fp32" if args.fp32 else "bf16 autocast, fp32 weights",
                    "threads": args.threads, "conv2_activation": "none (linear, as in the paper)"},
        "environment": {"torch": torch.__version__, "python": platform.python_version(),
                        "machine": platform.machine(), "cpus": os.cpu_count(),
                        "load_average_1min_start": load_start,
                        "load_average_1min_end": os.getloadavg()[0]},
        "weights": weights.name,
    }
    atomic_write_json(out / "metrics.json", metrics)
    log(f"val_accuracy {metrics['val_accuracy']:.4f}; wrote {weights} and {out / 'metrics.json'}")
    return 0
