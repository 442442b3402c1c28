"""gymnasium adapters: registration, the single env (both env checkers), the JAX VectorEnv.

Compiles few functions: the single env of the default config (reset + step) and the
batched kernels of ``BATCH_CFG`` with ``N`` envs, shared with tests/envs/test_sb3_env.py.
"""

from __future__ import annotations

import warnings

import gymnasium as gym
import jax.numpy as jnp
import numpy as np
import pytest
from gymnasium import spaces

from favbot_rl.config import ConfigError
from favbot_rl.envs.adapters.gymnasium_env import FavbotGymEnv
from favbot_rl.envs.config import EnvConfig, load_env_config
from favbot_rl.envs.registration import ENV_CONFIGS, register_envs

register_envs()

N = 4
#: 5 control cycles of ~4.6 s reach 20 s: every episode truncates at its 5th step.
BATCH_KW = dict(max_time_s=20.0)
EPISODE_STEPS = 5


@pytest.fixture(scope="module")
def env():
    e = gym.make("favbot/FAVbot-v0")
    yield e
    e.close()


@pytest.fixture(scope="module")
def venv():
    v = gym.make_vec("favbot/FAVbot-v0", num_envs=N, vectorization_mode="vector_entry_point", **BATCH_KW)
    yield v
    v.close()


# ----------------------------------------------------------------------------- registration, config
def test_registration_idempotent_and_spaces():
    assert register_envs() == list(ENV_CONFIGS)
    register_envs()  # again: no error, no duplicate
    expected = {"favbot/FAVbot-v0": spaces.Discrete(100),
                "favbot/FAVbotDuration-v0": spaces.MultiDiscrete([100, 50]),
                "favbot/FAVbotDurationFlat-v0": spaces.Discrete(5000)}
    for env_id, act in expected.items():
        assert env_id in gym.registry
        e = gym.make(env_id)
        assert e.action_space == act, env_id
        assert e.observation_space == spaces.Box(0, 255, (30, 40, 1), np.uint8)
        assert e.unwrapped.cfg == load_env_config(ENV_CONFIGS[env_id])
        v = gym.make_vec(env_id, num_envs=3, vectorization_mode="vector_entry_point")
        assert v.single_action_space == act and v.num_envs == 3
        assert v.observation_space.shape == (3, 30, 40, 1)
        assert v.metadata["autoreset_mode"] == gym.vector.AutoresetMode.NEXT_STEP
        assert v.metadata["jax"] is True


def test_default_yaml_is_the_dataclass_defaults():
    assert load_env_config("default") == EnvConfig()
    assert load_env_config("duration") == EnvConfig(action_mode="duration")
    assert load_env_config("duration_flat") == EnvConfig(action_mode="duration_flat")


def test_make_overrides_are_strict():
    e = gym.make("favbot/FAVbotDuration-v0", max_time_s=50.0, scenario={"moves": 2})
    cfg = e.unwrapped.cfg
    assert (cfg.max_time_s, cfg.scenario.moves, cfg.action_mode) == (50.0, 2, "duration")
    assert cfg.scenario.distance_cm == EnvConfig().scenario.distance_cm
    with pytest.raises(ConfigError, match="max_time"):
        gym.make("favbot/FAVbot-v0", max_time=50.0)
    with pytest.raises(ValueError, match="render_mode"):
        FavbotGymEnv(render_mode="ansi")


# ----------------------------------------------------------------------------- single env
def test_gymnasium_check_env(env):
    from gymnasium.utils.env_checker import check_env

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_env(env.unwrapped)
    assert not [str(w.message) for w in caught if "WARN" in str(w.message)]  # gymnasium's logger.warn


def test_sb3_check_env(env):
    from stable_baselines3.common.env_checker import check_env

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_env(env.unwrapped)
    # the only warning expected: NatureCNN's 36x36 minimum (we ship SmallImageCNN)
    assert all("36x36" in str(w.message) for w in caught), [str(w.message) for w in caught]


