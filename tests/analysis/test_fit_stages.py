"""experiments/fit_nominal_robot.py's stages: the named losses, and the options refused."""

import dataclasses

import pytest

from favbot_rl.analysis import fit_robot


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


@pytest.mark.parametrize("argv, message", [(["--fine-tune"], "--fine-tune needs --warm"),
                                           (["--spec", "nope"], "invalid choice: 'nope'")])
def test_bad_stage_options_are_refused(fnr, argv, message, capsys, tmp_path):
    with pytest.raises(SystemExit) as e:
        fnr.main(argv + ["--out", str(tmp_path / "r.yaml"), "--report", str(tmp_path / "r.json")])
    assert e.value.code == 2 and message in capsys.readouterr().err
    assert not list(tmp_path.iterdir())    # nothing written
