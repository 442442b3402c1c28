"""The random baseline: every cycle a uniform frequency (1..100 kHz) and duration
(0.1..5.0 s), whatever the camera sees (``make_controller("random")``).

It drives the ``duration``-mode env action directly (``Controller.act``), one independent
draw per episode and cycle from the cycle's key; its ``classify`` records the true class
only (as a learned policy's does)::

    >>> import jax
    >>> from favbot_rl.envs.config import EnvConfig
    >>> from favbot_rl.envs.core import FavbotEnv
    >>> env = FavbotEnv(EnvConfig(action_mode="duration"))
    >>> state = jax.jit(jax.vmap(env.reset))(jax.random.split(jax.random.PRNGKey(0), 3))
    >>> ctrl = random_controller()
    >>> ctrl.act(env, state, ctrl.params, jax.random.PRNGKey(1)).shape
    (3, 2)
"""

from __future__ import annotations

import jax
import jax.numpy as jnp

from favbot_rl.actuation import N_DURATION, N_FREQ
from favbot_rl.control.table import Controller, oracle_classify


def random_act(env, state, params, key) -> jnp.ndarray:
    """int32 (..., 2): uniform ``(k, j)``, i.e. (k + 1) kHz for (j + 1) x 100 ms."""
    batch = state.pipeline_state.pose.shape[:-1]
    return jax.random.randint(key, batch + (2,), 0, jnp.array([N_FREQ, N_DURATION]), jnp.int32)


def random_controller() -> Controller:
    return Controller("random", oracle_classify, None, act=random_act)
