"""``favbot-rl train --set KEY=VALUE``: overrides of the training env, kept in the run's
config (``PPOConfig.sets``) so that a resumed run and a loaded policy see the same env."""

from __future__ import annotations

import pytest

from favbot_rl.agents.config import PPOConfig, load_ppo_config, resolve_env_config
from favbot_rl.config import ConfigError
from favbot_rl.physics.params import load_robot


def test_sets_change_the_training_env(tmp_path):
    cfg = load_ppo_config("easy", sets=("robot.f0_scale=0.9", "env.max_time_s=120",
                                        "env.scenario.distance_cm=[30,40]"))
    base, env = resolve_env_config(load_ppo_config("easy")), resolve_env_config(cfg, tmp_path)
    assert env.max_time_s == 120.0 and tuple(env.scenario.distance_cm) == (30.0, 40.0)
    assert env.robot.startswith(str(tmp_path.resolve()))        # the derived robot, written there
    shifted, nominal = load_robot(env.robot), load_robot(base.robot)
    assert [m.calib for m in shifted.modes] == pytest.approx([0.9 * m.calib for m in nominal.modes])
    assert env.replace(robot=base.robot, max_time_s=base.max_time_s, scenario=base.scenario) == base


@pytest.mark.parametrize("bad, named", [("robot.colour=red", "colour"), ("nope.x=1", "nope.x"),
                                        ("env.scenario=static", "env.scenario.<field>")])
def test_bad_set_keys_are_refused_by_the_config(bad, named):
    with pytest.raises(ConfigError, match=named.replace(".", r"\.").replace("<", ".").replace(">", ".")):
        PPOConfig(sets=(bad,))


def test_cli_puts_sets_in_the_saved_config_and_refuses_them_on_resume(tmp_path):
    from favbot_rl.cli import build_parser
    from favbot_rl.cli.train import resolve

    args = build_parser().parse_args(["train", "--config", "easy", "--out", str(tmp_path / "r"),
                                      "--set", "robot.f0_scale=0.95"])
    cfg, out, resume = resolve(args)
    assert cfg.sets == ("robot.f0_scale=0.95",) and not resume
    args = build_parser().parse_args(["train", "--resume", str(tmp_path / "r"), "--set", "robot.f0_scale=0.9"])
    with pytest.raises(ValueError, match="resumed run keeps its saved"):
        resolve(args)
