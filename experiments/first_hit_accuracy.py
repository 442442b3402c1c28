"""How exact the swept-path success test is: ``dynamics.first_hit`` against dense sampling of
the same arcs, by how much the arcs turn.

    JAX_PLATFORMS=cpu python experiments/first_hit_accuracy.py [--arcs 2000] [--seed 1]

``first_hit`` solves an arc's entry into the success disc analytically: as a circle, or, where
the arc turns by less than 0.05 rad over its length, as the tangent line at its start (the
circle's float32 formula loses its digits there). The line leaves out the arc's sag, up to
|v| |omega| g^2 / 2 (2.5 % of the arc's length at 0.05 rad). This script draws arcs in three
bands of total turn |omega| g (0, (0, 0.05) where the line is used, [0.05, 1]), speeds 0.5-6 cm/s
and lengths 0.5-5 s, puts a 4 cm disc near a point in the far 70 % of each arc, and prints, per
band: how often the hit / no-hit verdict disagrees with 20,000 sampled points per arc, and the
error of the entry (the pose's distance to the disc's centre minus the radius; the entry time).
"""

from __future__ import annotations

import argparse

import jax
import jax.numpy as jnp
import numpy as np

from favbot_rl.physics import dynamics

BANDS = {"straight (0 rad)": (0.0, 0.0), "near-straight (<0.05 rad: the line)": (1e-3, 0.05),
         "turning (0.05-1 rad: the circle)": (0.05, 1.0)}
RADIUS = 4.0


def _f32(x):
    return jnp.asarray(x, jnp.float32)


def band_errors(rng: np.random.Generator, n: int, turn: tuple[float, float]) -> dict:
    """Verdict mismatches and entry errors of ``first_hit`` on ``n`` random arcs whose total
    turn |omega| g lies in ``turn``."""
    g = rng.uniform(0.5, 5.0, n)
    omega = rng.uniform(*turn, n) * rng.choice([-1.0, 1.0], n) / g
    tw = np.stack([rng.uniform(0.5, 6.0, n), rng.uniform(-1.0, 1.0, n), omega], -1)
    start = np.stack([np.zeros(n), np.zeros(n), rng.uniform(-np.pi, np.pi, n)], -1)
    near = np.asarray(jax.vmap(dynamics.se2_step)(_f32(start), _f32(tw), _f32(rng.uniform(0.3, 1.0, n) * g)))
    star = near[:, :2] + rng.uniform(-1.1 * RADIUS, 1.1 * RADIUS, (n, 2))

    def hit_one(tw, start, g, star):
        path = dynamics.Path(start=start[None], length=g[None], t0=jnp.zeros(1), rate=jnp.ones(1),
                             twist=tw[None], drift=jnp.zeros((1, 2)))
        return dynamics.first_hit(path, star, RADIUS)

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


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--arcs", type=int, default=2000, help="arcs per band")
    ap.add_argument("--seed", type=int, default=1)
    args = ap.parse_args()
    rng = np.random.default_rng(args.seed)
    print(f"first_hit vs 20,000 sampled points per arc, {args.arcs} arcs per band, seed {args.seed}, "
          f"dynamics revision {dynamics.DYNAMICS_REVISION}")
    for name, turn in BANDS.items():
        e = band_errors(rng, args.arcs, turn)
        print(f"{name}: verdict wrong on {e['missed'] + e['false_hits']} of {e['arcs']} "
              f"({e['missed']} missed, {e['false_hits']} false); entry distance error median "
              f"{e['entry_distance_error_cm']['median']:.4f} / max {e['entry_distance_error_cm']['max']:.4f} cm, "
              f"entry time error median {e['entry_time_error_s']['median']:.4f} / max "
              f"{e['entry_time_error_s']['max']:.4f} s ({e['entries']} entries)")


if __name__ == "__main__":
    main()
