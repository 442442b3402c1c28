"""The ablation variants of the env (issue 6): ``action_mode="modes"`` (the 4 registered
motion modes of an actuation table) and ``observation`` ``"class"`` (the paper's CNN's
probabilities) / ``"bearing"`` (privileged true geometry); spaces, semantics, errors, and
a tiny PPO run on them that is deterministic and loads back as a policy."""

from __future__ import annotations

import gymnasium as gym
import jax
import jax.numpy as jnp
import numpy as np
import pytest
from gymnasium import spaces

from favbot_rl import camera
from favbot_rl.actuation import Mode, load_table
from favbot_rl.config import ConfigError, from_dict
from favbot_rl.control.table import mode_actions
from favbot_rl.envs.config import EnvConfig
from favbot_rl.envs.core import FavbotEnv
from favbot_rl.envs.registration import register_envs
from favbot_rl.vision import cnn_jax

register_envs()
N = 16


@pytest.fixture(scope="module")
def states():
    """Batched states of the default env: after reset and after one step (shared, one compile)."""
    env = FavbotEnv(EnvConfig())
    s0 = jax.jit(jax.vmap(env.reset))(jax.random.split(jax.random.PRNGKey(3), N))
    s1 = jax.jit(jax.vmap(env.step))(s0, jnp.arange(N, dtype=jnp.int32) * 5)
    return s0, s1


# ----------------------------------------------------------------------------- spaces
def test_observation_spaces_and_dtypes():
    from favbot_rl.envs.adapters.gymnasium_env import observation_space

    want = {"pixels": spaces.Box(0, 255, (30, 40, 1), np.uint8),
            "class": spaces.Box(0.0, 1.0, (4,), np.float32),
            "bearing": spaces.Box(np.array([-1, -1, 0, 0], np.float32),
                                  np.array([1, 1, 1, np.inf], np.float32), dtype=np.float32)}
    for observation, space in want.items():
        env = FavbotEnv(EnvConfig(observation=observation))
        assert observation_space(env) == space and observation_space(env).dtype == space.dtype
        assert env.observation_size == ((30, 40) if observation == "pixels" else (4,))
        assert env.observation_dtype == space.dtype


@pytest.mark.parametrize("observation", ["class", "bearing"])
def test_gym_env_returns_vector_observations(observation):
    g = gym.make("favbot/FAVbot-v0", observation=observation, max_time_s=20.0)
    obs, _ = g.reset(seed=1)
    obs2, *_ = g.step(3)
    assert obs.shape == obs2.shape == (4,) and obs.dtype == np.float32
    assert g.observation_space.contains(obs) and g.observation_space.contains(obs2)
    core, sim = g.unwrapped.core, g.unwrapped._sim
    if observation == "class":   # the env's own step: the CNN on the frame of its state
        frame = jax.jit(core.frame)(sim)
        np.testing.assert_allclose(obs2, cnn_jax.probabilities(cnn_jax.load_shipped_params(), frame),
                                   rtol=1e-5, atol=1e-6)
        assert abs(float(obs2.sum()) - 1.0) < 1e-5
    else:
        np.testing.assert_allclose(obs2, core.bearing_obs(sim), atol=1e-6)


@pytest.mark.slow
def test_vector_obs_through_the_vector_and_sb3_adapters():
    from favbot_rl.envs.adapters.sb3_vec_env import FavbotSB3VecEnv

    v = gym.make_vec("favbot/FAVbotModes-v0", num_envs=3, vectorization_mode="vector_entry_point",
                     observation="bearing", max_time_s=20.0)
    assert v.single_action_space == spaces.Discrete(4)
    assert v.observation_space.shape == (3, 4) and v.observation_space.dtype == np.float32
    sb = FavbotSB3VecEnv(3, "modes", seed=0, observation="bearing", max_time_s=20.0)
    assert sb.observation_space == v.single_observation_space
    assert sb.action_space == spaces.Discrete(4)
    o = sb.reset()
    assert o.shape == (3, 4) and o.dtype == np.float32
    terminal = []
    for _ in range(5):   # every episode truncates by the 5th step: terminal obs are vectors
        sb.step_async(np.array([0, 1, 3]))
        o, _, done, infos = sb.step_wait()
        terminal += [infos[i]["terminal_observation"] for i in np.flatnonzero(done)]
        assert o.shape == (3, 4) and o.dtype == np.float32
    assert len(terminal) >= 3 and all(t.shape == (4,) and t.dtype == np.float32 for t in terminal)
    assert infos[0]["freq_khz"] == 5.0 and infos[1]["freq_khz"] == 11.0 and infos[2]["freq_khz"] == 57.0


