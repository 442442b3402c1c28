"""Batching and auto-reset for ``FavbotEnv`` (brax-style wrappers).

brax's ``AutoResetWrapper`` restarts every sub-env from one cached first state forever;
here a finished episode restarts from a *fresh* scenario drawn with its own key, and the
camera renders once per step (the reset is selected before the frame is drawn).

Only the finished envs pay for the fresh scenario: their indices are compacted into a
small fixed-size batch (``reset_caps``: 1/32 and 1/8 of the envs), the scenario is drawn
for those and scattered back; a step with more finished envs than the largest capacity
(e.g. the first, synchronised, time-outs) draws for every env and selects, as a plain
``where(done, fresh, sim)`` would. The branch is a ``lax.switch`` on the number of
finished envs, so a step with none draws nothing. Every path gives env i the scenario of
its own key, so rollouts are the same whatever path a step takes (tested: integers and
keys bitwise, floats to float32 rounding, as XLA may vectorise a batch of 1 and of N apart).
"""

from __future__ import annotations

import jax
import jax.numpy as jnp

from favbot_rl.envs.brax_base import State, Wrapper
from favbot_rl.envs.core import FavbotEnv
from favbot_rl.envs.params import EnvParams


def select_envs(pred, a, b):
    """Per-env ``where(pred, a, b)`` over two batched pytrees (pred: (n,), the leading axis)."""
    def one(x, y):
        return jnp.where(pred.reshape(pred.shape + (1,) * (x.ndim - 1)), x, y)
    return jax.tree_util.tree_map(one, a, b)


def batch_params(params: EnvParams, num_envs: int) -> EnvParams:
    """``params`` repeated along a new leading axis of ``num_envs`` (one per env)."""
    return jax.tree_util.tree_map(lambda x: jnp.broadcast_to(x, (num_envs,) + jnp.shape(x)), params)


def default_reset_caps(num_envs: int) -> tuple[int, ...]:
    """Compacted reset batch sizes tried in turn (then all envs): 1/32 and 1/8 of them."""
    return tuple(sorted({max(1, num_envs // 32), max(1, num_envs // 8)} - {num_envs}))


class AutoReset(Wrapper):
    """Batched env (leading axis = env) with a fresh scenario for every new episode.

    After a done step, ``obs`` is the first frame of the next episode and ``metrics`` /
    ``reward`` / ``done`` describe the finished step; ``info["episode_*"]`` carry the
    finished episode's return, length and success. With ``terminal_obs=True`` the frame of
    the final state is kept in ``info["terminal_obs"]`` (a second render: SB3 needs it).
    ``reset_caps``: sizes of the compacted fresh-scenario batches (see the module doc;
    ``()`` always draws for every env).
    """

    def __init__(self, env: FavbotEnv, num_envs: int, terminal_obs: bool = False,
                 reset_caps: tuple[int, ...] | None = None):
        super().__init__(env)
        self.num_envs = num_envs
        self.terminal_obs = terminal_obs
        self.reset_caps = default_reset_caps(num_envs) if reset_caps is None else tuple(reset_caps)

    def reset(self, rng: jax.Array, params: EnvParams | None = None) -> State:
        """Every env's first state. ``params``: a batch of ``EnvParams`` (leading axis
        ``num_envs``; env i keeps ``params[i]`` across its episodes, see ``batch_params``),
        default the env's ``default_params`` for every env."""
        params = batch_params(self.env.default_params, self.num_envs) if params is None else params
        state = jax.vmap(self.env.reset)(jax.random.split(rng, self.num_envs), params)
        zeros = jnp.zeros((self.num_envs,), jnp.float32)
        info = {**state.info, "episode_return": zeros, "episode_length": zeros,
                "episode_success": zeros, "return_so_far": zeros, "length_so_far": zeros}
        if self.terminal_obs:
            info["terminal_obs"] = state.obs
        return state.replace(info=info)

    def fresh_sims(self, done, keys, sim):
        """``sim`` with every done env replaced by ``reset_sim`` of its key and its own
        params (batched)."""
        reset = jax.vmap(self.env.reset_sim)
        params = sim.params
        n = done.shape[0]
        caps = [c for c in self.reset_caps if 0 < c < n]

        def compact(cap):
            def branch(sim):
                idx = jnp.nonzero(done, size=cap, fill_value=n)[0]  # n: a dropped slot
                take = jnp.minimum(idx, n - 1)
                fresh = reset(keys[take], jax.tree_util.tree_map(lambda x: x[take], params))
                return jax.tree_util.tree_map(lambda x, y: x.at[idx].set(y, mode="drop"), sim, fresh)
            return branch

        def everyone(sim):
            return select_envs(done, reset(keys, params), sim)

        branches = [lambda sim: sim] + [compact(c) for c in caps] + [everyone]
        count = jnp.sum(done.astype(jnp.int32))
        which = sum(((count > c).astype(jnp.int32) for c in caps), (count > 0).astype(jnp.int32))
        return jax.lax.switch(which, branches, sim)

    def step(self, state: State, action) -> State:
        env = self.env
        tr = jax.vmap(env.transition)(state.pipeline_state, action)
        sim, reward = tr.sim, tr.reward
        done = tr.terminated | tr.truncated
        info0 = state.info
        ret = info0["return_so_far"] + reward
        length = info0["length_so_far"] + 1.0
        next_sim = self.fresh_sims(done, tr.reset_key, sim)
        info = {"truncation": tr.truncated.astype(jnp.float32),
                "episode_return": jnp.where(done, ret, info0["episode_return"]),
                "episode_length": jnp.where(done, length, info0["episode_length"]),
                "episode_success": jnp.where(done, tr.terminated.astype(jnp.float32),
                                             info0["episode_success"]),
                "return_so_far": jnp.where(done, 0.0, ret),
                "length_so_far": jnp.where(done, 0.0, length)}
        if self.terminal_obs:
            info["terminal_obs"] = jax.vmap(env.observe)(sim)
        return State(pipeline_state=next_sim, obs=jax.vmap(env.observe)(next_sim),
                     reward=reward.astype(jnp.float32), done=done.astype(jnp.float32),
                     metrics=tr.metrics, info=info)
