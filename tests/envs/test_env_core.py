"""The brax environment: control cycle, reward, termination, fresh auto-reset, determinism."""

import dataclasses

import chex
import jax
import jax.numpy as jnp
import numpy as np
import pytest

from favbot_rl import camera
from favbot_rl import config as cfgio
from favbot_rl.envs.config import EnvConfig, ScenarioConfig
from favbot_rl.envs.core import FavbotEnv
from favbot_rl.envs.scenario import fixed_scenario
from favbot_rl.envs.wrappers import AutoReset
from favbot_rl.physics import fastrng
from favbot_rl.physics.energy import piezo_power_w
from favbot_rl.physics.params import ElectricalConfig, load_robot

N = 8


@pytest.fixture(scope="module")
def env():
    return FavbotEnv()


@pytest.fixture(scope="module")
def batched(env):
    wrapped = AutoReset(env, N)
    return wrapped, jax.jit(wrapped.reset), jax.jit(wrapped.step)


def _rollout(batched, seed, steps=12):
    wrapped, reset, step = batched
    state = reset(jax.random.PRNGKey(seed))
    obs, rew = [state.obs], []
    for t in range(steps):
        state = step(state, jnp.full((N,), (7 * t + seed) % 100, jnp.int32))
        obs.append(state.obs)
        rew.append(state.reward)
    return np.stack(obs), np.stack(rew), state


def test_one_step_is_one_control_cycle(env):
    state = jax.jit(env.reset)(jax.random.PRNGKey(0))
    assert state.obs.shape == (30, 40) and state.obs.dtype == jnp.uint8
    nxt = jax.jit(env.step)(state, jnp.int32(4))       # 5 kHz for 1 s, then 3.59 +- 0.12 s of vision
    t = float(nxt.metrics["time_s"])
    assert 1.0 + 3.59 - 0.6 < t < 1.0 + 3.59 + 0.6
    assert float(nxt.metrics["freq_khz"]) == 5.0 and float(nxt.metrics["duration_s"]) == 1.0
    moved = np.linalg.norm(np.asarray(nxt.pipeline_state.pose[:2] - state.pipeline_state.pose[:2]))
    assert 1.5 < moved < 6.0                            # ~3.5 cm/s for 1 s
    terms = sum(float(nxt.metrics[k]) for k in ("reward/progress", "reward/time", "reward/success"))
    assert terms == pytest.approx(float(nxt.reward), abs=1e-5)
    # energy: 0.807 W always, camera 0.375 W while looking, piezo while driving
    vision = t - 1.0
    expect = 0.807 * t + 0.375 * vision + float(piezo_power_w(5.0, env.nominal)) * 1.0
    assert float(nxt.metrics["energy_j"]) == pytest.approx(expect, rel=1e-4)


def test_piezo_power_matches_table_iii_and_follows_the_robots_voltage():
    robot = load_robot("favbot")
    assert float(piezo_power_w(1.0, robot.params())) == pytest.approx(0.004, abs=3e-4)
    assert float(piezo_power_w(100.0, robot.params())) == pytest.approx(0.020, abs=2e-3)
    # a 12 V robot moves at half drive and is charged a quarter of the piezo power
    half = robot.replace(voltage_v=12.0).params()
    assert float(piezo_power_w(9.0, half)) == pytest.approx(float(piezo_power_w(9.0, robot.params())) / 4, rel=1e-5)


def test_same_seed_bitwise_identical_and_seeds_differ(batched):
    o1, r1, _ = _rollout(batched, 3)
    o2, r2, _ = _rollout(batched, 3)
    np.testing.assert_array_equal(o1, o2)
    np.testing.assert_array_equal(r1, r2)
    o3, _, _ = _rollout(batched, 4)
    assert not np.array_equal(o1, o3)


@pytest.mark.slow
def test_no_prng_key_reuse(env):
    with jax.debug_key_reuse(True):            # typed keys: the checker tracks them
        state = env.reset(jax.random.key(1))
        state = env.step(state, jnp.int32(8))
        env.step(state, jnp.int32(56))


def test_step_compiles_once_per_shape(env):
    step = chex.assert_max_traces(n=1)(lambda s, a: env.step(s, a))
    jstep = jax.jit(step)
    state = env.reset(jax.random.PRNGKey(2))
    for a in (1, 8, 58, 99):
        state = jstep(state, jnp.int32(a))
    chex.clear_trace_counter()


#: an env config that differs from the default in numbers only (and a robot of another budget)
NUMBERS = dict(vision_s=1.0, vision_std_s=0.0, reward_time=0.5, reward_progress=2.0, success_radius_cm=6.0,
               max_time_s=100.0, duration_s=2.0, scenario=ScenarioConfig(distance_cm=(25.0, 26.0)))


