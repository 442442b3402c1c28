"""What each shipped policy does when it sees no star: its greedy (frequency, duration) on the
first frames of the static scenario, where the star starts out of view (bearing -120..-40 deg).

    JAX_PLATFORMS=cpu python experiments/blank_frame_actions.py [--policy NAME ...] [--frames 32] [--seed 0]

A memoryless policy has one answer to a blank frame (up to the frame's brightness and sensor
noise), so this is its search: which frequency it drives while looking for the star. Prints one
line per policy: each (kHz, s) it chose and on how many of the frames.
"""

from __future__ import annotations

import argparse
from collections import Counter

import jax
import numpy as np

from favbot_rl.actuation import DURATION_UNIT_S, FREQ_MIN_KHZ
from favbot_rl.agents.networks import make_network
from favbot_rl.control.learned import greedy_env_action, is_sb3, load_policy, shipped_policies
from favbot_rl.envs.config import EnvConfig
from favbot_rl.envs.core import FavbotEnv


def memoryless_jax(pol) -> bool:
    """Whether a loaded policy answers a frame alone: a JAX policy without a GRU (a recurrent
    policy's action depends on its memory; an SB3 one is not run here)."""
    return not is_sb3(pol) and not getattr(pol.cfg, "recurrent", False)


def start_frames(frames: int = 32, seed: int = 0):
    """The static scenario's first observations of ``frames`` episodes (seed ``seed``)."""
    env = FavbotEnv(EnvConfig())
    return jax.vmap(env.reset)(jax.random.split(jax.random.PRNGKey(seed), frames)).obs


def blank_frame_actions(policy: str, frames: int = 32, seed: int = 0, obs=None) -> Counter:
    """Counter of ``(freq_khz, duration_s)``: the greedy action of ``policy`` on the static
    scenario's first frame of ``frames`` episodes (seed ``seed``; or on ``obs``, given)."""
    pol = load_policy(policy)
    if not memoryless_jax(pol):
        raise SystemExit(f"--policy {policy}: only memoryless JAX policies (the others' action "
                         f"on a blank frame depends on their memory)")
    obs = start_frames(frames, seed) if obs is None else obs
    act = np.asarray(greedy_env_action(make_network(pol.cfg, pol.env_cfg), pol.env_cfg)(pol.params, obs))
    return Counter((int(k) + FREQ_MIN_KHZ, round((int(j) + 1) * DURATION_UNIT_S, 1)) for k, j in act)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--policy", nargs="+", default=None, help="shipped names (default: every memoryless JAX one)")
    ap.add_argument("--frames", type=int, default=32)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    names = args.policy or [n for n in shipped_policies() if memoryless_jax(load_policy(n))]
    obs = start_frames(args.frames, args.seed)            # the same frames for every policy
    for name in names:
        counts = blank_frame_actions(name, obs=obs)
        print(f"{name}: " + ", ".join(f"{f} kHz / {d} s x{c}" for (f, d), c in sorted(counts.items())))


if __name__ == "__main__":
    main()
