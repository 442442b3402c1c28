"""``favbot-rl ablate``: the shipped grids, validation of the training / robot / camera keys,
how a cell's configs are layered, and ``--summarize-only`` on the committed results.
Nothing here trains or evaluates."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest
import yaml

from favbot_rl import cli
from favbot_rl.analysis.ablate import expand, load_grid, parse_grid, resolve
from favbot_rl.analysis.ablate.cells import training_run
from favbot_rl.analysis.ablate.grid import flatten_settings

ROOT = Path(__file__).resolve().parents[2]
PPO = {"controller": "ppo", "train": {"config": "easy"}}


@pytest.mark.parametrize("name, cells, runs", [
    ("action_space", 9, 9), ("observation", 9, 9), ("robustness", 60, 6),
    ("camera_fov", 30, 15), ("target_motion", 24, 6), ("smoke_train", 2, 2),
    ("actuation", 12, 0), ("vision_latency", 9, 0)])
def test_shipped_grids_load(name, cells, runs):
    grid = load_grid(ROOT / "configs" / "ablations" / f"{name}.yaml")
    cs = expand(grid)
    assert len(cs) == cells and len({c.id for c in cs}) == cells
    assert len({training_run(c) for c in cs} - {None}) == runs


def test_robustness_layers_training_and_evaluation_robots():
    grid = load_grid(ROOT / "configs" / "ablations" / "robustness.yaml")
    by_id = {c.id: c for c in expand(grid)}
    off = resolve(flatten_settings(by_id["016_ppo-dr-off,f0_shift=-0.05_seed=1"].settings), 1)
    on = resolve(flatten_settings(by_id["011_ppo-dr-on,f0_shift=-0.05_seed=1"].settings), 1)
    # trains on the nominal robot, DR off; evaluated on the shifted robot with the usual DR
    assert off.train_env.robot == "favbot" and off.ppo.seed == 1 and off.eval_seed == 1001
    assert (off.train_env.scenario.robot_randomization, off.train_env.scenario.brightness_jitter,
            off.train_env.scenario.contrast_jitter) == (0.0, 0.0, 0.0)
    assert on.train_env.scenario.robot_randomization == 1.0
    assert off.train_env.scenario.bearing_deg == (-120.0, -40.0)        # the recipe's scenario
    assert off.env.robot.startswith("derived:robot-") and off.scenario.robot_randomization == 1.0
    robot = off.derived[0].cfg
    assert robot.name == "favbot_f0x0.950" and robot.substrate == "glass"
    from favbot_rl.physics.params import load_robot
    assert [m.calib for m in robot.modes] == pytest.approx(
        [0.95 * m.calib for m in load_robot("favbot").modes])
    # the same training run for every evaluation robot of a variant and seed
    runs = {training_run(c) for c in by_id.values() if c.id.split("_", 1)[1].startswith("ppo-dr-off")
            and c.seed == 1}
    assert len(runs) == 1 and on.run_name != off.run_name
    teflon = resolve(flatten_settings(by_id["003_table,substrate=teflon_seed=0"].settings), 0)
    assert teflon.derived[0].cfg.substrate == "teflon" and teflon.eval_seed == 1000


def test_camera_cells_train_and_evaluate_with_the_derived_camera(tmp_path):
    grid = parse_grid({"base": {**PPO, "eval_seed": 100},
                       "axes": {"camera.hfov_deg": [40.0, 90.0]}, "seeds": [0]})
    r = resolve(flatten_settings(expand(grid)[1].settings), 0, tmp_path)
    assert r.env.camera == r.train_env.camera and Path(r.env.camera).exists()
    assert yaml.safe_load(Path(r.env.camera).read_text())["hfov_deg"] == 90.0
    assert Path(r.env.camera).parent == tmp_path / "derived"
    assert r.eval_seed == 100 and r.ppo.total_timesteps == 65536      # easy.yaml's budget
    # easy.yaml's 60 s missions and scenario are for training; evaluation: EnvConfig defaults
    assert (r.train_env.max_time_s, r.env.max_time_s) == (60.0, 300.0)
    assert r.train_env.scenario.distance_cm == (8.0, 16.0) and r.scenario.distance_cm == (20.0, 60.0)


@pytest.mark.parametrize("data, needle", [
    ({"base": PPO, "axes": {"train.timestep": [100]}}, "unknown key 'train.timestep'"),
    ({"base": PPO, "axes": {"train.ppo.nope": [1]}}, "unknown key 'train.ppo.nope' for PPOConfig"),
    ({"base": PPO, "axes": {"train.ppo.lr": ["fast"]}}, "train.ppo.lr: expected a number"),
    ({"base": PPO, "axes": {"train.timesteps": [1.5]}}, "train.timesteps must be an integer"),
    ({"base": PPO, "axes": {"train.timesteps": [10]}}, "less than one update"),
    ({"base": PPO, "axes": {"train.ppo.seed": [3]}}, "training seed is the cell seed"),
    ({"base": {"controller": "ppo"}, "axes": {"train.config": ["nope"]}}, "no config 'nope'"),
    ({"base": PPO, "axes": {"train.env.action_mode": ["duration"]}}, "set env.action_mode instead"),
    ({"base": PPO, "axes": {"train.env.vision": [1.0]}}, "unknown key 'train.env.vision'"),
    ({"base": PPO, "axes": {"train.scenario": ["windy"]}}, "no config 'windy'"),
    ({"axes": {"train.timesteps": [100]}}, "applies to controller: ppo only"),
    ({"axes": {"controller": ["ppo"]}}, "needs train.config"),
    ({"axes": {"env.observation": ["bearing"]}}, "applies to controller: ppo only"),
    ({"axes": {"robot.f0_shift": [0.0, 0.7]}}, "value 0.7: robot.f0_shift: f0 shift must be a number in (-0.5, 0.5)"),
    ({"axes": {"robot.f0_shift": ["small"]}}, "robot.f0_shift"),
    ({"axes": {"robot.substrate": ["glass", "ice"]}},
     "robot.substrate 'ice' is not one of ['glass', 'silicon', 'teflon']"),
    ({"axes": {"robot.mass": [20.0]}}, "unknown key 'robot.mass' for RobotConfig"),
    ({"axes": {"camera.hfov_deg": [60.0, 200.0]}}, "value 200.0: camera.hfov_deg must be a number of "
                                                   "degrees with 0 < hfov_deg < 170"),
    ({"axes": {"camera.hfov_deg": ["wide"]}}, "camera.hfov_deg"),
    ({"axes": {"camera.fov": [60.0]}}, "unknown key 'camera.fov' for CameraConfig"),
    ({"axes": {"camera.rows": [20]}}, "camera.rows cannot change"),
    ({"axes": {"env.robot": ["nobot"]}}, "env.robot: no config 'nobot'"),
    ({"base": PPO, "axes": {"env.action_mode": ["modes", "bogus"]}},
     "value 'bogus': env.action_mode: 'bogus' is not one of"),
    ({"base": {"controller": "policy", "policy": "nope"}, "axes": {"episodes": [5]}},
     "policy 'nope' is not a shipped policy"),
    ({"base": {"controller": "policy", "policy": "ppo-freq", "actuation": "set2"},
      "axes": {"episodes": [5]}}, "actuation applies to the table / oracle controllers only"),
    ({"axes": {"cases": [{"controller": "table"}, {**PPO}]}}, "set eval_seed in base"),
    ({"base": {**PPO, "eval_seed": 0}, "axes": {"episodes": [5]}}, "overlap the training seeds"),
    ({"axes": {"cases": [{"label": "a b", "controller": "table"}]}}, "label must be a short name"),
])
def test_invalid_new_keys_refused(tmp_path, data, needle):
    with pytest.raises(ValueError) as exc:
        parse_grid(data)
    assert needle in str(exc.value)


def test_cli_refuses_a_bad_training_grid_before_running(tmp_path, capsys):
    path = tmp_path / "g.yaml"
    path.write_text(yaml.safe_dump({"base": PPO, "axes": {"robot.substrate": ["ice"]}}))
    assert cli.main(["ablate", str(path), "--out", str(tmp_path / "out")]) == 2
    assert "robot.substrate 'ice' is not one of ['glass', 'silicon', 'teflon']" in capsys.readouterr().err
    assert not (tmp_path / "out").exists()


def test_cases_labels_name_the_cells():
    g = parse_grid({"base": {"eval_seed": 1000},
                    "axes": {"cases": [{"label": "paper", "controller": "table"},
                                       {"label": "rl", **PPO}],
                             "robot": [{"f0_shift": 0.0}, {"substrate": "teflon"}]}, "seeds": [0]})
    assert [c.id for c in expand(g)] == ["000_paper,f0_shift=0_seed=0",
                                         "001_paper,substrate=teflon_seed=0",
                                         "002_rl,f0_shift=0_seed=0", "003_rl,substrate=teflon_seed=0"]
    assert expand(g)[3].settings["robot"] == {"substrate": "teflon"}
    assert expand(g)[3].settings["train"] == {"config": "easy"}


def test_dry_run_counts_training_runs(capsys):
    assert cli.main(["ablate", str(ROOT / "configs/ablations/robustness.yaml"), "--out",
                     "unused", "--dry-run"]) == 0
    assert "60 cells (20 grid points x 3 seeds), 6 training runs" in capsys.readouterr().out


@pytest.mark.parametrize("name", ["actuation", "vision_latency"])
def test_summarize_only_reproduces_the_committed_summaries(tmp_path, name):
    """The lead can add summary.png to the committed results without rerunning them."""
    src = ROOT / "experiments" / "results" / "ablations" / name
    shutil.copytree(src, tmp_path / name)
    assert cli.main(["ablate", str(ROOT / "configs" / "ablations" / f"{name}.yaml"), "--out",
                     str(tmp_path / name), "--summarize-only"]) == 0
    assert json.loads((tmp_path / name / "summary.json").read_text()) == \
        json.loads((src / "summary.json").read_text())
    assert (tmp_path / name / "summary.md").read_text() == (src / "summary.md").read_text()
    assert (tmp_path / name / "summary.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_summarize_only_needs_cells(tmp_path, capsys):
    assert cli.main(["ablate", str(ROOT / "configs/ablations/actuation.yaml"), "--out",
                     str(tmp_path), "--summarize-only"]) == 2
    assert "has no cells/" in capsys.readouterr().err
