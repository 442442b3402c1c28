"""``PPOConfig.gru_prev_action``: the GRU also reads the previous action (RL^2's input). The
action input is -1 (no action) at every episode's start and the previous step's action
otherwise, the loss's re-run over a rollout reproduces the rollout's policy only with those
inputs, a resumed run is bit-identical, and the trained policy loads and evaluates with its
(GRU state, previous action) memory carried."""

from __future__ import annotations

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from favbot_rl.agents import checkpoint, losses, ppo
from favbot_rl.agents.config import PPOConfig, load_ppo_config, resolve_env_config
from favbot_rl.config import ConfigError

TINY = dict(num_envs=8, num_steps=4, minibatches=2, updates_per_chunk=2, total_timesteps=8 * 4 * 4,
            recurrent=True, gru_prev_action=True, gru_size=8, hidden=16, channels=(4, 8), max_time_s=8.5)


def _tree_equal(a, b) -> bool:
    la, lb = jax.tree_util.tree_leaves(a), jax.tree_util.tree_leaves(b)
    return len(la) == len(lb) and all(np.array_equal(np.asarray(x), np.asarray(y)) for x, y in zip(la, lb))


@pytest.fixture(scope="module")
def tiny():
    cfg = load_ppo_config("easy", env_id="favbot/FAVbotDuration-v0", **TINY)
    env_cfg = resolve_env_config(cfg)
    trainer = ppo.make_trainer(cfg, env_cfg)
    runner = trainer.init(jax.random.PRNGKey(3))
    env_state, hidden, prev, traj = jax.jit(trainer.rollout)(runner)
    return cfg, env_cfg, trainer, runner, (env_state, (hidden, prev), traj)


def test_action_input_is_the_previous_action_and_minus_one_at_starts(tiny):
    cfg, _, trainer, runner, (_, (hidden, prev), traj) = tiny
    assert trainer.network.prev_action and "gru_a" in runner.params["params"]
    p, a, done = np.asarray(traj.prev_action), np.asarray(traj.action), np.asarray(traj.done) > 0
    assert p.shape == a.shape == (cfg.num_steps, cfg.num_envs, 2)
    assert np.all(p[0] == -1)                                   # a fresh run: no previous action
    assert done[:-1].any() and (~done[:-1]).any()
    assert np.all(p[1:][done[:-1]] == -1)                       # after a done step: none
    assert np.array_equal(p[1:][~done[:-1]], a[:-1][~done[:-1]])   # otherwise: the last one taken
    last = np.asarray(prev)
    assert np.all(last[done[-1]] == -1) and np.array_equal(last[~done[-1]], a[-1][~done[-1]])


def test_loss_rerun_reproduces_the_rollout_policy_only_with_the_action_inputs(tiny):
    _, _, trainer, runner, (_, _, traj) = tiny
    starts = ppo.episode_starts(traj.done)
    logits, value, _ = trainer.network.apply(runner.params, traj.obs, traj.hidden[0], starts, traj.prev_action)
    np.testing.assert_allclose(losses.multi_log_prob(logits, traj.action), traj.log_prob, atol=2e-5)
    np.testing.assert_allclose(value, traj.value, atol=2e-5)
    blind, _, _ = trainer.network.apply(runner.params, traj.obs, traj.hidden[0], starts,
                                        jnp.full_like(traj.prev_action, -1))
    assert np.abs(np.asarray(losses.multi_log_prob(blind, traj.action) - traj.log_prob)).max() > 1e-4


def test_resume_is_bit_identical(tiny, tmp_path):
    cfg, env_cfg, trainer, _, _ = tiny
    kw = dict(progress=False, trainer=trainer)
    straight, rows = ppo.train_loop(cfg, env_cfg, tmp_path / "a", max_chunks=2, **kw)
    assert straight.prev_action.shape == (cfg.num_envs, 2) and straight.prev_action.dtype == jnp.int32
    ppo.train_loop(cfg, env_cfg, tmp_path / "b", max_chunks=1, **kw)
    info = checkpoint.check(checkpoint.latest(tmp_path / "b" / "checkpoints"))
    assert ".prev_action" in [r["path"] for r in info["leaves"]]
    resumed, rows_b = ppo.train_loop(cfg, env_cfg, tmp_path / "b", resume=True, max_chunks=1, **kw)
    assert _tree_equal(straight, resumed)
    assert rows_b[-1]["loss/total"] == rows[-1]["loss/total"]


def test_policy_loads_and_evaluates_with_its_memory(tiny, tmp_path):
    from favbot_rl.analysis.evaluate import evaluate
    from favbot_rl.control.learned import export_policy, policy_controller

    from favbot_rl.config import save

    cfg, env_cfg, trainer, _, _ = tiny
    save(cfg, tmp_path / "run" / "config.yaml")
    save(env_cfg, tmp_path / "run" / "env_config.yaml")
    ppo.train_loop(cfg, env_cfg, tmp_path / "run", max_chunks=1, progress=False, trainer=trainer)
    ckpt = sorted((tmp_path / "run" / "checkpoints").glob("ckpt_*.npz"))[-1]
    export_policy(ckpt, tmp_path / "pol", {"kind": "test"})
    ctrl, pol = policy_controller(tmp_path / "pol")
    h, prev = ctrl.init_memory(3)
    assert h.shape == (3, cfg.gru_size) and np.all(np.asarray(prev) == -1)
    a = evaluate(ctrl, "set1", 4, 0, pol.env_cfg.scenario, pol.env_cfg)
    b = evaluate(ctrl, "set1", 4, 0, pol.env_cfg.scenario, pol.env_cfg)
    assert a["success_rate"] == b["success_rate"] and a["cycles"] == b["cycles"]   # same seed, same result


def test_prev_action_needs_the_gru():
    with pytest.raises(ConfigError, match="gru_prev_action needs recurrent"):
        PPOConfig(gru_prev_action=True)
