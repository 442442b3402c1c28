"""How the paper's features hold across robots drawn from the manufacturing tolerances.

    JAX_PLATFORMS=cpu python experiments/tolerances.py [--robots 1000] [--trials 8] [--seed 0]
        [--robot favbot] [--out experiments/results/robot/tolerances.json] [--caps-only]

Each robot is one draw of ``dynamics.perturb`` at the training randomisation (the robot's
``noise`` sigmas x 1: bristle lengths and diameters 0.5 %, bristle tilt 1 deg, centre of mass
0.5 mm, resonance shifts, Q / gain / friction spread, floor tilt). For each: its sweep
(``--trials`` trials per frequency, no further per-trial perturbation: only the processes of a
drive vary) and the paper's features on it (``favbot_rl.analysis.paper``); and its noise-free
response on a 0.01 kHz grid (the maxima between the commanded frequencies). Writes the
fraction of robots where each feature holds, and where the continuous maxima stay within
1.25 x the paper's (6.9 cm/s, 0.19 rad/s), to JSON and a markdown table. ``--caps-only``
skips the sweeps (the continuous maxima alone, ~12 s instead of ~5 min here: a fit stage's check);
it writes JSON only, by default ``results/robot/<robot>.caps-seed<seed>.json``.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import time
from pathlib import Path

import jax
import jax.numpy as jnp
import numpy as np

from favbot_rl.analysis import paper
from favbot_rl.analysis.characterise import FREQS_KHZ, SweepSettings, sweep_fn
from favbot_rl.io import atomic_write_json, atomic_write_text
from favbot_rl.physics import dynamics, model
from favbot_rl.physics.params import load_robot

BOUND = 1.25
CHUNK = 25


def records_of(metrics: np.ndarray) -> list[dict]:
    """Sweep records from one robot's (100, trials, 4) metrics."""
    mean, std = metrics.mean(axis=1), metrics.std(axis=1, ddof=1)
    return [{"freq_khz": int(f), "v": float(mean[i, 0]), "v_t": float(mean[i, 1]), "v_l": float(mean[i, 2]),
             "omega": float(mean[i, 3]), "v_std": float(std[i, 0]), "omega_std": float(std[i, 3])}
            for i, f in enumerate(FREQS_KHZ)]


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--robot", default="favbot")
    ap.add_argument("--robots", type=int, default=1000)
    ap.add_argument("--trials", type=int, default=8)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--out", default=None, help="default results/robot/tolerances.json")
    ap.add_argument("--caps-only", action="store_true", help="the continuous maxima only, no sweeps")
    args = ap.parse_args(argv)
    results = Path(__file__).resolve().parent / "results" / "robot"
    t0 = time.perf_counter()
    cfg = load_robot(args.robot)
    if args.out is None:
        args.out = str(results / (f"{cfg.name}.caps-seed{args.seed}.json" if args.caps_only else "tolerances.json"))
    nominal = cfg.params()
    keys = jax.random.split(jax.random.PRNGKey(args.seed), args.robots)
    robots = jax.jit(jax.vmap(lambda k: dynamics.perturb(k, nominal)))(keys)
    sweep = sweep_fn(dataclasses.replace(SweepSettings(), perturb_scale=0.0), args.trials)
    batched = jax.jit(jax.vmap(lambda k, p: sweep(k, p)[0]))
    grid = jnp.arange(1.0, 100.0 + 1e-6, 0.01)
    maxima = jax.jit(jax.vmap(lambda p: _maxima(p, grid)))
    holds, v_max, w_max = [], [], []
    for i in range(0, args.robots, CHUNK):
        sl = jax.tree_util.tree_map(lambda x: x[i:i + CHUNK], robots)
        if not args.caps_only:
            sweep_keys = jax.random.split(jax.random.PRNGKey(args.seed + 1 + i), len(keys[i:i + CHUNK]))
            metrics = np.asarray(batched(sweep_keys, sl), np.float64)
            holds += [paper.sweep_features(records_of(m)) for m in metrics]
        vm, wm = (np.asarray(x) for x in maxima(sl))
        v_max += vm.tolist()
        w_max += wm.tolist()
        print(f"{min(i + CHUNK, args.robots)} robots, {time.perf_counter() - t0:.0f} s", flush=True)
    v_max, w_max = np.array(v_max), np.array(w_max)
    within = (v_max <= BOUND * paper.V_MAX_CM_S) & (w_max <= BOUND * paper.W_MAX_RAD_S)
    caps = {"robot": cfg.name, "model": dynamics.model_version(cfg), "robots": args.robots, "seed": args.seed,
            "continuous_within_1.25x": float(within.mean()),
            "max_v_cm_s_quantiles": np.quantile(v_max, [0.5, 0.99, 1.0]).tolist(),
            "max_abs_omega_quantiles": np.quantile(w_max, [0.5, 0.99, 1.0]).tolist()}
    if args.caps_only:
        out = {**caps, "seconds": time.perf_counter() - t0}
        atomic_write_json(args.out, out)
        print(json.dumps(out))
        return out
    names = list(holds[0])
    fraction = {k: float(np.mean([h[k] for h in holds])) for k in names}
    out = {**caps, "trials": args.trials, "fraction_holds": fraction,
           "all_features": float(np.mean([all(h.values()) for h in holds])), "seconds": time.perf_counter() - t0}
    atomic_write_json(args.out, out)
    lines = [f"# Paper features across {args.robots} robots drawn from the tolerances of `{cfg.name}`", "",
             f"Regenerate: `python experiments/tolerances.py --robot {args.robot} --robots {args.robots} "
             f"--trials {args.trials} --seed {args.seed}`. Each robot: one perturbation draw, a sweep of "
             f"{args.trials} trials. Model `{caps['model']}`.", "",
             "| feature | fraction of robots where it holds |", "|---|---|"]
    lines += [f"| {k} | {v:.3f} |" for k, v in fraction.items()]
    lines += [f"| every feature at once | {out['all_features']:.3f} |",
              f"| continuous max v <= 1.25 x 6.9 cm/s and max abs omega <= 1.25 x 0.19 rad/s (0.01 kHz grid) "
              f"| {out['continuous_within_1.25x']:.3f} |", ""]
    atomic_write_text(Path(args.out).with_suffix(".md"), "\n".join(lines))
    print(json.dumps({k: out[k] for k in ("all_features", "continuous_within_1.25x", "max_v_cm_s_quantiles",
                                            "max_abs_omega_quantiles")}))
    return out


def _maxima(p, grid):
    tw = jax.vmap(model.twist, in_axes=(0, None))(grid, p)
    return jnp.max(jnp.hypot(tw[:, 0], tw[:, 1])), jnp.max(jnp.abs(tw[:, 2]))


if __name__ == "__main__":
    main()
