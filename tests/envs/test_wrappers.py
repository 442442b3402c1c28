"""AutoReset: the compacted fresh-scenario paths give the same rollouts as drawing for all."""

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from favbot_rl.envs.config import EnvConfig
from favbot_rl.envs.core import FavbotEnv
from favbot_rl.envs.wrappers import AutoReset, default_reset_caps

N = 16


def _rollout(env, caps, steps=14, seed=0):
    wrapped = AutoReset(env, N, reset_caps=caps)
    state = jax.jit(wrapped.reset)(jax.random.PRNGKey(seed))
    step = jax.jit(wrapped.step)
    states, counts = [], []
    for t in range(steps):
        state = step(state, jnp.asarray((np.arange(N) * 7 + 3 * t) % 100, jnp.int32))
        states.append(jax.device_get(state))
        counts.append(int(np.asarray(state.done).sum()))
    return states, counts


def test_default_caps():
    assert default_reset_caps(4096) == (128, 512)
    assert default_reset_caps(16) == (1, 2)
    assert default_reset_caps(1) == ()


@pytest.mark.slow
def test_compacted_resets_match_drawing_for_every_env():
    """Every path draws env i's scenario from env i's key: integers, keys and flags equal
    bitwise, floats to float32 rounding (XLA may vectorise the scenario's trigonometry
    differently for a batch of 1, 2 or 16: one such 1-ulp difference, 1.9e-6 on a 24.6 cm star
    position, was seen on the refitted robot). A wrong key would move a star by centimetres."""
    # short, jittery control cycles: episodes time out at different steps, so steps see
    # 0, 1, 2 and more finished envs (every branch of the switch)
    env = FavbotEnv(EnvConfig(max_time_s=20.0, vision_std_s=1.5))
    full, counts = _rollout(env, caps=())
    assert {0, 1, 2} <= set(counts) and max(counts) > 2, counts
    for caps in (None, (1,), (3, 5)):
        other, other_counts = _rollout(env, caps=caps)
        assert other_counts == counts
        for a, b in zip(full, other):
            for x, y in zip(jax.tree_util.tree_leaves(a), jax.tree_util.tree_leaves(b)):
                x, y = np.asarray(x), np.asarray(y)
                if np.issubdtype(x.dtype, np.floating):
                    np.testing.assert_allclose(x, y, rtol=1e-5, atol=1e-5)
                else:
                    np.testing.assert_array_equal(x, y)


def test_finished_envs_get_fresh_scenarios_and_others_keep_theirs():
    env = FavbotEnv(EnvConfig(max_time_s=20.0, vision_std_s=1.5))
    wrapped = AutoReset(env, N)
    state = jax.jit(wrapped.reset)(jax.random.PRNGKey(0))
    step = jax.jit(wrapped.step)
    for t in range(8):
        before = np.asarray(state.pipeline_state.targets)
        state = step(state, jnp.zeros((N,), jnp.int32))
        done = np.asarray(state.done) == 1.0
        after = np.asarray(state.pipeline_state.targets)
        np.testing.assert_array_equal(after[~done], before[~done])
        assert np.all(np.any(after[done] != before[done], axis=(1, 2)))
        assert np.all(np.asarray(state.pipeline_state.steps)[done] == 0)