def test_numeric_env_fields_are_traced_and_compile_once(env, tmp_path):
    cfgio.save(load_robot("favbot").replace(electrical=ElectricalConfig(mcu_w=2.0)), tmp_path / "bot.yaml")
    other = FavbotEnv(EnvConfig(robot=str(tmp_path / "bot.yaml"), **NUMBERS))
    assert other.static == env.static
    differ = jax.tree_util.tree_map(lambda x, y: bool(np.any(np.asarray(x) != np.asarray(y))),
                                    other.default_params, env.default_params)
    assert any(jax.tree_util.tree_leaves(differ))
    reset = jax.jit(chex.assert_max_traces(n=1)(lambda k, p: env.reset(k, p)))
    step = jax.jit(chex.assert_max_traces(n=1)(lambda s, a: env.step(s, a)))
    a = step(reset(jax.random.PRNGKey(3), env.default_params), jnp.int32(4))
    b = step(reset(jax.random.PRNGKey(3), other.default_params), jnp.int32(4))
    chex.clear_trace_counter()
    # the other numbers took effect: 2 s drive + exactly 1 s vision, 10 x the time cost, more power
    assert float(b.metrics["time_s"]) == pytest.approx(3.0) and float(a.metrics["time_s"]) > 4.0
    assert float(b.metrics["duration_s"]) == 2.0 and float(a.metrics["duration_s"]) == 1.0
    assert float(b.metrics["reward/time"]) == pytest.approx(-1.5)
    assert float(b.metrics["energy_j"]) > 2.0 * 3.0
    d0 = np.linalg.norm(np.asarray(b.pipeline_state.targets[0, :2]))
    assert 25.0 <= d0 <= 26.0


@pytest.mark.slow
def test_a_batch_mixes_env_params(env):
    latency = jnp.array([0.5, 3.59, 10.0], jnp.float32)
    params = jax.vmap(lambda v: env.default_params.replace(vision_s=v, vision_std_s=jnp.float32(0.0)))(latency)
    wrapped = AutoReset(env, 3)
    state = jax.jit(wrapped.reset)(jax.random.PRNGKey(0), params)
    state = jax.jit(wrapped.step)(state, jnp.full((3,), 4, jnp.int32))
    np.testing.assert_allclose(np.asarray(state.metrics["time_s"]), 1.0 + np.asarray(latency), rtol=1e-6)


def test_invalid_action_is_clipped_and_flagged(env):
    state = env.reset(jax.random.PRNGKey(0))
    bad = jax.jit(env.step)(state, jnp.int32(100))
    assert float(bad.metrics["invalid_action"]) == 1.0 and float(bad.metrics["freq_khz"]) == 100.0
    ok = jax.jit(env.step)(state, jnp.int32(99))
    assert float(ok.metrics["invalid_action"]) == 0.0


def test_duration_actions_decode():
    env = FavbotEnv(EnvConfig(action_mode="duration"))
    f, d, bad = env.decode_action(jnp.array([56, 19]))
    assert (float(f), round(float(d), 3), bool(bad)) == (57.0, 2.0, False)
    flat = FavbotEnv(EnvConfig(action_mode="duration_flat"))
    f, d, bad = flat.decode_action(jnp.int32(8 * 50 + 9))
    assert (float(f), round(float(d), 3), bool(bad)) == (9.0, 1.0, False)
    assert bool(flat.decode_action(jnp.int32(5000))[2])


def test_reaching_the_star_terminates_with_bonus(env):
    gen = fixed_scenario([0.0, 0.0, 0.0], [5.0, 0.0, np.pi], env.nominal)
    close = FavbotEnv(EnvConfig(), generator=gen)
    state = close.reset(jax.random.PRNGKey(0))
    state = jax.jit(close.step)(state, jnp.int32(4))     # 5 kHz straight for 1 s: ~3.5 cm
    assert float(state.done) == 1.0 and float(state.metrics["success"]) == 1.0
    assert float(state.metrics["reward/success"]) == close.cfg.reward_success
    assert float(state.info["truncation"]) == 0.0


@pytest.mark.parametrize("mode", ["upright", "floor"])
def test_a_drive_through_the_star_reaches_it(env, tmp_path, mode):
    """Success is tested along the whole drive: 5 kHz for 5 s passes a star 8 cm ahead (the
    robot would end ~13 cm on). The mission ends when the radius is entered, there: no
    vision pause."""
    cfgio.save(dataclasses.replace(camera.load_camera("default"), mode=mode), tmp_path / "cam.yaml")
    gen = fixed_scenario([0.0, 0.0, 0.0], [8.0, 0.0, np.pi], env.nominal)
    e = FavbotEnv(EnvConfig(action_mode="duration", camera=str(tmp_path / "cam.yaml")), generator=gen)
    s0 = e.reset(jax.random.PRNGKey(1))
    s1 = jax.jit(e.step)(s0, jnp.array([4, 49], jnp.int32))       # 5 kHz for 5.0 s
    assert float(s1.metrics["success"]) == 1.0 and float(s1.done) == 1.0
    assert float(s1.metrics["touched"]) == 1.0
    t = float(s1.metrics["time_s"])
    assert 0.5 < t < 5.0                                            # inside the drive, no vision
    # the mission ends where the path enters the radius (a floor star is driven over only
    # when it is not the mission's end: a moving star before its last placement)
    assert float(s1.metrics["distance_cm"]) == pytest.approx(e.cfg.success_radius_cm, abs=1e-3)
    assert float(s1.pipeline_state.pose[0]) == pytest.approx(8.0 - e.cfg.success_radius_cm, abs=0.3)
    # the same drive, but checked only at its end, would have missed: it ends past the radius
    far = FavbotEnv(EnvConfig(action_mode="duration"), generator=fixed_scenario(
        [0.0, 0.0, 0.0], [60.0, 0.0, np.pi], env.nominal))
    end = jax.jit(far.step)(far.reset(jax.random.PRNGKey(1)), jnp.array([4, 49], jnp.int32))
    assert float(end.pipeline_state.pose[0]) > 8.0 + e.cfg.success_radius_cm


