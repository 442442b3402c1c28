"""A recurrent policy as a controller: it exports and loads (``info.json`` says recurrent and
its GRU size), and the closed loop of ``evaluate`` carries its GRU state from cycle to cycle
of each episode, from zeros at the episode's start: the actions equal a hand-written loop of
the greedy step, and differ from the same policy with its memory wiped every cycle."""

from __future__ import annotations

import json

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from favbot_rl import cli
from favbot_rl.agents import checkpoint, ppo
from favbot_rl.agents.config import load_ppo_config, resolve_env_config
from favbot_rl.analysis.evaluate import evaluate
from favbot_rl.config import save
from favbot_rl.control import learned
from favbot_rl.control.learned import (export_policy, greedy_recurrent_env_action, load_policy,
                                       policy_controller)
from favbot_rl.control.table import make_policy
from favbot_rl.envs.core import FavbotEnv

EPISODES, CYCLES, SEED = 4, 6, 11


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    """A run directory of a recurrent frequency+duration policy at its initial params (the
    heads scaled up so that the greedy action depends on the GRU state)."""
    cfg = load_ppo_config("easy", env_id="favbot/FAVbotDuration-v0", num_envs=8, num_steps=4,
                          minibatches=2, total_timesteps=64, recurrent=True, gru_size=8, hidden=16,
                          channels=(4, 8))
    env_cfg = resolve_env_config(cfg)
    runner = ppo.make_trainer(cfg, env_cfg).init(jax.random.PRNGKey(0))
    p = jax.tree_util.tree_map(lambda x: x, runner.params)
    for head in ("pi0", "pi1"):
        p["params"][head]["kernel"] = p["params"][head]["kernel"] * 300.0
    out = tmp_path_factory.mktemp("recurrent_run")
    save(cfg, out / "config.yaml")
    save(env_cfg, out / "env_config.yaml")
    checkpoint.save(out / "checkpoints", runner._replace(params=p), {"update": 0})
    return out


def test_export_round_trip_says_recurrent(run_dir, tmp_path, monkeypatch, capsys):
    pol = load_policy(run_dir)
    assert pol.cfg.recurrent and pol.cfg.gru_size == 8
    monkeypatch.setattr(learned, "POLICY_ROOT", tmp_path)   # a shipped-policy folder of our own
    shipped = export_policy(run_dir, tmp_path / "rec-test", {"description": "test"})
    info = json.loads((shipped / "info.json").read_text())
    assert info == {"description": "test", "recurrent": True, "gru_size": 8}
    assert cli.main(["policies"]) == 0
    assert "rec-test\tfavbot/FAVbotDuration-v0\t[recurrent, GRU 8] test" in capsys.readouterr().out
    again = load_policy("rec-test")   # by name, as evaluate --policy does
    assert again.name == "rec-test"
    assert again.cfg.recurrent and again.info["gru_size"] == 8
    for a, b in zip(jax.tree_util.tree_leaves(pol.params), jax.tree_util.tree_leaves(again.params)):
        np.testing.assert_array_equal(a, b)


def test_closed_loop_carries_the_state_from_zeros(run_dir):
    ctrl, pol = policy_controller(run_dir)
    assert ctrl.init_memory is not None
    with pytest.raises(ValueError, match="has memory"):
        make_policy(ctrl, None, "set1")
    kw = dict(scenario=pol.env_cfg.scenario, env_cfg=pol.env_cfg, max_cycles=CYCLES, return_rollout=True)
    _, ro = evaluate(ctrl, "set1", EPISODES, SEED, **kw)

    # the same episodes by hand: the evaluate loop's reset keys, the greedy step, the state
    # carried (and, to show the equality could fail, wiped before every cycle)
    env = FavbotEnv(pol.env_cfg.replace(action_mode="duration"))
    k_reset, _ = jax.random.split(jax.random.PRNGKey(SEED))
    start = jax.jit(jax.vmap(env.reset, in_axes=(0, None)))(jax.random.split(k_reset, EPISODES), env.default_params)
    step = jax.jit(greedy_recurrent_env_action(ppo.make_network(pol.cfg, pol.env_cfg), pol.env_cfg))
    env_step = jax.jit(jax.vmap(env.step))

    def by_hand(carry_state: bool) -> np.ndarray:
        state, h = start, jnp.zeros((EPISODES, pol.cfg.gru_size))
        active, freq = np.ones(EPISODES, bool), np.zeros((EPISODES, CYCLES), np.float32)
        for t in range(CYCLES):
            a, h_new = step(pol.params, state.obs, h if carry_state else jnp.zeros_like(h))
            h = h_new
            state = env_step(state, a)
            freq[:, t] = np.where(active, np.asarray(a[:, 0] + 1, np.float32), 0.0)
            active &= np.asarray(state.done) == 0
        return freq

    np.testing.assert_array_equal(ro.freq_khz, by_hand(True))
    assert not np.array_equal(ro.freq_khz, by_hand(False))
