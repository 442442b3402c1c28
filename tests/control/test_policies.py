"""Learned policies as controllers: a freshly trained run directory evaluates through the
CLI with the table's metrics file; unknown names list the shipped policies; every head maps
to the duration-mode action (k, j) that evaluate drives."""

from __future__ import annotations

import json

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from favbot_rl import cli
from favbot_rl.control.learned import POLICY_ROOT, export_policy, greedy_env_action, load_policy, shipped_policies
from favbot_rl.envs.config import EnvConfig
from favbot_rl.envs.core import FavbotEnv
from favbot_rl.physics.dynamics import model_version


class FakeNet:
    """``apply(params, obs) -> (logits, value)`` with logits given in ``params``."""
    def apply(self, params, obs):
        return params, jnp.zeros(obs.shape[:-2])


@pytest.mark.parametrize("mode, logits, want", [
    ("frequency", (np.eye(100)[[4, 56]],), [[4, 9], [56, 9]]),          # duration_s 1.0 -> j 9
    ("duration", (np.eye(100)[[4, 56]], np.eye(50)[[19, 0]]), [[4, 19], [56, 0]]),
    ("duration_flat", (np.eye(5000)[[4 * 50 + 19, 56 * 50]],), [[4, 19], [56, 0]]),
])
def test_every_head_maps_to_the_duration_action(mode, logits, want):
    act = greedy_env_action(FakeNet(), EnvConfig(action_mode=mode))
    got = act(logits, jnp.zeros((2, 30, 40), jnp.uint8))
    np.testing.assert_array_equal(got, want)


def test_frequency_only_policy_uses_the_env_configs_fixed_duration():
    act = greedy_env_action(FakeNet(), EnvConfig(action_mode="frequency", duration_s=2.0))
    np.testing.assert_array_equal(act((np.eye(100)[[7]],), jnp.zeros((1, 30, 40), jnp.uint8)), [[7, 19]])


@pytest.mark.slow
def test_fresh_run_directory_evaluates_through_the_cli(tmp_path, capsys):
    run = tmp_path / "run"
    assert cli.main(["train", "--config", "easy", "--timesteps", "1024", "--out", str(run),
                     "--no-progress", "--no-tensorboard"]) == 0
    pol = load_policy(run)
    assert pol.cfg.env_id == "favbot/FAVbot-v0" and pol.env_cfg.action_mode == "frequency"
    out = tmp_path / "eval"
    assert cli.main(["evaluate", "--controller", "policy", "--policy", str(run), "--episodes", "3",
                     "--seed", "1000", "--scenario", "static", "--out", str(out)]) == 0
    m = json.loads((out / "metrics.json").read_text())
    for k in ("success_rate", "mission_time_s", "energy_j", "cycles", "final_distance_cm"):
        assert k in m
    assert m["episodes"] == 3 and m["policy_fixed_duration_s"] == 1.0
    assert m["controller"].startswith("policy:")
    assert "success" in capsys.readouterr().out
    # exported as a shipped-policy directory: same params, config, learning curve
    shipped = export_policy(run, tmp_path / "shipped", {"description": "test"})
    again = load_policy(shipped)
    for a, b in zip(jax.tree_util.tree_leaves(pol.params), jax.tree_util.tree_leaves(again.params)):
        np.testing.assert_array_equal(a, b)
    assert again.cfg == pol.cfg and again.env_cfg == pol.env_cfg and again.info["description"] == "test"
    assert json.loads((shipped / "learning_curve.json").read_text())["rows"][-1]["update"] == 1
    one = sorted((run / "checkpoints").glob("ckpt_*.npz"))[-1]
    assert load_policy(one).name == str(one)


def test_unknown_policy_lists_the_shipped_ones(tmp_path, capsys):
    rc = cli.main(["evaluate", "--controller", "policy", "--policy", "no-such-policy",
                   "--out", str(tmp_path)])
    assert rc == 2
    err = capsys.readouterr().err
    assert "no-such-policy" in err and "shipped policies" in err and "Traceback" not in err
    for name in shipped_policies():
        assert name in err
    assert cli.main(["evaluate", "--controller", "policy", "--out", str(tmp_path)]) == 2
    assert "--policy" in capsys.readouterr().err


def test_policies_lists_one_per_line_name_first(capsys):
    assert cli.main(["policies"]) == 0
    lines = capsys.readouterr().out.strip().splitlines()
    names = shipped_policies()
    if names:
        assert [ln.split("\t")[0] for ln in lines] == names


