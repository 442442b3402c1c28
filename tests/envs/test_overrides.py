"""KEY=VALUE overrides (envs.overrides), the time-with-failures metric, the random baseline."""

import numpy as np
import pytest

from favbot_rl import cli
from favbot_rl.analysis.evaluate import summarize, time_with_failures
from favbot_rl.envs.overrides import apply_overrides, parse_sets
from favbot_rl.config import ConfigError
from favbot_rl.envs.config import EnvConfig
from favbot_rl.physics.params import load_robot


def test_parse_sets_reads_yaml_values():
    assert parse_sets(["robot.f0_scale=0.95", "env.scenario.distance_cm=[60, 90]", "robot.substrate=teflon"]) == \
        {"robot.f0_scale": 0.95, "env.scenario.distance_cm": [60, 90], "robot.substrate": "teflon"}
    with pytest.raises(ConfigError, match="KEY=VALUE"):
        parse_sets(["robot.f0_scale"])


def test_overrides_change_scenario_env_and_robot(tmp_path):
    base = EnvConfig()
    env, sc = apply_overrides(base, None, ["env.scenario.distance_cm=[60,90]", "scenario.moves=2",
                                           "env.max_time_s=120", "robot.f0_scale=0.95"], tmp_path)
    assert sc.distance_cm == (60.0, 90.0) and sc.moves == 2 and env.scenario == sc
    assert env.max_time_s == 120.0
    robot, nominal = load_robot(env.robot), load_robot(base.robot)
    for m, m0 in zip(robot.modes, nominal.modes):
        assert m.calib == pytest.approx(0.95 * m0.calib)
    assert str(tmp_path) in env.robot
    # the same overrides give the same derived file (named by content)
    assert apply_overrides(base, None, ["robot.f0_shift=-0.05"], tmp_path)[0].robot == env.robot
    env2, _ = apply_overrides(base, None, ["robot.substrate=silicon"], tmp_path)
    assert load_robot(env2.robot).substrate == "silicon"
    assert apply_overrides(base, None, [], tmp_path)[0] == base


@pytest.mark.parametrize("item, needle", [
    ("robot.f0_scal=0.9", "f0_scal"),
    ("env.max_tim_s=3", "max_tim_s"),
    ("env.scenario.star_distance_cm=[60,90]", "star_distance_cm"),
    ("world.x=1", "valid keys"),
    ("robot.substrate=ice", "ice"),
    ("env.scenario.distance_cm=[90,60]", "distance_cm"),
    ("camera.rows=60", "30 x 40"),
])
def test_bad_overrides_name_the_key(item, needle, tmp_path):
    with pytest.raises(ValueError, match=needle):
        apply_overrides(EnvConfig(), None, [item], tmp_path)


def test_evaluate_cli_rejects_a_bad_set_key(tmp_path, capsys):
    assert cli.main(["evaluate", "--out", str(tmp_path), "--episodes", "2", "--set", "robot.nope=1"]) == 2
    assert "robot.nope" in capsys.readouterr().err


def test_time_with_failures_counts_failures_at_the_limit():
    ep = {"success": np.array([True, False, True, False]), "time_s": np.array([50.0, 120.0, 70.0, 300.0]),
          "done": np.array([True, True, True, True]), "energy_j": np.zeros(4), "cycles": np.ones(4, int),
          "search_cycles": np.zeros(4), "initial_search_cycles": np.zeros(4), "turn_reversals": np.zeros(4),
          "final_distance_cm": np.zeros(4), "placements_reached": np.zeros(4)}
    np.testing.assert_allclose(time_with_failures(ep, 300.0), [50.0, 300.0, 70.0, 300.0])
    s = summarize(ep, 300.0)
    assert s["time_with_failures_s"]["mean"] == pytest.approx(180.0)
    assert s["mission_time_s"]["mean"] == pytest.approx(60.0)
    lo, hi = s["time_with_failures_s"]["ci95"]
    assert lo < 180.0 < hi
    assert "time_with_failures_s" not in summarize(ep)   # no limit given: not computed


@pytest.mark.parametrize("name", ["favbot_rl.envs.overrides", "favbot_rl.control.uniform"])
def test_docstring_examples_run(name):
    import doctest
    import importlib

    result = doctest.testmod(importlib.import_module(name), optionflags=doctest.ELLIPSIS)
    assert result.attempted > 0 and result.failed == 0


@pytest.mark.slow
def test_evaluate_cli_random_on_a_shifted_robot(tmp_path):
    import json

    assert cli.main(["evaluate", "--controller", "random", "--episodes", "4", "--seed", "2",
                     "--set", "robot.f0_scale=0.95", "--set", "env.max_time_s=60", "--out", str(tmp_path)]) == 0
    m = json.loads((tmp_path / "metrics.json").read_text())
    assert m["controller"] == "random" and m["overrides"] == ["robot.f0_scale=0.95", "env.max_time_s=60"]
    twf = m["time_with_failures_s"]
    assert twf["n"] == 4 and twf["mean"] <= 60.0 + 5.0   # a success may end the cycle crossing the limit
    assert list((tmp_path / "derived").glob("robot-*.yaml"))


def test_a_moved_run_finds_its_derived_robot_and_camera(tmp_path):
    """A run's env_config.yaml names its derived YAMLs by absolute path; moved or copied, the run
    loads the same robot and camera from the derived/ beside it (and a path that still exists
    is kept)."""
    import shutil
    from pathlib import Path

    from favbot_rl.config import save
    from favbot_rl.envs.config import ScenarioConfig, load_env_config
    from favbot_rl.envs.core import robot_configs
    from favbot_rl.physics.dynamics import model_version

    run = tmp_path / "run"
    env_cfg, _ = apply_overrides(EnvConfig(), ScenarioConfig(), ["robot.f0_scale=1.1", "camera.hfov_deg=50"],
                                 run / "derived")
    save(env_cfg, run / "env_config.yaml")
    before = load_env_config(run / "env_config.yaml")
    assert before.robot == env_cfg.robot and before.camera == env_cfg.camera      # in place: unchanged
    shutil.move(run, tmp_path / "moved")
    after = load_env_config(tmp_path / "moved" / "env_config.yaml")
    assert Path(after.robot).parent == Path(after.camera).parent == (tmp_path / "moved" / "derived").resolve()
    assert model_version(*robot_configs(after)) == model_version(*robot_configs(env_cfg.replace(
        robot=after.robot, camera=after.camera)))
    assert "f0x1.100" in model_version(*robot_configs(after))
