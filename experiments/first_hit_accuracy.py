"""How exact the swept-path success test is: ``passage.first_hit`` against dense sampling of
the same arcs, by how much the arcs turn; and what its approximation changes in closed loop.

    JAX_PLATFORMS=cpu python experiments/first_hit_accuracy.py [--arcs 2000] [--seed 1]
    JAX_PLATFORMS=cpu python experiments/first_hit_accuracy.py --closed-loop [--episodes 1000]

``first_hit`` solves an arc's entry into the success disc analytically: as a circle, or, where
the arc turns by less than 0.05 rad over its length (the circle's float32 formula loses its
digits there), as the tangent line at its start. The line leaves out the arc's sag, up to
|v| |omega| g^2 / 2 (2.5 % of the arc's length at 0.05 rad). ``exact=True``
(``EnvConfig.exact_hit``) solves those arcs as arcs instead: Newton on the arc's distance, from
the entry of the tangent line into the disc grown by the sag. The default is the line (dynamics
revision 2: every shipped result was made with it).

Arcs: this script draws arcs in three bands of total turn |omega| g (0, (0, 0.05) the nearly
straight ones, [0.05, 1]), speeds 0.5-6 cm/s and lengths 0.5-5 s, puts a 4 cm disc near a point
in the far 70 % of each arc, and prints, per band and method: how often the hit / no-hit verdict
disagrees with 20,000 sampled points per arc, and the error of the entry (the pose's distance to
the disc's centre minus the radius; the entry time).

``--closed-loop``: the same episodes (static scenario, seed 0) of Set 1 and Set 2 (CNN + table)
and ``ppo-freq-duration`` with each method, compared episode by episode: success verdicts that
differ, mission times that move, and the change of the mean against its 95 % CI.
"""

from __future__ import annotations

import argparse
import dataclasses
import json

import jax
import jax.numpy as jnp
import numpy as np

from favbot_rl.analysis.evaluate import episode_stats, evaluate
from favbot_rl.analysis.stats import mean_ci
from favbot_rl.control.learned import policy_controller
from favbot_rl.envs.config import EnvConfig
from favbot_rl.physics import dynamics, passage

BANDS = {"straight (0 rad)": (0.0, 0.0), "near-straight (<0.05 rad)": (1e-3, 0.05),
         "turning (0.05-1 rad: the circle)": (0.05, 1.0)}
RADIUS = 4.0


def _f32(x):
    return jnp.asarray(x, jnp.float32)


def band_errors(rng: np.random.Generator, n: int, turn: tuple[float, float], exact: bool = False) -> dict:
    """Verdict mismatches and entry errors of ``first_hit`` (``exact``) on ``n`` random arcs
    whose total turn |omega| g lies in ``turn``."""
    g = rng.uniform(0.5, 5.0, n)
    omega = rng.uniform(*turn, n) * rng.choice([-1.0, 1.0], n) / g
    tw = np.stack([rng.uniform(0.5, 6.0, n), rng.uniform(-1.0, 1.0, n), omega], -1)
    start = np.stack([np.zeros(n), np.zeros(n), rng.uniform(-np.pi, np.pi, n)], -1)
    near = np.asarray(jax.vmap(dynamics.se2_step)(_f32(start), _f32(tw), _f32(rng.uniform(0.3, 1.0, n) * g)))
    star = near[:, :2] + rng.uniform(-1.1 * RADIUS, 1.1 * RADIUS, (n, 2))

    def hit_one(tw, start, g, star):
        path = dynamics.Path(start=start[None], length=g[None], t0=jnp.zeros(1), rate=jnp.ones(1),
                             twist=tw[None], drift=jnp.zeros((1, 2)))
        return passage.first_hit(path, star, RADIUS, exact=exact)

    hit, t, pose = map(np.asarray, jax.jit(jax.vmap(hit_one))(_f32(tw), _f32(start), _f32(g), _f32(star)))
    uu = np.linspace(0.0, 1.0, 20_000)[None] * g[:, None]
    pts = np.asarray(jax.jit(jax.vmap(jax.vmap(dynamics.se2_step, (None, None, 0)), (0, 0, 0)))(
        _f32(start), _f32(tw), _f32(uu)))
    inside = np.linalg.norm(pts[..., :2] - star[:, None], axis=-1) <= RADIUS
    truth = inside.any(axis=1)
    entered = hit & truth & (t > 1e-3)          # an entry from outside, both agree on
    dist_err = np.abs(np.linalg.norm(pose[:, :2] - star, axis=1) - RADIUS)[entered]
    time_err = np.abs(t - uu[np.arange(n), np.argmax(inside, axis=1)])[entered]
    return {"arcs": n, "missed": int((truth & ~hit).sum()), "false_hits": int((hit & ~truth).sum()),
            "entries": int(entered.sum()),
            "entry_distance_error_cm": {"median": float(np.median(dist_err)), "max": float(dist_err.max())},
            "entry_time_error_s": {"median": float(np.median(time_err)), "max": float(time_err.max())}}