@pytest.mark.parametrize("name", ["static_duration", "static_freq", "static_duration_fast",
                                  "static_freq_fast", "static_duration_gru"])
def test_static_training_configs_train_on_the_comparisons_scenario(name):
    from favbot_rl.agents.config import load_ppo_config, resolve_env_config
    from favbot_rl.analysis.evaluate import load_scenario
    from favbot_rl.config import ConfigError

    cfg = load_ppo_config(name)
    env_cfg = resolve_env_config(cfg)
    assert env_cfg.scenario == load_scenario("static")
    if cfg.reward_time is not None:                      # the shaping reaches the env
        assert env_cfg.reward_time == cfg.reward_time
    with pytest.raises(ConfigError, match="reward_time"):
        load_ppo_config(name, reward_time=-1.0)


@pytest.mark.parametrize("name, recurrent, env_id", [
    ("adaptive_duration", True, "favbot/FAVbotDuration-v0"),
    ("adaptive_freq", True, "favbot/FAVbot-v0"),
    ("randomised_duration", False, "favbot/FAVbotDuration-v0")])
def test_adaptive_training_configs_randomise_the_robot(name, recurrent, env_id):
    """Issue 14's configs: the static scenario, resonances x U(0.85, 1.15), glass or Teflon,
    the robot's tolerances; with or without memory, everything else the same."""
    from favbot_rl.agents.config import load_ppo_config, resolve_env_config
    from favbot_rl.analysis.evaluate import load_scenario
    from favbot_rl.envs.core import FavbotEnv

    cfg = load_ppo_config(name)
    env_cfg = resolve_env_config(cfg)
    assert cfg.recurrent is recurrent and cfg.env_id == env_id
    static = load_scenario("static")
    assert env_cfg.scenario == static.__class__(**{**static.__dict__, "f0_scale_range": (0.85, 1.15)})
    assert env_cfg.scenario.robot_randomization == 1.0
    substrates = sorted(r.substrate for r in FavbotEnv(env_cfg).robot_cfgs)
    assert substrates == ["glass", "teflon"]
    base = load_ppo_config("adaptive_duration")
    assert cfg.replace(recurrent=True, gru_prev_action=True, env_id=base.env_id) == base   # the baseline differs only there


def test_wide_training_config_is_the_benchmark_training_task():
    """``ppo-wide-duration``'s config trains on ``favbot/Bench-Train-v0``'s env exactly (the star
    at any bearing, 20-90 cm, the leaderboard's reward and limits), with the static kind's PPO
    settings but its length."""
    from favbot_rl.agents.config import load_ppo_config, resolve_env_config
    from favbot_rl.envs.config import load_env_config
    from favbot_rl.envs.registration import task_config_path

    cfg = load_ppo_config("wide_duration")
    env_cfg = resolve_env_config(cfg)
    assert cfg.env_id == "favbot/Bench-Train-v0" and cfg.scenario is None
    assert env_cfg == load_env_config(task_config_path("train"))
    assert env_cfg.scenario.distance_cm == (20.0, 90.0) and env_cfg.scenario.bearing_deg == (-180.0, 180.0)
    static = load_ppo_config("static_duration_fast")
    same = dict(env_id=cfg.env_id, scenario=None, reward_time=None, total_timesteps=cfg.total_timesteps)
    assert static.replace(**same) == cfg.replace(**same)
    assert cfg.total_timesteps > static.total_timesteps


def test_every_shipped_policy_names_the_model_it_runs_on():
    """Each shipped policy's ``info.json`` records the model its held-out evaluation ran on;
    it must be today's model of the robots its env draws from (a model change that moves
    results must retrain, or at least re-evaluate, what is shipped)."""
    names = shipped_policies()
    assert {"ppo-freq-duration", "ppo-gru-duration"} <= set(names)
    for name in names:
        info = json.loads((POLICY_ROOT / name / "info.json").read_text())
        env = FavbotEnv(load_policy(name).env_cfg)
        assert info["model"] == model_version(*env.robot_cfgs), name


def test_the_memory_kind_is_recurrent_and_reads_its_previous_action():
    for name in ("ppo-gru-duration", "ppo-gru-duration-seed1", "ppo-gru-duration-seed2"):
        pol = load_policy(name)
        assert pol.cfg.recurrent and pol.cfg.gru_prev_action and pol.cfg.gru_size == 64, name
        assert pol.env_cfg.action_mode == "duration", name