# ----------------------------------------------------------------------------- modes
def test_modes_action_drives_the_tables_frequency_and_duration(states):
    """Mode i of the table = the duration env's (f - 1, n - 1) action: the same step."""
    s0, _ = states
    modes = FavbotEnv(EnvConfig(action_mode="modes"))
    dur = FavbotEnv(EnvConfig(action_mode="duration"))
    assert modes.action_nvec == (4,) and modes.action_size == 1
    table = load_table("set1")
    a_m = jnp.arange(N, dtype=jnp.int32) % 4                 # STRAIGHT, LEFT, RIGHT, SEARCH, ...
    a_d = jnp.asarray(mode_actions("set1"))[a_m]              # (f - 1, n - 1) of those modes
    for m in Mode:
        assert mode_actions("set1")[m].tolist() == [table[m].freq_khz - 1, table[m].duration_units - 1]
    sm = jax.jit(jax.vmap(modes.step))(s0, a_m)
    sd = jax.jit(jax.vmap(dur.step))(s0, a_d)
    want_f = [table[Mode(int(i))].freq_khz for i in a_m]
    assert sm.metrics["freq_khz"].tolist() == want_f
    np.testing.assert_allclose(sm.metrics["duration_s"], [table[Mode(int(i))].duration_s for i in a_m],
                               rtol=1e-6)
    np.testing.assert_allclose(sm.metrics["duration_s"], sd.metrics["duration_s"], rtol=1e-6)
    np.testing.assert_allclose(sm.pipeline_state.pose, sd.pipeline_state.pose, rtol=1e-5, atol=1e-5)
    np.testing.assert_allclose(sm.metrics["time_s"], sd.metrics["time_s"], rtol=1e-6)
    np.testing.assert_allclose(sm.reward, sd.reward, rtol=1e-4, atol=1e-5)
    assert not sm.metrics["invalid_action"].any()
    bad = jax.jit(jax.vmap(modes.decode_action))(jnp.array([-1, 4, 7, 3], jnp.int32))
    assert bad[2].tolist() == [True, True, True, False]
    # another table: its settings, in Mode order
    freq, dur_s = EnvConfig(action_mode="modes", modes_table="set2").modes_arrays()
    t2 = load_table("set2")
    assert freq.tolist() == [t2[m].freq_khz for m in Mode]
    np.testing.assert_allclose(dur_s, [t2[m].duration_s for m in Mode])
    g = gym.make("favbot/FAVbotModes-v0")
    assert g.action_space == spaces.Discrete(4) and g.unwrapped.cfg.modes_table == "set1"
    with pytest.raises(ValueError, match="outside the action space"):
        g.unwrapped.step(4)   # checked before any reset


# ----------------------------------------------------------------------------- observations
def test_class_obs_is_the_cnn_on_the_pixel_frame_of_the_same_state(states):
    cls = FavbotEnv(EnvConfig(observation="class"))
    params = cnn_jax.load_shipped_params()
    observe = jax.jit(jax.vmap(cls.observe))
    for s in states:
        obs = observe(s.pipeline_state)
        assert obs.shape == (N, 4) and obs.dtype == jnp.float32
        np.testing.assert_allclose(obs, cnn_jax.probabilities(params, s.obs), rtol=1e-5, atol=1e-6)
        np.testing.assert_allclose(obs.sum(-1), 1.0, atol=1e-5)