CONTROLLERS = ("set1", "set2", "ppo-freq-duration")


def closed_loop(episodes: int, seed: int = 0) -> dict:
    """Per controller: the same ``episodes`` with the tangent line and with ``exact_hit``."""
    out = {}
    for name in CONTROLLERS:
        eps = []
        ctrl, pol = (None, None) if name.startswith("set") else policy_controller(name)
        for exact in (False, True):
            if ctrl is None:
                cfg = EnvConfig(exact_hit=exact)
                m, ro = evaluate("table", name, episodes, seed, "static", cfg, return_rollout=True)
            else:
                cfg = dataclasses.replace(pol.env_cfg, exact_hit=exact)
                m, ro = evaluate(ctrl, "set1", episodes, seed, cfg.scenario, cfg, return_rollout=True)
            eps.append(episode_stats(ro))
        (a, b), model = eps, m["model"]
        both = a["success"] & b["success"]
        dt = b["time_s"][both] - a["time_s"][both]
        lo, hi = mean_ci(a["time_s"][a["success"]], positive=True)["ci95"]
        out[name] = {"model": model, "episodes": episodes,
                     "success": [float(a["success"].mean()), float(b["success"].mean())],
                     "verdicts_differ": int((a["success"] != b["success"]).sum()),
                     "times_move_over_0.5_s": int((np.abs(dt) > 0.5).sum()),
                     "largest_move_s": float(np.abs(dt).max()) if dt.size else 0.0,
                     "mean_time_s": [float(a["time_s"][a["success"]].mean()), float(b["time_s"][b["success"]].mean())],
                     "line_time_ci95": [float(lo), float(hi)]}
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--arcs", type=int, default=2000, help="arcs per band")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--closed-loop", action="store_true", help="compare the methods on closed-loop episodes")
    ap.add_argument("--episodes", type=int, default=1000, help="with --closed-loop: episodes per controller")
    args = ap.parse_args()
    if args.closed_loop:
        res = closed_loop(args.episodes)
        for name, r in res.items():
            print(f"{name} ({r['model']}, {r['episodes']} episodes, static, seed 0): success line / exact "
                  f"{r['success'][0]:.3f} / {r['success'][1]:.3f}, verdicts differ in {r['verdicts_differ']}; "
                  f"mission time {r['mean_time_s'][0]:.2f} / {r['mean_time_s'][1]:.2f} s (line's 95 % CI "
                  f"[{r['line_time_ci95'][0]:.1f}, {r['line_time_ci95'][1]:.1f}]); {r['times_move_over_0.5_s']} "
                  f"episodes move by over 0.5 s (largest {r['largest_move_s']:.1f} s)")
        print(json.dumps(res))
        return
    rng = np.random.default_rng(args.seed)
    print(f"first_hit vs 20,000 sampled points per arc, {args.arcs} arcs per band, seed {args.seed}, "
          f"dynamics revision {dynamics.DYNAMICS_REVISION}")
    for name, turn in BANDS.items():
        band_seed = int(rng.integers(2 ** 31))
        for exact in (False, True):          # the same arcs for both methods
            e = band_errors(np.random.default_rng(band_seed), args.arcs, turn, exact)
            print(f"{name}, {'exact' if exact else 'line (default)'}: verdict wrong on "
                  f"{e['missed'] + e['false_hits']} of {e['arcs']} ({e['missed']} missed, {e['false_hits']} "
                  f"false); entry distance error median {e['entry_distance_error_cm']['median']:.4f} / max "
                  f"{e['entry_distance_error_cm']['max']:.4f} cm, entry time error median "
                  f"{e['entry_time_error_s']['median']:.4f} / max {e['entry_time_error_s']['max']:.4f} s "
                  f"({e['entries']} entries)")


if __name__ == "__main__":
    main()