def test_single_env_step_info_and_determinism(env):
    def rollout(e, seed):
        obs, info = e.reset(seed=seed)
        frames, rewards, infos = [obs], [], [info]
        for a in (0, 9, 49, 99):
            obs, r, term, trunc, info = e.step(a)
            frames.append(obs), rewards.append(r), infos.append(info)
        return np.stack(frames), rewards, infos

    f1, r1, i1 = rollout(env, 7)
    env.step(jnp.int32(5))  # a JAX scalar action is accepted
    other = gym.make("favbot/FAVbot-v0")  # a second make shares the compiled step
    f2, r2, i2 = rollout(other, 7)
    f3, _, _ = rollout(other, 8)
    assert f1.dtype == np.uint8 and f1.shape == (5, 30, 40, 1)
    np.testing.assert_array_equal(f1, f2)
    assert r1 == r2 and i1 == i2
    assert not np.array_equal(f1, f3)
    assert other.unwrapped.kernels is env.unwrapped.kernels
    assert env.unwrapped.kernels.step._cache_size() == 1
    info = i1[-1]
    for k in ("distance_cm", "bearing_rad", "time_s", "energy_j", "success", "freq_khz", "duration_s",
              "reward/progress", "reward/time", "reward/success"):
        assert k in info
    assert info["freq_khz"] == 100.0 and info["duration_s"] == 1.0
    assert info["time_s"] > 4 * 4.0 and info["energy_j"] > 0
    assert r1[-1] == pytest.approx(info["reward/progress"] + info["reward/time"] + info["reward/success"], abs=1e-5)
    assert isinstance(info["success"], bool) and isinstance(info["time_s"], float)


def test_reset_continues_key_and_reseeds(env):
    a, _ = env.reset(seed=3)
    b, _ = env.reset()
    c, _ = env.reset(seed=3)
    d, _ = env.reset()
    np.testing.assert_array_equal(a, c)
    np.testing.assert_array_equal(b, d)
    assert not np.array_equal(a, b)


@pytest.mark.parametrize("bad", [100, -1, 3.0, np.array([3])])
def test_single_env_invalid_action_raises(env, bad):
    env.reset(seed=0)
    with pytest.raises(ValueError, match=r"outside the action space Discrete\(100\)") as exc:
        env.step(bad)
    assert str(np.asarray(bad).tolist()) in str(exc.value)


@pytest.mark.parametrize("env_id, bad, space", [
    ("favbot/FAVbotDuration-v0", [3, 50], r"MultiDiscrete\(\[100  50\]\)"),
    ("favbot/FAVbotDuration-v0", [-1, 0], r"MultiDiscrete"),
    ("favbot/FAVbotDurationFlat-v0", 5000, r"Discrete\(5000\)")])
def test_duration_envs_invalid_action_raises(env_id, bad, space):
    e = gym.make(env_id).unwrapped  # validated before any JAX work: nothing compiles
    with pytest.raises(ValueError, match=space) as exc:
        e.step(np.asarray(bad))
    assert str(bad) in str(exc.value)


def test_rgb_array_render(env):
    e = gym.make("favbot/FAVbot-v0", render_mode="rgb_array")
    assert e.metadata["render_fps"] > 0 and "rgb_array" in e.metadata["render_modes"]
    e.reset(seed=1)
    first = e.render()
    for _ in range(3):
        e.step(99)
    img = e.render()
    assert img.shape == (480, 480, 3) and img.dtype == np.uint8
    assert len(e.unwrapped._trail) == 4
    assert not np.array_equal(first, img) and img.std() > 5
    # the camera frame is inset top-right, 4x upscaled
    obs = e.unwrapped._last[0][..., 0]
    np.testing.assert_array_equal(img[2:2 + 120, 480 - 2 - 160:478, 0], np.repeat(np.repeat(obs, 4, 0), 4, 1))


