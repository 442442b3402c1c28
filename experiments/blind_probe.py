"""Issue 14: what finding the resonance scale blind costs, the star out of view.

    JAX_PLATFORMS=cpu python experiments/blind_probe.py [--out experiments/results/adaptive/probe]
        [--episodes 1000] [--seed 1000] [--blank 1 2 3] [--policies NAME ...]

Told the robot's resonance scale ``s``, the nominal ``ppo-freq-duration`` policies drive the
-10 % and +10 % robots with every frequency x ``s`` at 0.99 / 74 s and 0.97 / 83 s
(``experiments/adaptive.py --known-scale-only``). Here the scale is not told. The controller
walks a probe sequence of scales, one per commandable frequency of the 57 kHz clockwise turn
(57, 56, 58, 55, 59, ... kHz, so ``s`` = f / 57 from 48 to 66 kHz, which covers 0.84-1.16). It
drives the nominal policy x the current probe. It moves to the next probe after ``N`` cycles
in which the shipped CNN sees no star (``--blank``), and stays while the star is in view. This
is the simplest search that uses no model: a frame without the star cannot say which probe
turned the robot, so each band costs ``N`` vision cycles.

Held-out robots as in ``experiments/adaptive.py`` (``ROBOTS``), the same episodes (static
scenario, seed ``--seed``). Writes ``results.json`` and ``results.md``: per robot and ``N``, success
and time with failures counted at the 300 s limit, mean over the policies' training seeds
with a Student-t 95 % CI across them.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import jax.numpy as jnp

#: probe frequencies (kHz) of the 57 kHz turn, nearest first
PROBE_KHZ = (57, 56, 58, 55, 59, 54, 60, 53, 61, 52, 62, 51, 63, 50, 64, 49, 65, 48, 66)


def probe_controller(policy, scales, n_blank: int):
    """``policy`` x the current probe of ``scales``; the probe advances after ``n_blank``
    cycles without the star (the shipped CNN's class 3). Memory per episode: (probe index,
    blank cycles under it)."""
    from favbot_rl.control.rescale import scale_freq_index
    from favbot_rl.control.table import Controller
    from favbot_rl.vision import cnn_jax

    if n_blank < 1:
        raise ValueError(f"n_blank must be >= 1, got {n_blank!r}")

    def act(env, state, params, key, memory):
        pol_params, cnn, seq, limit = params
        j, blank = memory
        seen = cnn_jax.predict_class(cnn, state.obs) != 3
        blank = jnp.where(seen, 0, blank + 1)
        move = blank > limit
        j = jnp.where(move, (j + 1) % seq.shape[0], j)
        blank = jnp.where(move, 1, blank)
        a = policy.act(env, state, pol_params, key)
        return a.at[..., 0].set(scale_freq_index(a[..., 0], seq[j])), (j, blank)

    def init(n):
        return jnp.zeros((n,), jnp.int32), jnp.zeros((n,), jnp.int32)

    params = (policy.params, cnn_jax.load_shipped_params(), jnp.asarray(scales, jnp.float32),
              jnp.int32(n_blank))
    return Controller(f"{policy.name} + blind probe", policy.classify, params, act=act, init_memory=init)


def markdown(rows: list[dict], meta: dict) -> str:
    from favbot_rl.analysis.benchmark import _fmt

    lines = [f"# Blind probing of the resonance scale: {meta['episodes']} episodes per row and seed, seed {meta['seed']}",
             "", f"Model `{meta['model']}`. Static scenario. The nominal policies ({', '.join(meta['policies'])}) "
             "x a probe scale f / 57 for f in " + ", ".join(map(str, PROBE_KHZ)) + " kHz, the probe advancing "
             "after N cycles without the star. Mean over the training seeds, Student-t 95 % CI across them; time "
             "with failures counted at the 300 s limit.", "",
             "| robot | N | success | mission time (s) | time with failures (s) |", "|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['robot']} | {r['n_blank']} | {_fmt(r['success'], 3)} | {_fmt(r['mission_time_s'], 1)} | "
                     f"{_fmt(r['time_with_failures_s'], 1)} |")
    lines += ["", "Regenerate: `" + meta["command"] + "`", ""]
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", type=Path, default=Path("experiments/results/adaptive/probe"))
    ap.add_argument("--episodes", type=int, default=1000)
    ap.add_argument("--seed", type=int, default=1000)
    ap.add_argument("--blank", type=int, nargs="+", default=[1, 2, 3])
    ap.add_argument("--policies", nargs="+", default=["ppo-freq-duration", "ppo-freq-duration-seed1",
                                                      "ppo-freq-duration-seed2"])
    args = ap.parse_args(argv)
    if any(b < 1 for b in args.blank):
        ap.error(f"--blank values must be >= 1, got {args.blank}")

    from favbot_rl.analysis.benchmark import TestSet, across_seeds, test_set_env
    from favbot_rl.analysis.evaluate import evaluate
    from favbot_rl.analysis.tune_table import shortest_cap
    from favbot_rl.control.learned import policy_controller
    from favbot_rl.io import atomic_write_json, atomic_write_text
    from favbot_rl.physics.dynamics import model_version
    from favbot_rl.physics.params import load_robot

    sys.path.insert(0, str(Path(__file__).resolve().parent))
    from adaptive import ROBOTS

    t0 = time.perf_counter()
    scales = [f / 57.0 for f in PROBE_KHZ]
    loaded = [policy_controller(name) for name in args.policies]
    first = probe_controller(loaded[0][0], scales, args.blank[0])
    rows = []
    for robot, sets in ROBOTS.items():
        env = test_set_env(TestSet(robot, "static", sets), args.out / "derived", interface=loaded[0][1].env_cfg)
        for n_blank in args.blank:
            per = []
            for ctrl, _ in loaded:        # one compile: every policy and N are traced params
                c = first._replace(params=(ctrl.params,) + first.params[1:3] + (jnp.int32(n_blank),))
                per.append(evaluate(c, "set1", args.episodes, args.seed, env.scenario, env, max_cycles=shortest_cap(env)))
            rows.append({"robot": robot, "n_blank": n_blank, "seeds": len(per), **across_seeds(per),
                         "per_seed_success": [m["success_rate"]["mean"] for m in per]})
            print(f"{robot} N={n_blank}: success {rows[-1]['success']['mean']:.3f}, "
                  f"time with failures {rows[-1]['time_with_failures_s']['mean']:.1f} s", flush=True)
    meta = {"episodes": args.episodes, "seed": args.seed, "policies": args.policies, "probe_khz": list(PROBE_KHZ),
            "model": model_version(load_robot("favbot")), "wall_s": time.perf_counter() - t0,
            "command": "JAX_PLATFORMS=cpu python experiments/blind_probe.py " + " ".join(sys.argv[1:])}
    atomic_write_json(args.out / "results.json", {"meta": meta, "rows": rows})
    atomic_write_text(args.out / "results.md", markdown(rows, meta))
    print(f"-> {args.out}/results.md ({meta['wall_s']:.0f} s)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
