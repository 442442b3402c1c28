"""Issue 14: why the scale filter fails where it fails; the MAP against the true scale, and the
robot's turn against the filter's model of it.

    JAX_PLATFORMS=cpu python experiments/scale_filter_diagnosis.py [--robot f0_-10] [--episodes 200]
        [--seed 1000] [--builds 1]

Runs ``ppo-freq-duration`` through ``control.scale_filter`` (default settings) on one held-out
robot of ``experiments/adaptive.py`` and records, every cycle, the MAP of the posterior's scale
marginal and whether the frame showed the card. Prints:

1. per outcome (successes; failures that saw the star at least once): the fraction of the cycles
   after the first sight on which the MAP lies within ``control.scale_filter.TOL`` (0.0125) of
   the robot's true scale;
2. per commanded frequency of the turning band (45-70 kHz, at least 10 drives): the robot's turn
   rate (heading change / duration, mean and sd over the drives) against the noise-free twist the
   filter's model predicts at the true scale on glass. The episodes' robots carry the build
   tolerances (``scenario.robot_randomization``); the filter's hypotheses do not.
"""

from __future__ import annotations

import argparse
import sys

import jax
import jax.numpy as jnp
import numpy as np

from favbot_rl.analysis.benchmark import TestSet, test_set_env
from favbot_rl.analysis.evaluate import episode_stats, evaluate
from favbot_rl.analysis.tune_table import shortest_cap
from favbot_rl.control import scale_filter as sfm
from favbot_rl.control.learned import policy_controller

TRUE_SCALE = {"nominal": 1.0, "f0_-10": 0.9, "f0_+10": 1.1}


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--robot", default="f0_-10", choices=sorted(TRUE_SCALE))
    ap.add_argument("--episodes", type=int, default=200)
    ap.add_argument("--seed", type=int, default=1000)
    ap.add_argument("--builds", type=int, default=1, help="robots per (floor, scale) hypothesis "
                    "(control.scale_filter.twist_grid)")
    args = ap.parse_args(argv)
    if args.builds < 1:
        ap.error(f"--builds must be >= 1, got {args.builds}")

    sys.path.insert(0, "experiments")
    from adaptive import ROBOTS      # the held-out robots (a sibling script, not a package)

    true_s = TRUE_SCALE[args.robot]
    policy, pol = policy_controller("ppo-freq-duration")
    sf = sfm.scale_filter_controller(policy, builds=args.builds)
    grid = jnp.asarray(sfm.S_GRID)
    log = []

    def record(s_map, seen):
        log.append((np.asarray(s_map), np.asarray(seen)))

    def act(env, state, params, key, mem):
        a, mem = sf.act(env, state, params, key, mem)
        p = sfm.scale_marginal(mem.logp, len(sfm.SUBSTRATES), args.builds)
        jax.debug.callback(record, grid[jnp.argmax(p, axis=1)], jax.vmap(sfm.measure)(state.obs)[0])
        return a, mem

    env_cfg = test_set_env(TestSet(args.robot, "static", ROBOTS[args.robot]), "/tmp/favbot_rl_derived",
                           interface=pol.env_cfg)
    m, ro = evaluate(sf._replace(act=act), "set1", args.episodes, args.seed, env_cfg.scenario, env_cfg,
                     max_cycles=shortest_cap(env_cfg), return_rollout=True)
    s_map, seen = (np.stack(x, axis=1) for x in zip(*log))
    ep = episode_stats(ro)
    succ, cycles = ep["success"], ep["cycles"]
    live = np.arange(s_map.shape[1])[None] < cycles[:, None]
    ever = (seen & live).any(axis=1)
    print(f"{args.robot} (true scale {true_s}), {args.episodes} episodes, seed {args.seed}, {m['model']}: "
          f"success {m['success_rate']['mean']:.3f}; failures {int((~succ).sum())}, of which never saw the "
          f"star {int((~succ & ~ever).sum())}")
    out = {"robot": args.robot, "model": m["model"], "builds": args.builds, "success": m["success_rate"]["mean"],
           "failures": int((~succ).sum()), "never_seen_failures": int((~succ & ~ever).sum()), "map_within_tol": {}}
    for name, mask in (("successes", succ & ever), ("failures that saw the star", ~succ & ever)):
        fr = []
        for e in np.nonzero(mask)[0]:
            first = int(np.argmax(seen[e] & live[e]))
            fr.append(np.mean(np.abs(s_map[e, first:cycles[e]] - true_s) <= sfm.TOL + 1e-6))
        out["map_within_tol"][name] = float(np.mean(fr)) if fr else None
        print(f"  {name} ({len(fr)}): the MAP within {sfm.TOL} of the true scale on "
              f"{100 * np.mean(fr):.0f} % of the cycles after the first sight" if fr else f"  {name}: none")
    tw = np.asarray(sfm.twist_grid("favbot", np.array([true_s]), ("glass",))[0])
    k = np.rint(ro.freq_khz).astype(int)
    dur = ro.duration_s
    dth = np.angle(np.exp(1j * np.diff(ro.pose[..., 2], axis=1)))
    driven = np.arange(k.shape[1])[None] < cycles[:, None]      # the rollout's cycles (its buffer is longer)
    turns = {}
    print("  kHz  drives  turn rate on the robot (rad/s)  model at the true scale")
    for f in range(45, 71):
        sel = (k == f) & driven & (dur > 0)
        if sel.sum() >= 10:
            rate = dth[sel] / dur[sel]
            turns[f] = {"drives": int(sel.sum()), "mean": float(rate.mean()), "sd": float(rate.std()),
                        "model": float(tw[f - 1, 2])}
            print(f"  {f:3d}  {sel.sum():6d}  {rate.mean():+.3f} +- {rate.std():.3f}"
                  f"{'':18s}{tw[f - 1, 2]:+.3f}")
    out["turn_rates"] = turns
    return out


if __name__ == "__main__":
    main()
