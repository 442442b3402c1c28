"""Batching and auto-reset for ``FavbotEnv`` (brax-style wrappers).

brax's ``AutoResetWrapper`` restarts every sub-env from one cached first state forever;
here a finished episode restarts from a *fresh* scenario drawn with its own key, and the
camera renders once per step (the reset is selected before the frame is drawn).
"""

from __future__ import annotations

import jax
import jax.numpy as jnp
from brax.envs.base import State, Wrapper

from favbot_rl.envs.core import FavbotEnv


def _select(pred, a, b):
    return jax.tree_util.tree_map(lambda x, y: jnp.where(pred, x, y), a, b)


class AutoReset(Wrapper):
    """Batched env (leading axis = env) with a fresh scenario for every new episode.

    After a done step, ``obs`` is the first frame of the next episode and ``metrics`` /
    ``reward`` / ``done`` describe the finished step; ``info["episode_*"]`` carry the
    finished episode's return, length and success. With ``terminal_obs=True`` the frame of
    the final state is kept in ``info["terminal_obs"]`` (a second render: SB3 needs it).
    """

    def __init__(self, env: FavbotEnv, num_envs: int, terminal_obs: bool = False):
        super().__init__(env)
        self.num_envs = num_envs
        self.terminal_obs = terminal_obs

    def reset(self, rng: jax.Array) -> State:
        state = jax.vmap(self.env.reset)(jax.random.split(rng, self.num_envs))
        zeros = jnp.zeros((self.num_envs,), jnp.float32)
        info = {**state.info, "episode_return": zeros, "episode_length": zeros,
                "episode_success": zeros, "return_so_far": zeros, "length_so_far": zeros}
        if self.terminal_obs:
            info["terminal_obs"] = state.obs
        return state.replace(info=info)

    def step(self, state: State, action) -> State:
        env = self.env

        def one(state: State, action):
            sim, metrics, reward, flags, k_next = env.transition(state.pipeline_state, action)
            done = flags[0] | flags[1]
            ret = state.info["return_so_far"] + reward
            length = state.info["length_so_far"] + 1.0
            next_sim = _select(done, env.reset_sim(k_next), sim)
            info = {"truncation": flags[1].astype(jnp.float32),
                    "episode_return": jnp.where(done, ret, state.info["episode_return"]),
                    "episode_length": jnp.where(done, length, state.info["episode_length"]),
                    "episode_success": jnp.where(done, flags[0].astype(jnp.float32),
                                                 state.info["episode_success"]),
                    "return_so_far": jnp.where(done, 0.0, ret),
                    "length_so_far": jnp.where(done, 0.0, length)}
            if self.terminal_obs:
                info["terminal_obs"] = env.observe(sim)
            return State(pipeline_state=next_sim, obs=env.observe(next_sim), reward=reward.astype(jnp.float32),
                         done=done.astype(jnp.float32), metrics=metrics, info=info)
        return jax.vmap(one)(state, action)
