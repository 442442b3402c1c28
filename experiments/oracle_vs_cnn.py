"""Why the oracle (true classes) can lose to the CNN on the moving star.

    JAX_PLATFORMS=cpu python experiments/oracle_vs_cnn.py [--episodes 300] [--seed 0]
        [--table set1] [--out experiments/results/oracle_vs_cnn]

The star is printed on the front of its card only; a re-placed card is turned toward the
old star location, so sometimes the final card faces away from the robot. The oracle then
sees no star (``camera.true_class``: class 3 for a card's back) and keeps searching; the
CNN may call the blank back a star and drive to it, and success needs only the robot's
centre within the success radius. This runs, on the same worlds, CNN + table, oracle +
table and an oracle without the facing test (the card's centre in frame = seen), and splits
success by whether the final card faced the robot when it was placed. Writes
``summary.json`` and ``summary.md``.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import jax
import jax.numpy as jnp
import numpy as np

from favbot_rl import camera
from favbot_rl.analysis.evaluate import evaluate
from favbot_rl.analysis.stats import wilson_ci
from favbot_rl.control.table import Controller
from favbot_rl.io import atomic_write_json, atomic_write_text


def _centre_class(pose, target, cam, static):
    """The third of the view holding the card's centre, whichever way the card faces."""
    u, v, depth, _ = camera.project_centre(pose, target, cam, static)
    seen = (depth > 1e-6) & (u >= 0) & (u < static.cols) & (v >= 0) & (v < static.rows)
    return jnp.where(seen, jnp.clip(jnp.floor(u * 3.0 / static.cols), 0, 2), 3).astype(jnp.int32)


def oracle_ignoring_facing() -> Controller:
    def classify(env, state, params, key):
        one = lambda sim: _centre_class(sim.pose, env.target(sim), sim.cam, env.cam_static)
        for _ in range(state.pipeline_state.pose.ndim - 1):
            one = jax.vmap(one)
        return one(state.pipeline_state)
    return Controller("oracle (facing ignored)", classify, None)


def final_card_faces_robot(ro) -> np.ndarray:
    """Per episode: whether the last card's front faced the robot's pose at the first cycle
    of its placement."""
    n, t = ro.classes.shape
    times = ro.time_s[:, :t]
    last = ro.move_times[:, -1:]
    first = np.argmax((times >= last) & (ro.classes >= 0), axis=1)
    idx = np.arange(n)
    star, pose = ro.target[idx, first], ro.pose[idx, first]
    return ((pose[:, 0] - star[:, 0]) * np.cos(star[:, 2]) + (pose[:, 1] - star[:, 1]) * np.sin(star[:, 2])) > 0


def _rate(success: np.ndarray) -> dict:
    k, n = int(success.sum()), int(success.size)
    return {"mean": k / n if n else None, "ci95": wilson_ci(k, n) if n else [None, None], "n": n}


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--episodes", type=int, default=300)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--table", default="set1")
    ap.add_argument("--out", default=str(Path(__file__).resolve().parent / "results" / "oracle_vs_cnn"))
    args = ap.parse_args(argv)
    rows, model = [], None
    for label, ctrl in (("CNN", "table"), ("oracle", "oracle"), ("oracle, facing ignored", oracle_ignoring_facing())):
        m, ro = evaluate(ctrl, args.table, args.episodes, args.seed, "moving", return_rollout=True)
        faces = final_card_faces_robot(ro)
        ok = np.asarray(ro.success, bool)
        model = m["model"]
        rows.append({"controller": label, "success": m["success_rate"], "final_card_faces_robot": _rate(ok[faces]),
                     "final_card_faces_away": _rate(ok[~faces])})
        print(f"{label:<24} success {m['success_rate']['mean']:.3f}; final card facing: {ok[faces].mean():.3f} "
              f"(n {faces.sum()}), facing away: {ok[~faces].mean() if (~faces).any() else float('nan'):.3f} "
              f"(n {(~faces).sum()})", flush=True)
    out = Path(args.out)
    res = {"episodes": args.episodes, "seed": args.seed, "table": args.table, "scenario": "moving",
           "model": model, "rows": rows}
    atomic_write_json(out / "summary.json", res)
    f = lambda r: f"{r['mean']:.3f} (n {r['n']})" if r["n"] else "n/a"
    lines = [f"# Oracle vs CNN on the moving star ({args.episodes} episodes, seed {args.seed}, {args.table})", "",
             f"`python experiments/oracle_vs_cnn.py --episodes {args.episodes} --seed {args.seed} --table "
             f"{args.table}`, model `{model}`. Same worlds for every row.", "",
             "| controller | success | final card faces the robot | final card faces away |", "|---|---|---|---|"]
    lines += [f"| {r['controller']} | {r['success']['mean']:.3f} | {f(r['final_card_faces_robot'])} | "
              f"{f(r['final_card_faces_away'])} |" for r in rows]
    atomic_write_text(out / "summary.md", "\n".join(lines) + "\n")
    return res


if __name__ == "__main__":
    main()
