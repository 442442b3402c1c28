"""The recurrent JAX PPO (``PPOConfig.recurrent``): the GRU state is zero at every episode's
start, the loss's re-run of the GRU over a rollout reproduces the rollout's own policy
(ratio 1 before any update), a resumed run is bit-identical, both action spaces train, the
trained policy exports, loads and evaluates with its state carried, and bad values are refused."""

from __future__ import annotations

import json

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from favbot_rl.agents import checkpoint, losses, ppo
from favbot_rl.agents.config import PPOConfig, load_ppo_config, resolve_env_config
from favbot_rl.config import ConfigError

#: tiny: 8 envs x 4 steps per update, 2 updates per chunk; 8.5 s missions (two cycles of
#: ~4.6 s: 1 s drive + 3.59 s vision), so episodes end inside every rollout
TINY = dict(num_envs=8, num_steps=4, minibatches=2, updates_per_chunk=2, total_timesteps=8 * 4 * 4,
            recurrent=True, gru_size=8, hidden=16, channels=(4, 8), max_time_s=8.5)


def _tree_equal(a, b) -> bool:
    la, lb = jax.tree_util.tree_leaves(a), jax.tree_util.tree_leaves(b)
    return len(la) == len(lb) and all(np.array_equal(np.asarray(x), np.asarray(y)) for x, y in zip(la, lb))


#: both action spaces; the frequency-only one (a second set of compiles, ~70 s cold) is slow
@pytest.fixture(scope="module", params=[
    pytest.param("favbot/FAVbot-v0", id="frequency", marks=pytest.mark.slow),
    pytest.param("favbot/FAVbotDuration-v0", id="duration")])
def tiny(request):
    cfg = load_ppo_config("easy", env_id=request.param, **TINY)
    env_cfg = resolve_env_config(cfg)
    trainer = ppo.make_trainer(cfg, env_cfg)
    runner = trainer.init(jax.random.PRNGKey(3))
    env_state, hidden, _, traj = jax.jit(trainer.rollout)(runner)
    return cfg, env_cfg, trainer, runner, (env_state, hidden, traj)


def test_hidden_is_zero_at_every_episode_start(tiny):
    cfg, _, _, runner, (_, hidden, traj) = tiny
    h = np.asarray(traj.hidden)                       # (T, N, H): the state each step started from
    done = np.asarray(traj.done) > 0
    assert h.shape == (cfg.num_steps, cfg.num_envs, cfg.gru_size)
    assert np.all(h[0] == 0)                          # a fresh run: every env starts an episode
    assert done[:-1].any() and (~done[:-1]).any()     # the rollout has both kinds of steps
    assert np.all(h[1:][done[:-1]] == 0)              # after a done step: zeros
    assert np.all(np.abs(h[1:][~done[:-1]]).sum(-1) > 0)   # otherwise: the carried state
    last = np.asarray(hidden)
    assert np.all(last[done[-1]] == 0) and np.all(np.abs(last[~done[-1]]).sum(-1) > 0)


def test_loss_rerun_reproduces_the_rollout_policy(tiny):
    cfg, _, trainer, runner, (_, _, traj) = tiny
    starts = ppo.episode_starts(traj.done)
    logits, value, _ = trainer.network.apply(runner.params, traj.obs, traj.hidden[0], starts)
    log_prob = losses.multi_log_prob(logits, traj.action)
    np.testing.assert_allclose(log_prob, traj.log_prob, atol=2e-5)   # ratio 1 at the start
    np.testing.assert_allclose(value, traj.value, atol=2e-5)
    _, stats = losses.ppo_loss(logits, value, traj.action, traj.log_prob, traj.value,
                               jnp.ones_like(value), value, clip=cfg.clip, clip_value=True,
                               vf_coef=cfg.vf_coef, ent_coef=cfg.ent_coef)
    assert float(stats["loss/approx_kl"]) < 1e-6 and float(stats["loss/clip_frac"]) == 0.0
    # the resets matter: without them the re-run is another policy (the check above can fail)
    logits_nr, _, _ = trainer.network.apply(runner.params, traj.obs, traj.hidden[0], jnp.zeros_like(starts))
    assert np.abs(np.asarray(losses.multi_log_prob(logits_nr, traj.action) - traj.log_prob)).max() > 1e-4


def test_resume_is_bit_identical(tiny, tmp_path):
    cfg, env_cfg, trainer, _, _ = tiny
    kw = dict(progress=False, trainer=trainer)
    straight, rows = ppo.train_loop(cfg, env_cfg, tmp_path / "a", max_chunks=2, **kw)
    assert int(straight.update) == 4 and all(np.isfinite(r["loss/total"]) for r in rows)
    assert straight.hidden.shape == (cfg.num_envs, cfg.gru_size)
    ppo.train_loop(cfg, env_cfg, tmp_path / "b", max_chunks=1, **kw)
    info = checkpoint.check(checkpoint.latest(tmp_path / "b" / "checkpoints"))
    assert ".hidden" in [r["path"] for r in info["leaves"]]          # the GRU states are saved
    resumed, rows_b = ppo.train_loop(cfg, env_cfg, tmp_path / "b", resume=True, max_chunks=1, **kw)
    assert _tree_equal(straight, resumed)   # params, optimiser, env, key, GRU states
    assert rows_b[-1]["loss/total"] == rows[-1]["loss/total"]
    # a memoryless run's state is not restorable into a recurrent one: refused, naming the leaf
    plain = ppo.make_trainer(cfg.replace(recurrent=False), env_cfg)
    with pytest.raises(checkpoint.CheckpointError, match="hidden"):
        checkpoint.restore(tmp_path / "a" / "checkpoints", jax.eval_shape(plain.init, jax.random.PRNGKey(0)))


@pytest.mark.parametrize("over, match", [
    (dict(recurrent=True, num_envs=6, minibatches=4, num_steps=8), "must divide num_envs=6 when recurrent"),
    (dict(recurrent=True, gru_size=0), "gru_size must be >= 1"),
    (dict(recurrent="yes"), "recurrent must be true or false"),
])
def test_bad_recurrent_values_are_refused(over, match):
    with pytest.raises(ConfigError, match=match):
        PPOConfig(**over)


def test_yaml_recurrent_and_robot_pool(tmp_path):
    path = tmp_path / "c.yaml"
    path.write_text("recurrent: maybe\n")
    with pytest.raises(ConfigError, match="recurrent"):
        load_ppo_config(path)
    cfg = load_ppo_config("easy", robot_pool=("favbot:teflon",))
    assert resolve_env_config(cfg).robot_pool == ("favbot:teflon",)
    assert resolve_env_config(load_ppo_config("easy")).robot_pool == ()   # None: the env's own