def test_bearing_obs_matches_the_true_geometry(states):
    env = FavbotEnv(EnvConfig(observation="bearing"))
    sim = states[0].pipeline_state
    # random poses around the stars: every bearing, 3..90 cm
    rng = np.random.default_rng(0)
    n = 64
    sim = jax.tree_util.tree_map(lambda x: jnp.concatenate([x] * (n // N)), sim)
    tgt = np.asarray(jax.vmap(env.target)(sim))
    r, phi = rng.uniform(3.0, 90.0, n), rng.uniform(-np.pi, np.pi, n)
    pose = np.stack([tgt[:, 0] + r * np.cos(phi), tgt[:, 1] + r * np.sin(phi),
                     phi + np.pi + rng.uniform(-np.pi, np.pi, n) * (rng.uniform(size=n) < 0.5)], 1)
    sim = sim.replace(pose=jnp.asarray(pose, jnp.float32))
    obs = np.asarray(jax.jit(jax.vmap(env.observe))(sim))
    assert obs.shape == (n, 4) and obs.dtype == np.float32
    b = np.asarray(jax.vmap(camera.bearing)(sim.pose, tgt))
    cls = jax.vmap(lambda p, t, c: camera.true_class(p, t, c, env.cam_static))(sim.pose, tgt, sim.cam)
    np.testing.assert_allclose(obs[:, 0], np.cos(b), atol=1e-6)
    np.testing.assert_allclose(obs[:, 1], np.sin(b), atol=1e-6)
    np.testing.assert_array_equal(obs[:, 2], (np.asarray(cls) != 3).astype(np.float32))
    np.testing.assert_allclose(obs[:, 3], r / 100.0, rtol=1e-4)
    assert 0 < obs[:, 2].sum() < n   # both in view and out of view occur
    # in view => the star within the 60-deg field of view (up to the camera's offset)
    assert np.all(np.abs(b[obs[:, 2] > 0]) < np.radians(40))
    # the env's own metrics agree on the first, unmodified states
    s0 = states[0]
    obs0 = np.asarray(jax.jit(jax.vmap(env.observe))(s0.pipeline_state))
    np.testing.assert_allclose(np.arctan2(obs0[:, 1], obs0[:, 0]), s0.metrics["bearing_rad"], atol=1e-5)
    np.testing.assert_allclose(obs0[:, 3] * 100.0, s0.metrics["distance_cm"], rtol=1e-5)


# ----------------------------------------------------------------------------- errors
def test_bad_values_are_named_with_the_choices():
    with pytest.raises(ConfigError, match=r"observation 'rgb' is not one of \['pixels', 'class', 'bearing'\]"):
        EnvConfig(observation="rgb")
    with pytest.raises(ConfigError, match=r"'rgb' is not one of \['pixels', 'class', 'bearing'\]"):
        from_dict(EnvConfig, {"observation": "rgb"})
    with pytest.raises(ConfigError, match="action_mode 'mode'.*'modes'"):
        EnvConfig(action_mode="mode")
    with pytest.raises(ConfigError, match=r"modes_table 'set9'.*set1.*set2"):
        EnvConfig(action_mode="modes", modes_table="set9")
    with pytest.raises(ConfigError, match=r"modes_table 'set9'"):  # the env params carry it always
        EnvConfig(modes_table="set9")
    with pytest.raises(ConfigError, match="observation"):
        gym.make("favbot/FAVbot-v0", observation="frame")
    from favbot_rl.agents.config import PPOConfig

    with pytest.raises(ConfigError, match=r"ppo.observation 'x' is not one of"):
        PPOConfig(observation="x")


# ----------------------------------------------------------------------------- training
TINY = dict(num_envs=8, num_steps=8, minibatches=2, epochs=1, updates_per_chunk=2,
            total_timesteps=2 * 64, max_time_s=30.0, hidden=16)


def test_train_configs_select_observation_and_modes(tmp_path):
    from favbot_rl.agents.config import PPOConfig, load_ppo_config, resolve_env_config

    (tmp_path / "t.yaml").write_text("env_id: favbot/FAVbot-v0\nobservation: bearing\n"
                                     "action_mode: modes\nmodes_table: set2\nnum_envs: 8\n")
    env_cfg = resolve_env_config(load_ppo_config(tmp_path / "t.yaml"))
    assert (env_cfg.observation, env_cfg.action_mode, env_cfg.modes_table) == ("bearing", "modes", "set2")
    assert resolve_env_config(PPOConfig(env_id="favbot/FAVbotModes-v0")).action_mode == "modes"
    assert resolve_env_config(PPOConfig()) == EnvConfig()   # unset: the env config's own
    (tmp_path / "bad.yaml").write_text("observation: frame\n")
    with pytest.raises(ConfigError, match="observation.*'frame'.*pixels"):
        load_ppo_config(tmp_path / "bad.yaml")


@pytest.fixture(scope="module")
def tiny_run(tmp_path_factory):
    """A 2-update PPO run on observation bearing x action_mode modes, saved as a run dir."""
    from favbot_rl.agents import ppo
    from favbot_rl.agents.config import PPOConfig, resolve_env_config
    from favbot_rl.config import save

    out = tmp_path_factory.mktemp("tiny") / "run"
    cfg = PPOConfig(observation="bearing", action_mode="modes", **TINY)
    env_cfg = resolve_env_config(cfg)
    trainer = ppo.make_trainer(cfg, env_cfg)
    runner, rows = ppo.train_loop(cfg, env_cfg, out, progress=False, trainer=trainer)
    save(cfg, out / "config.yaml")          # as favbot-rl train writes them
    save(env_cfg, out / "env_config.yaml")
    return cfg, env_cfg, trainer, runner, rows, out


@pytest.mark.slow
def test_tiny_ppo_on_bearing_and_modes_is_deterministic(tiny_run, tmp_path):
    from favbot_rl.agents import ppo

    cfg, env_cfg, trainer, a, rows, _ = tiny_run
    assert trainer.network.torso == "mlp"
    b, _ = ppo.train_loop(cfg, env_cfg, tmp_path / "again", progress=False, trainer=trainer)
    assert int(a.update) == 2 and len(rows) == 2 and np.isfinite(rows[-1]["loss/total"])
    params = a.params["params"]
    assert set(params) == {"mlp1", "mlp2", "pi0", "value"} and params["pi0"]["kernel"].shape == (16, 4)
    la, lb = jax.tree_util.tree_leaves(a), jax.tree_util.tree_leaves(b)
    assert len(la) == len(lb) and all(np.array_equal(x, y) for x, y in zip(la, lb))
    other = trainer.init(jax.random.PRNGKey(1))
    assert not np.array_equal(other.params["params"]["pi0"]["kernel"], a.params["params"]["pi0"]["kernel"])


def test_tiny_policy_loads_and_evaluates_on_the_tables_modes(tiny_run):
    from favbot_rl.analysis.evaluate import evaluate
    from favbot_rl.control.learned import load_policy, policy_controller

    *_, out = tiny_run
    pol = load_policy(out)   # env_config.yaml carries observation and action_mode
    assert (pol.env_cfg.observation, pol.env_cfg.action_mode) == ("bearing", "modes")
    ctrl, _ = policy_controller(out)
    metrics, ro = evaluate(ctrl, "set1", episodes=4, seed=0, env_cfg=pol.env_cfg, max_cycles=4,
                           return_rollout=True, record_frames=True)
    assert metrics["episodes"] == 4 and ro.frames.shape == (4, 5, 30, 40)
    table = load_table("set1")
    settings = {(float(s.freq_khz), s.duration_s) for s in (table[m] for m in Mode)}
    used = {(float(f), round(float(d), 3)) for f, d in zip(ro.freq_khz.ravel(), ro.duration_s.ravel()) if f > 0}
    assert used and used <= settings   # the policy drives only the table's modes


def test_class_observation_traces_through_ppo_with_the_mlp_torso():
    from favbot_rl.agents import ppo
    from favbot_rl.agents.config import PPOConfig, resolve_env_config

    cfg = PPOConfig(observation="class", **{**TINY, "total_timesteps": 64, "updates_per_chunk": 1})
    trainer = ppo.make_trainer(cfg, resolve_env_config(cfg))
    runner = jax.eval_shape(trainer.init, jax.random.PRNGKey(0))   # traced, not compiled
    assert runner.env_state.obs.shape == (8, 4) and runner.env_state.obs.dtype == jnp.float32
    assert runner.params["params"]["pi0"]["kernel"].shape == (16, 100)
    new, metrics = jax.eval_shape(trainer.update, runner)
    assert new.env_state.obs.shape == (8, 4) and metrics["loss/total"].shape == ()
