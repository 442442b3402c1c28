"""Stable-Baselines3 adapters: the JAX-batched VecEnv (same-step auto-reset) and SmallImageCNN.

Batched envs use test_gym_env's ``BATCH_KW`` and ``N`` so the reset kernel compiles once
for both files; PPO runs on the frequency and the MultiDiscrete env, DQN on the flat one.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
import torch as th
from gymnasium import spaces
from stable_baselines3 import DQN, PPO
from stable_baselines3.common.vec_env import VecMonitor, VecTransposeImage

from favbot_rl.envs.adapters.sb3_vec_env import FavbotSB3VecEnv, SmallImageCNN, make_sb3_vec_env
from favbot_rl.envs.registration import register_envs

register_envs()
th.set_num_threads(1)  # a shared 2-core machine: torch and XLA would oversubscribe it

N = 4
BATCH_KW = dict(max_time_s=20.0)  # every episode truncates at its 5th step (~4.6 s each)
EPISODE_STEPS = 5
CNN = dict(features_extractor_class=SmallImageCNN, features_extractor_kwargs=dict(features_dim=64))


@pytest.fixture(scope="module")
def venv():
    v = make_sb3_vec_env("favbot/FAVbot-v0", N, seed=0, **BATCH_KW)
    yield v
    v.close()


def rollout(v, seed, steps=EPISODE_STEPS + 2):
    v.seed(seed)
    out = [v.reset()]
    rng = np.random.default_rng(1)
    for _ in range(steps):
        obs, rew, done, infos = v.step(rng.integers(0, 100, N))
        out += [obs, rew, done]
    return out


def test_spaces_and_shapes(venv):
    assert venv.observation_space == spaces.Box(0, 255, (30, 40, 1), np.uint8)
    assert venv.action_space == spaces.Discrete(100) and venv.num_envs == N
    obs = venv.reset()
    assert obs.shape == (N, 30, 40, 1) and obs.dtype == np.uint8
    obs, rew, done, infos = venv.step(np.arange(N))
    assert obs.shape == (N, 30, 40, 1) and rew.shape == (N,) and rew.dtype == np.float32
    assert done.dtype == np.bool_ and len(infos) == N
    assert all(info["freq_khz"] == i + 1 for i, info in enumerate(infos))
    assert venv.get_attr("render_mode") == [None] * N
    assert venv.get_attr("action_nvec", indices=[0, 2]) == [(100,), (100,)]
    assert venv.env_is_wrapped(gym.Wrapper) == [False] * N
    with pytest.raises(NotImplementedError):
        venv.set_attr("cfg", None)


def test_same_step_autoreset_terminal_observation(venv):
    venv.seed(3)
    obs = venv.reset()
    for t in range(1, EPISODE_STEPS + 1):
        prev = obs
        obs, rew, done, infos = venv.step(np.full(N, 50))
        if t < EPISODE_STEPS:
            assert not done.any() and all("terminal_observation" not in i for i in infos)
    assert done.all()
    for i, info in enumerate(infos):
        term = info["terminal_observation"]
        assert term.shape == (30, 40, 1) and term.dtype == np.uint8
        assert info["TimeLimit.truncated"] is True and info["is_success"] is False
        assert info["time_s"] >= 20.0  # the finished step's metrics
        assert not np.array_equal(term, obs[i])  # obs is the next episode's first frame
        assert not np.array_equal(term, prev[i])
    obs, rew, done, infos = venv.step(np.full(N, 50))
    assert not done.any() and all(4.0 < i["time_s"] < 6.0 for i in infos)  # a new episode's first step


def test_same_seed_same_rollout(venv):
    other = FavbotSB3VecEnv(N, config="default", **BATCH_KW)
    assert other.kernels is venv.kernels  # cached: no recompile
    a, b, c = rollout(venv, 5), rollout(other, 5), rollout(venv, 6)
    for x, y in zip(a, b):
        np.testing.assert_array_equal(x, y)
    assert not all(np.array_equal(x, y) for x, y in zip(a, c))
    assert venv.kernels.same_step._cache_size() == 1


def test_first_episode_matches_gymnasium_vector_env(venv):
    """The two adapters share reset and transition: same seed, same first episode; the
    gymnasium (NEXT_STEP) obs at the last step is SB3's terminal_observation."""
    gv = gym.make_vec("favbot/FAVbot-v0", num_envs=N, vectorization_mode="vector_entry_point", **BATCH_KW)
    g_obs, _ = gv.reset(seed=9)
    venv.seed(9)
    np.testing.assert_array_equal(np.asarray(g_obs), venv.reset())
    for t in range(EPISODE_STEPS):
        a = np.arange(N) * 7 + t
        g_obs, g_rew, *_ = gv.step(a)
        obs, rew, done, infos = venv.step(a)
        np.testing.assert_array_equal(np.asarray(g_rew), rew)
    assert done.all()
    np.testing.assert_array_equal(np.asarray(g_obs), np.stack([i["terminal_observation"] for i in infos]))


