"""The paper's table controller: class -> mode -> (frequency, duration), oracle, reversals."""

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from favbot_rl.actuation import CLASS_TO_MODE, Mode, ModeSetting, load_table
from favbot_rl.control.registry import make_controller
from favbot_rl.control.table import (
    Controller,
    make_policy,
    modes_of_classes,
    oracle_classify,
    table_actions,
    turn_reversals,
)
from favbot_rl.envs.config import EnvConfig
from favbot_rl.envs.core import FavbotEnv
from favbot_rl.envs.scenario import fixed_scenario


@pytest.fixture(scope="module")
def env():
    return FavbotEnv(EnvConfig(action_mode="duration"))


@pytest.mark.slow
@pytest.mark.parametrize("name", ["set1", "set2"])
def test_policy_drives_the_tables_setting_for_every_class(env, name):
    table = load_table(name)
    # a stand-in classifier that returns its params: the classes 0..3, one per batch row
    fake = Controller("fake", lambda env, state, params, key: params, jnp.arange(4, dtype=jnp.int32))
    state = jax.vmap(env.reset)(jax.random.split(jax.random.PRNGKey(0), 4))
    actions = make_policy(fake, env, table)(state, jax.random.PRNGKey(1))
    assert actions.shape == (4, 2) and actions.dtype == jnp.int32
    freq, dur, invalid = jax.vmap(env.decode_action)(actions)
    for c in range(4):
        want = table[CLASS_TO_MODE[c]]
        assert float(freq[c]) == want.freq_khz
        assert float(dur[c]) == pytest.approx(want.duration_s, abs=1e-6)
    assert not bool(jnp.any(invalid))


def test_table_actions_literal_values():
    # class order LEFT, STRAIGHT, RIGHT, SEARCH; action (f - 1, n - 1) with n x 100 ms
    assert table_actions("set1").tolist() == [[10, 9], [4, 19], [8, 9], [56, 9]]
    assert table_actions("set2").tolist() == [[58, 19], [4, 49], [56, 19], [56, 9]]


def test_table_longer_than_the_env_duration_range_is_rejected():
    t = load_table("set1")
    long = type(t)(straight=ModeSetting(5, 6.0), left=t.left, right=t.right, search=t.search)
    with pytest.raises(ValueError, match="6.0"):
        table_actions(long)


def test_unknown_and_policy_controllers_are_rejected():
    with pytest.raises(ValueError, match="needs a policy"):
        make_controller("policy")
    with pytest.raises(ValueError, match=r"'table', 'oracle', 'policy'"):
        make_controller("pid")


def test_star_behind_means_search_in_view_means_its_third(env):
    robot = env.nominal
    poses = {"behind": ([0.0, 0.0, 0.0], [-20.0, 0.0, 0.0]),     # star behind the robot
             "ahead": ([0.0, 0.0, 0.0], [20.0, 0.0, np.pi]),     # dead ahead, facing the robot
             "left": ([0.0, 0.0, 0.0], [20.0, 8.0, np.pi]),      # ~22 deg to the left (CCW)
             "right": ([0.0, 0.0, 0.0], [20.0, -8.0, np.pi])}
    want = {"behind": 3, "ahead": 1, "left": 0, "right": 2}
    cnn = make_controller("table")
    for case, (pose, target) in poses.items():
        e = FavbotEnv(env.cfg, fixed_scenario(pose, target, robot))
        state = e.reset(jax.random.PRNGKey(0))
        assert int(oracle_classify(e, state, None, None)) == want[case], case
        assert int(cnn.classify(e, state, cnn.params, None)) == want[case], case
        mode = CLASS_TO_MODE[want[case]]
        action = make_policy(make_controller("oracle"), e, "set1")(state, jax.random.PRNGKey(0))
        f, d, _ = e.decode_action(action)
        assert (float(f), float(d)) == (load_table("set1")[mode].freq_khz,
                                        pytest.approx(load_table("set1")[mode].duration_s))
    assert CLASS_TO_MODE[3] is Mode.SEARCH


def test_turn_reversals_on_a_hand_made_sequence():
    L, R, S, Q = Mode.LEFT, Mode.RIGHT, Mode.STRAIGHT, Mode.SEARCH
    seq = [L, R, L, S, R, Q, L, L, R, -1, -1]    # L>R, R>L, L>R: 3 (S, SEARCH break runs)
    assert int(turn_reversals(jnp.array(seq))) == 3
    batch = jnp.array([seq, [R, R, S, L, Q, R, -1, -1, -1, -1, -1], [L, -1, R] + [-1] * 8])
    assert turn_reversals(batch).tolist() == [3, 0, 0]      # padding breaks a run too


def test_modes_of_classes():
    assert modes_of_classes(jnp.array([0, 1, 2, 3, -1])).tolist() == \
        [Mode.LEFT, Mode.STRAIGHT, Mode.RIGHT, Mode.SEARCH, -1]