# ----------------------------------------------------------------------------- vector env
@pytest.mark.slow
def test_vector_env_shapes_autoreset_and_masks(venv):
    obs, infos = venv.reset(seed=0)
    assert obs.shape == (N, 30, 40, 1) and obs.dtype == np.uint8
    assert np.all(np.asarray(infos["time_s"]) == 0.0) and infos["_time_s"].all()
    actions = np.arange(N) * 20 + 5
    for t in range(1, EPISODE_STEPS + 1):
        obs, rew, term, trunc, infos = venv.step(actions)
        assert obs.shape == (N, 30, 40, 1) and rew.shape == term.shape == trunc.shape == (N,)
        for k in ("distance_cm", "time_s", "energy_j", "success", "freq_khz", "reward/progress"):
            assert infos[k].shape == (N,) and infos[f"_{k}"].dtype == np.bool_ and infos[f"_{k}"].all()
        np.testing.assert_allclose(np.asarray(infos["freq_khz"]), actions + 1)
        if t < EPISODE_STEPS:
            assert not np.any(np.asarray(term | trunc))
    # 5 cycles of ~4.6 s pass the 20-s limit: truncated (not terminated: no success here)
    done = np.asarray(term | trunc)
    assert done.all() and np.asarray(trunc).all() and np.all(np.asarray(infos["time_s"]) >= 20.0)
    terminal = np.asarray(obs)
    # NEXT_STEP: the following step restarts every env, ignoring the (even absurd-looking) action
    obs, rew, term, trunc, infos = venv.step(np.zeros(N, np.int64))
    assert np.all(np.asarray(rew) == 0.0) and not np.any(np.asarray(term | trunc))
    assert np.all(np.asarray(infos["time_s"]) == 0.0)
    dist = np.asarray(infos["distance_cm"])
    assert np.all((dist >= 20.0) & (dist <= 60.0))
    assert not np.array_equal(np.asarray(obs), terminal)
    obs, rew, term, trunc, infos = venv.step(actions)
    assert np.all(np.asarray(infos["time_s"]) > 4.0) and np.all(np.asarray(rew) != 0.0)


def test_vector_env_same_seed_same_rollout(venv):
    def rollout(seed):
        obs, _ = venv.reset(seed=seed)
        out = [np.asarray(obs)]
        rng = np.random.default_rng(0)
        for _ in range(EPISODE_STEPS + 2):
            obs, rew, *_ = venv.step(rng.integers(0, 100, N))
            out += [np.asarray(obs), np.asarray(rew)]
        return out

    a, b, c = rollout(11), rollout(11), rollout(12)
    for x, y in zip(a, b):
        np.testing.assert_array_equal(x, y)
    assert not all(np.array_equal(x, y) for x, y in zip(a, c))
    assert venv.unwrapped.kernels.next_step._cache_size() == 1


def test_vector_env_invalid_action_raises(venv):
    venv.reset(seed=0)
    with pytest.raises(ValueError, match=r"action 100 of env 2 is outside the action space Discrete\(100\)"):
        venv.step(np.array([0, 1, 100, 3]))
    with pytest.raises(ValueError, match="shape"):
        venv.step(np.zeros(N + 1, np.int64))
    with pytest.raises(ValueError, match="integers"):
        venv.step(np.zeros(N))


def test_vector_env_to_numpy_with_episode_statistics():
    from gymnasium.wrappers.vector import RecordEpisodeStatistics

    v = gym.make_vec("favbot/FAVbot-v0", num_envs=N, vectorization_mode="vector_entry_point", to_numpy=True,
                     **BATCH_KW)
    assert v.metadata["jax"] is False
    w = RecordEpisodeStatistics(v)
    obs, infos = w.reset(seed=0)
    assert isinstance(obs, np.ndarray) and isinstance(infos["time_s"], np.ndarray)
    for _ in range(EPISODE_STEPS):
        obs, rew, term, trunc, infos = w.step(np.full(N, 30))
    assert all(isinstance(x, np.ndarray) for x in (obs, rew, term, trunc)) and obs.flags.writeable
    assert infos["_episode"].all()
    np.testing.assert_array_equal(infos["episode"]["l"], EPISODE_STEPS)


def test_vector_env_jax_to_numpy_wrapper(venv):
    import array_api_compat  # noqa: F401  (a dependency: gymnasium's JaxToNumpy needs it)
    from gymnasium.wrappers.vector import JaxToNumpy

    obs, _ = JaxToNumpy(venv).reset(seed=0)
    assert isinstance(obs, np.ndarray) and obs.shape == (N, 30, 40, 1)


def test_vector_env_rgb_array_render_and_jax_actions():
    v = gym.make_vec("favbot/FAVbot-v0", num_envs=N, vectorization_mode="vector_entry_point",
                     render_mode="rgb_array", **BATCH_KW)
    v.reset(seed=2)
    for _ in range(EPISODE_STEPS):
        v.step(jnp.arange(N))  # JAX actions are accepted too
    frames = v.render()
    assert len(frames) == N and all(f.shape == (480, 480, 3) and f.dtype == np.uint8 for f in frames)
    assert all(len(t) == EPISODE_STEPS + 1 for t in v.unwrapped._trails)
    v.step(jnp.arange(N))  # NEXT_STEP reset: the trails restart
    assert all(len(t) == 1 for t in v.unwrapped._trails)
