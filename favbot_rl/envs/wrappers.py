"""Batching and auto-reset for ``FavbotEnv`` (brax-style wrappers).

brax's ``AutoResetWrapper`` restarts every sub-env from one cached first state forever;
here a finished episode restarts from a *fresh* scenario drawn with its own key, and the
camera renders once per step (the reset is selected before the frame is drawn).

Only the finished envs pay for the fresh scenario (``batch.where_compacted``, with
``reset_caps``: 1/32 and 1/8 of the envs), and only the drives that came near their star
for the swept-path success test (``FavbotEnv.transition_batch``). Every path gives env i
the scenario of its own key and the test of its own drive, so rollouts are the same
whatever path a step takes (tested: integers and keys bitwise, floats to float32 rounding,
as XLA may vectorise a batch of 1 and of N apart).
"""

from __future__ import annotations

import jax
import jax.numpy as jnp

from favbot_rl.envs.batch import default_caps, where_compacted
from favbot_rl.envs.brax_base import State, Wrapper
from favbot_rl.envs.core import FavbotEnv
from favbot_rl.envs.params import EnvParams


def batch_params(params: EnvParams, num_envs: int) -> EnvParams:
    """``params`` repeated along a new leading axis of ``num_envs`` (one per env)."""
    return jax.tree_util.tree_map(lambda x: jnp.broadcast_to(x, (num_envs,) + jnp.shape(x)), params)


#: compacted fresh-scenario batch sizes tried in turn (then all envs): 1/32 and 1/8 of them
default_reset_caps = default_caps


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
        def fresh(key, params):
            return self.env.reset_sim(key, params).replace(params=None)
        # an env's params stay across its episodes: kept out of the compaction, not copied back
        out = where_compacted(done, fresh, (keys, sim.params), sim.replace(params=None), self.reset_caps)
        return out.replace(params=sim.params)

    def step(self, state: State, action) -> State:
        env = self.env
        tr = env.transition_batch(state.pipeline_state, action)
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