def test_mission_time_limit_truncates(env):
    short = FavbotEnv(EnvConfig(max_time_s=4.0))
    state = short.reset(jax.random.PRNGKey(0))
    state = jax.jit(short.step)(state, jnp.int32(40))    # a dead band: no motion
    assert float(state.done) == 1.0 and float(state.info["truncation"]) == 1.0


def test_moving_target_is_replaced(env):
    moving = FavbotEnv(EnvConfig(scenario=ScenarioConfig(moves=2, move_every_s=9.0)))
    state = moving.reset(jax.random.PRNGKey(5))
    first = np.asarray(moving.target(state.pipeline_state))
    step = jax.jit(moving.step)
    for _ in range(3):                                   # ~13.8 s > 9 s
        state = step(state, jnp.int32(40))
    assert not np.allclose(np.asarray(moving.target(state.pipeline_state)), first)
    assert state.pipeline_state.targets.shape == (3, 3)


@pytest.mark.slow
def test_auto_reset_draws_a_fresh_scenario():
    env = FavbotEnv(EnvConfig(max_time_s=4.0))          # every step ends the episode
    wrapped = AutoReset(env, 4)
    state = jax.jit(wrapped.reset)(jax.random.PRNGKey(0))
    step = jax.jit(wrapped.step)
    targets = [np.asarray(state.pipeline_state.targets[:, 0])]
    for _ in range(3):
        state = step(state, jnp.zeros((4,), jnp.int32))
        assert np.all(np.asarray(state.done) == 1.0)
        targets.append(np.asarray(state.pipeline_state.targets[:, 0]))
    targets = np.stack(targets)                           # (4 episodes, 4 envs, 3)
    assert len({tuple(np.round(t.ravel(), 4)) for t in targets}) == 4
    assert np.all(np.asarray(state.info["episode_length"]) == 1.0)


@pytest.mark.slow
def test_obs_finite_and_metrics_present(batched):
    obs, rew, state = _rollout(batched, 9, steps=4)
    assert np.all(np.isfinite(rew))
    for key in ("distance_cm", "bearing_rad", "time_s", "energy_j", "success", "freq_khz"):
        assert key in state.metrics and np.all(np.isfinite(np.asarray(state.metrics[key])))


def test_a_step_draws_the_same_numbers_whichever_kick_slots_it_asks_for():
    """``draws(sim, slots)`` gives the first ``slots`` kicks of each piece of ``draws(sim)`` and
    all its other numbers, bit for bit (the counter hash is indexed, not sequential), with
    several pieces per drive too; and ``fastrng`` at an index array gives its numbers there."""
    for substep in (5.0, 0.7):
        e = FavbotEnv(EnvConfig(action_mode="duration", substep_s=substep))
        sims = jax.vmap(e.reset_sim)(jax.random.split(jax.random.PRNGKey(1), 8))
        sims = sims.replace(steps=sims.steps + jnp.arange(8))
        (whole, idle, vis), (few, idle3, vis3) = jax.vmap(e.draws)(sims), jax.vmap(lambda s: e.draws(s, 3))(sims)
        assert whole.gaps.shape[1:] == (e.static.pieces, e.static.kick_slots) and few.gaps.shape[2] == 3
        for a, b in ((few.gaps, whole.gaps[..., :3]), (few.kicks, whole.kicks[..., :3]), (few.normals, whole.normals),
                     (few.contacts, whole.contacts), (idle3, idle), (vis3, vis)):
            np.testing.assert_array_equal(np.asarray(a), np.asarray(b))
        assert len(np.unique(np.asarray(whole.kicks))) > 0.99 * whole.kicks.size    # not one number repeated
    at = np.array([5, 0, 17])
    for fn in (fastrng.normals, fastrng.uniforms, fastrng.words):
        np.testing.assert_array_equal(np.asarray(fn(7, 3, at, stream=1)), np.asarray(fn(7, 3, 18, stream=1))[at])
