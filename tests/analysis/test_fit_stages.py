"""experiments/fit_nominal_robot.py's stages: the named losses, and the options refused."""

import dataclasses

import pytest

from favbot_rl.analysis import fit_robot
from favbot_rl.config import ConfigError


@pytest.fixture(scope="module")
def fnr(load_script):
    return load_script("experiments/fit_nominal_robot.py")


def test_stage_specs(fnr):
    specs = fnr.SPECS
    assert specs["default"] == fit_robot.PaperFit()
    # each tail stage is the tolerant one with its changes, nothing else
    assert dataclasses.replace(specs["tail"], resample=False) == specs["tolerant"]
    assert specs["tolerant"].n_perturb == 64 and specs["tolerant"].perturbed_cap < 1.25
    assert specs["tail"].resample and specs["tail-facts"].resample and not specs["tolerant"].resample
    # tail-robots: the tail stage with the sweep trials held fixed
    assert dataclasses.replace(specs["tail-robots"], resample_sweep=True) == specs["tail"]
    assert dataclasses.replace(specs["tail-signs"], sign_sigmas=0.0, set2_sigmas=0.0,
                               turns_weight=fit_robot.PaperFit().turns_weight) == specs["tail-robots"]


def test_spec_set_changes_one_field(fnr):
    spec = fnr.spec_with(fnr.SPECS["tail"], ["straight_sigmas=3", "straight_signed=true", "erratic_max_factor=4",
                                              "n_perturb=32"])
    assert spec == dataclasses.replace(fnr.SPECS["tail"], straight_sigmas=3.0, straight_signed=True,
                                       erratic_max_factor=4.0, n_perturb=32)
    assert type(spec.n_perturb) is int


@pytest.mark.parametrize("argv, message", [(["--fine-tune"], "--fine-tune needs --warm"),
                                           (["--spec", "nope"], "invalid choice: 'nope'"),
                                           (["--spec-set", "nope=1"], "unknown key 'spec.nope' for PaperFit"),
                                           (["--spec-set", "straight_sigmas"], "is not KEY=VALUE"),
                                           (["--spec-set", "straight_sigmas=x"], "expected a number, got 'x'"),
                                           (["--spec-set", "resample=1"], "expected true or false, got 1")])
def test_bad_stage_options_are_refused(fnr, argv, message, capsys, tmp_path):
    with pytest.raises(SystemExit) as e:
        fnr.main(argv + ["--out", str(tmp_path / "r.yaml"), "--report", str(tmp_path / "r.json")])
    assert e.value.code == 2 and message in capsys.readouterr().err
    assert not list(tmp_path.iterdir())    # nothing written


@pytest.fixture(scope="module")
def check_robot(load_script):
    return load_script("experiments/check_robot.py")


def test_check_robot_counts_the_seeds_that_hold(check_robot, tmp_path):
    """experiments/check_robot.py: the fit's feature check on other seeds, one row per robot;
    the count agrees with the per-seed failures and the JSON is what it returned."""
    import json
    out = check_robot.main(["--robot", "favbot", "--first-seed", "3", "--seeds", "2", "--trials", "2",
                            "--out", str(tmp_path / "c.json")])
    assert out["seeds"] == [3, 4] and out["trials"] == 2
    (row,) = out["robots"]
    assert row["robot"] == "favbot" and row["model"].startswith("dynamics-") and row["of"] == 2
    assert row["hold"] == 2 - len(row["failed"]) and set(row["failed"]) <= {3, 4}
    assert set(row["rows"]) == set(check_robot.ROWS)
    assert all(r["trial_spread"] > 0 and r["omega_sd_over_seeds"] >= 0 for r in row["rows"].values())
    assert json.loads((tmp_path / "c.json").read_text())["robots"][0]["hold"] == row["hold"]


def test_check_robot_refuses_bad_input(check_robot, capsys, tmp_path):
    with pytest.raises(SystemExit) as e:
        check_robot.main(["--robot", "favbot", "--seeds", "0", "--out", str(tmp_path / "c.json")])
    assert e.value.code == 2 and "--seeds and --trials take >= 1" in capsys.readouterr().err
    # every robot loads before any check runs: a bad second name writes nothing
    with pytest.raises(ConfigError, match="no config 'nope'"):
        check_robot.main(["--robot", "favbot", "--robot", "nope", "--out", str(tmp_path / "c.json")])
    assert not list(tmp_path.iterdir())