def test_invalid_actions_raise(venv):
    venv.reset()
    with pytest.raises(ValueError, match=r"action 100 of env 1 is outside the action space Discrete\(100\)"):
        venv.step(np.array([0, 100, 0, -3]))
    flat = FavbotSB3VecEnv(2, config="duration_flat")
    with pytest.raises(ValueError, match=r"action 5000 of env 0 .*Discrete\(5000\)"):
        flat.step_async(np.array([5000, 1]))  # checked on the host first: nothing compiles
    with pytest.raises(ValueError, match=r"action \[3, 50\] of env 1 .*MultiDiscrete"):
        FavbotSB3VecEnv(2, config="duration").step_async(np.array([[0, 0], [3, 50]]))


def test_small_image_cnn_shapes():
    space = VecTransposeImage.transpose_space(spaces.Box(0, 255, (30, 40, 1), np.uint8))
    cnn = SmallImageCNN(space, features_dim=64)
    assert cnn.linear[0].in_features == 32 * 6 * 9
    out = cnn(th.rand(3, 1, 30, 40))
    assert out.shape == (3, 64) and (out >= 0).all()
    with pytest.raises(ValueError):
        SmallImageCNN(spaces.Box(0, 1, (30, 40), np.float32))


def test_ppo_learns_on_frequency_env(venv):
    v = VecMonitor(venv)
    model = PPO("CnnPolicy", v, n_steps=16, batch_size=32, n_epochs=2, seed=0, policy_kwargs=CNN)
    assert isinstance(model.policy.features_extractor, SmallImageCNN)
    before = [p.detach().clone() for p in model.policy.parameters()]
    model.learn(total_timesteps=192)
    assert model.num_timesteps >= 192
    assert len(model.ep_info_buffer) >= N  # VecMonitor saw finished (truncated) episodes
    assert all(ep["l"] == EPISODE_STEPS for ep in model.ep_info_buffer)
    assert any(not th.equal(a, b) for a, b in zip(before, model.policy.parameters()))


@pytest.mark.slow
def test_ppo_runs_on_multidiscrete_env():
    v = VecMonitor(make_sb3_vec_env("favbot/FAVbotDuration-v0", N, seed=0, **BATCH_KW))
    assert v.action_space == spaces.MultiDiscrete([100, 50])
    model = PPO("CnnPolicy", v, n_steps=16, batch_size=32, n_epochs=1, seed=0, policy_kwargs=CNN)
    model.learn(total_timesteps=128)
    assert model.num_timesteps >= 128
    action, _ = model.predict(v.reset())
    assert action.shape == (N, 2)


def test_dqn_runs_on_flat_env():
    v = make_sb3_vec_env("favbot/FAVbotDurationFlat-v0", 2, seed=0, **BATCH_KW)
    assert v.action_space == spaces.Discrete(5000)
    model = DQN("CnnPolicy", v, buffer_size=100, learning_starts=8, train_freq=4, batch_size=8, seed=0,
                policy_kwargs=dict(features_extractor_class=SmallImageCNN))
    model.learn(total_timesteps=24)
    assert model.num_timesteps >= 24 and model.replay_buffer.size() > 0
