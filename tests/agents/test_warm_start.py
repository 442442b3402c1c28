"""``train --init-from``: a run that starts from a policy's params (fine-tuning), not a random
init; a different network or an SB3 policy is refused with the leaf or the kind named."""

from __future__ import annotations

import jax
import numpy as np
import pytest

from favbot_rl.agents import ppo
from favbot_rl.agents.config import load_ppo_config, resolve_env_config
from favbot_rl.cli.train import init_params
from favbot_rl.control.learned import load_policy

TINY = dict(num_envs=4, num_steps=2, minibatches=1, epochs=1, updates_per_chunk=1, total_timesteps=8)


def _runner(**kw):
    cfg = load_ppo_config("static_duration_fast", **TINY, **kw)
    return ppo.make_trainer(cfg, resolve_env_config(cfg)).init(jax.random.PRNGKey(0))


def test_warm_start_takes_the_policys_params_and_keeps_the_rest():
    runner = _runner()
    warm = ppo.warm_start(runner, init_params("ppo-freq-duration"), "ppo-freq-duration")
    got, want = jax.tree_util.tree_leaves(warm.params), jax.tree_util.tree_leaves(load_policy("ppo-freq-duration").params)
    assert len(got) == len(want) and all(np.array_equal(np.asarray(a), np.asarray(b)) for a, b in zip(got, want))
    assert not all(np.array_equal(np.asarray(a), np.asarray(b))
                   for a, b in zip(got, jax.tree_util.tree_leaves(runner.params)))     # not the random init
    assert warm.update == runner.update and warm.opt_state is runner.opt_state


def test_warm_start_refuses_another_network_naming_the_leaf():
    with pytest.raises(ValueError, match=r"init_from 'ppo-freq-duration': \['params'\]\S+ is float32\[64, 100\], "
                                         r"this run's network has float32\[32, 100\]"):
        ppo.warm_start(_runner(hidden=32), init_params("ppo-freq-duration"), "ppo-freq-duration")
    with pytest.raises(ValueError, match="Stable-Baselines3"):
        init_params("ppo-sb3")
    with pytest.raises(ValueError, match="pass its params"):     # a config naming one, but no params
        cfg = load_ppo_config("static_duration_fast", **TINY, init_from="ppo-freq-duration")
        ppo.train_loop(cfg, resolve_env_config(cfg), "unused")


def test_cli_refuses_init_from_with_resume_an_unknown_policy_and_sb3(tmp_path, capsys):
    from favbot_rl.cli import main

    assert main(["train", "--init-from", "no-such-policy", "--out", str(tmp_path / "a")]) == 2
    assert main(["train", "--algo", "ppo-sb3", "--init-from", "ppo-freq", "--out", str(tmp_path / "b")]) == 2
    err = capsys.readouterr().err
    assert "no-such-policy" in err and "ppo-freq-duration" in err     # the shipped ones listed
    assert "--init-from is for --algo ppo-jax" in err
    assert not (tmp_path / "a").exists() and not (tmp_path / "b").exists()   # nothing claimed
