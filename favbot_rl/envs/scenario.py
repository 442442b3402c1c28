"""Scenario generators: where the robot and the star start, how the star moves, which robot.

A generator is any callable ``(key, params: EnvParams) -> Scenario``; the env takes one by
injection, so tests and experiments can hand-build theirs (``fixed_scenario``). Its numbers
come from the traced ``params`` (``params.scenario``, the nominal ``params.robots``, one
drawn per episode); only the number of re-placements is static. The default, ``sample_scenario``,
follows the paper's setups: the star at a random distance and bearing (possibly out of the
60 deg view, as in the first experiment), the card facing the robot, and for the moving
target (Fig. 10c) ``moves`` re-placements every ``move_every_s`` simulated seconds.
"""

from __future__ import annotations

from typing import Callable

import jax
import jax.numpy as jnp
from flax import struct

from favbot_rl.envs.params import EnvParams
from favbot_rl.physics import dynamics
from favbot_rl.physics.params import RobotParams


@struct.dataclass
class Scenario:
    """One episode's world."""
    pose: jnp.ndarray          # (3,) robot start (x, y, theta), cm / rad
    targets: jnp.ndarray       # (M + 1, 3) star (x, y, facing) before and after each move
    move_times: jnp.ndarray    # (M + 1,) simulated time each placement becomes active (0 first)
    robot: RobotParams         # the episode's (perturbed) robot


Generator = Callable[[jax.Array, EnvParams], Scenario]


def _place(u, origin_xy, heading, dist_range, bearing_range_rad, facing_jitter_rad):
    """A star placement from three uniforms ``u`` in [0, 1)."""
    dist = dist_range[0] + (dist_range[1] - dist_range[0]) * u[0]
    bear = bearing_range_rad[0] + (bearing_range_rad[1] - bearing_range_rad[0]) * u[1]
    ang = heading + bear
    xy = origin_xy + dist * jnp.stack([jnp.cos(ang), jnp.sin(ang)])
    facing = ang + jnp.pi + facing_jitter_rad * (2.0 * u[2] - 1.0)
    return jnp.concatenate([xy, facing[None]])


def make_generator(moves: int = 0) -> Generator:
    """The default generator with ``moves`` re-placements of the star (static)."""

    def sample_scenario(key: jax.Array, params: EnvParams) -> Scenario:
        sp = params.scenario
        k_u, k_robot = jax.random.split(key)
        u = jax.random.uniform(k_u, (1 + 3 * (moves + 1),))
        theta = jnp.pi * (2.0 * u[0] - 1.0)
        pose = jnp.stack([0.0, 0.0, theta]).astype(jnp.float32)
        targets = [_place(u[1:4], pose[:2], theta, sp.distance_cm, sp.bearing_rad, sp.facing_jitter_rad)]
        for m in range(moves):  # static count: a Python loop is fine
            prev = targets[-1]
            # re-placed around the old star, in any direction (the robot must search again),
            # the card facing back towards the old location +- facing_jitter_deg
            targets.append(_place(u[4 + 3 * m:7 + 3 * m], prev[:2], 0.0, sp.move_distance_cm,
                                  (-jnp.pi, jnp.pi), sp.facing_jitter_rad))
        times = sp.move_every_s * jnp.arange(moves + 1, dtype=jnp.float32)
        k_pick, k_scale, k_robot = jax.random.split(k_robot, 3)
        n = jax.tree_util.tree_leaves(params.robots)[0].shape[0]
        pick = jax.random.randint(k_pick, (), 0, n)
        nominal = jax.tree_util.tree_map(lambda x: x[pick], params.robots)
        lo, hi = sp.f0_scale_range[0], sp.f0_scale_range[1]
        nominal = nominal.replace(f0_scale=nominal.f0_scale * (lo + (hi - lo) * jax.random.uniform(k_scale)))
        bot = dynamics.perturb(k_robot, nominal, sp.robot_randomization)
        return Scenario(pose=pose, targets=jnp.stack(targets), move_times=times, robot=bot)
    return sample_scenario


def fixed_scenario(pose, target, robot: RobotParams) -> Generator:
    """A generator that always returns the same hand-built world (tests, demos)."""
    sc = Scenario(pose=jnp.asarray(pose, jnp.float32), targets=jnp.asarray(target, jnp.float32)[None],
                  move_times=jnp.zeros((1,), jnp.float32), robot=robot)
    return lambda key, params: sc
