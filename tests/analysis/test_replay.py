"""``favbot-rl replay``: command logs run in the simulator, deterministic per seed."""

import csv
import dataclasses
import json
import re

import jax
import numpy as np
import pytest

from favbot_rl import cli
from favbot_rl.actuation import load_table
from favbot_rl.analysis.replay import CSV_COLUMNS, replay, table_from_log
from favbot_rl.bridge.firmware import commands_for_table
from favbot_rl.physics import dynamics, model
from favbot_rl.physics.params import NoiseConfig, load_robot

LOG = "# characterisation\n9\n\n30   # a dead band\n57\n"


def quiet_robot():
    """The nominal robot with every noise and perturbation scale zeroed."""
    zero = {f.name: 0.0 for f in dataclasses.fields(NoiseConfig) if f.name != "speed_tau_s"}
    return load_robot("favbot").replace(noise=NoiseConfig(**zero))


def run_cli(tmp_path, name, *extra, log=LOG):
    log_path = tmp_path / "cmds.log"
    log_path.write_text(log)
    out = tmp_path / name
    code = cli.main(["replay", "--commands", str(log_path), "--out", str(out), *extra])
    return code, out


def read_csv(path):
    with open(path) as fh:
        rows = list(csv.reader(fh))
    return rows[0], np.array(rows[1:], float)


def test_replay_writes_trajectory_and_is_deterministic(tmp_path, capsys):
    code, a = run_cli(tmp_path, "a", "--hold", "0.5", "--seed", "3")
    assert code == 0
    assert "3 actuations" in capsys.readouterr().out
    header, rows = read_csv(a / "trajectory.csv")
    assert tuple(header) == CSV_COLUMNS
    assert rows.shape == (1 + 3 * 15, 5)                     # start + 0.5 s at 30 fps, x3
    np.testing.assert_allclose(rows[-1, 0], 1.5)
    assert np.all(np.diff(rows[:, 0]) > 0)
    assert rows[0, 4] == 0 and set(rows[1:16, 4]) == {9} and set(rows[16:31, 4]) == {30}
    assert set(rows[31:, 4]) == {57}
    assert (a / "trajectory.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    info = json.loads((a / "trajectory.json").read_text())
    assert info["n_actuations"] == 3 and info["n_frames"] == 45 and info["seed"] == 3
    assert [s["freq_khz"] for s in info["segments"]] == [9, 30, 57]
    assert info["table"] is None and not info["autonomous"]
    assert len(info["unset_registrations"]) == 8
    # 9 kHz is the fastest forward mode (~7 cm/s): > 1 cm in 0.5 s, mostly along +x;
    # 30 kHz is in a dead band: the robot does not move at all.
    nine, dead = info["segments"][0], info["segments"][1]
    assert nine["distance_cm"] > 1.0 and nine["end_pose"][0] > 0.8 * nine["distance_cm"]
    assert dead["distance_cm"] < 1e-6 and abs(dead["dtheta_rad"]) < 1e-6

    _, b = run_cli(tmp_path, "b", "--hold", "0.5", "--seed", "3")
    assert (a / "trajectory.csv").read_bytes() == (b / "trajectory.csv").read_bytes()
    assert (a / "trajectory.json").read_text().replace(str(a), "") \
        == (b / "trajectory.json").read_text().replace(str(b), "")
    _, c = run_cli(tmp_path, "c", "--hold", "0.5", "--seed", "4")
    assert (a / "trajectory.csv").read_bytes() != (c / "trajectory.csv").read_bytes()


def test_noise_free_replay_is_the_exact_se2_motion_of_the_model():
    """Without noise and perturbation, frame-by-frame integration composes to one SE(2)
    exponential of the model's twist per actuation."""
    cfg = quiet_robot()
    p = cfg.params()
    rep = replay("5\n11\n59\n", cfg, hold_s=0.5, seed=0, fps=30, perturb_scale=0.0)
    twists = np.asarray(jax.jit(model.twist_table)(p))
    pose = np.zeros(3, np.float32)
    for i, f in enumerate((5, 11, 59)):
        pose = np.asarray(jax.jit(dynamics.se2_step)(pose, twists[f - 1], 0.5))
        end = rep.poses[np.flatnonzero(rep.segment == i)[-1]]
        np.testing.assert_allclose(end, pose, atol=2e-4)
    assert abs(rep.poses[-1, 2]) > 0.05   # 11 and 59 kHz turn: the check is not trivial


def test_table_log_configures_the_table_controller(tmp_path, capsys):
    set2 = load_table("set2")
    log = "\n".join(map(str, [9] + commands_for_table(set2, autonomous=True))) + "\n"
    code, out = run_cli(tmp_path, "t", "--hold", "0.2", "--no-plot", log=log)
    assert code == 0
    assert "autonomous mode (101) entered" in capsys.readouterr().out
    info = json.loads((out / "trajectory.json").read_text())
    assert info["autonomous"] and info["table"] == set2.to_dict() and info["unset_registrations"] == []
    distinct = list(dict.fromkeys(set2[m].freq_khz for m in range(4)))
    assert [s["freq_khz"] for s in info["segments"]] == [9] + distinct
    assert not (out / "trajectory.png").exists()
    assert table_from_log(tmp_path / "cmds.log") == set2
    assert table_from_log(str(tmp_path / "cmds.log")) == set2
    assert table_from_log(log) == set2
    with pytest.raises(ValueError, match=r"incomplete, unset: .*SEARCH frequency \(106\)"):
        table_from_log("5\n103\n104\n105\n203\n1\n204\n1\n205\n1\n206\n1\n")


@pytest.mark.parametrize("log, extra, message", [
    ("5\n102\n", (), "command 102 at .*cmds.log line 2: unknown command"),
    ("5\n203\n0\n", (), "duration value 0 at .*line 3"),
    ("5\nfive\n", (), r"line 2: 'five' is not one integer"),
    ("# nothing\n\n", (), "no actuation"),
    ("5\n", ("--hold", "0"), "--hold 0.0 must be a finite number > 0"),
    ("5\n", ("--hold", "nan"), "--hold nan"),
    ("5\n", ("--robot", "nosuchbot"), "no config 'nosuchbot'"),
])
def test_bad_input_is_one_clear_error(tmp_path, capsys, log, extra, message):
    code, out = run_cli(tmp_path, "bad", *extra, log=log)
    err = capsys.readouterr().err
    assert code == 2 and err.startswith("favbot-rl replay: error: ")
    assert len(err.strip().splitlines()) == 1
    assert re.search(message, err), err
    assert not out.exists()


def test_missing_log_file(tmp_path, capsys):
    code = cli.main(["replay", "--commands", str(tmp_path / "nope.log"), "--out", str(tmp_path / "o")])
    assert code == 2
    assert "--commands '" + str(tmp_path / "nope.log") + "': no such file" in capsys.readouterr().err
