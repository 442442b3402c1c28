"""``favbot-rl evaluate --freq-scale S``: the table's frequencies (or a policy's) x S, recorded
in ``metrics.json``; the bad values are in the bad-input catalog."""

from __future__ import annotations

import json

import pytest

from favbot_rl.actuation import load_table
from favbot_rl.cli import main


@pytest.mark.slow
def test_table_is_driven_scaled_and_recorded(tmp_path):
    out = tmp_path / "e"
    assert main(["evaluate", "--controller", "oracle", "--actuation", "tuned", "--freq-scale", "0.9",
                 "--set", "robot.f0_scale=0.9", "--episodes", "4", "--seed", "3", "--out", str(out)]) == 0
    m = json.loads((out / "metrics.json").read_text())
    assert m["freq_scale"] == 0.9 and m["overrides"] == ["robot.f0_scale=0.9"]
    want = load_table("tuned").resonance_scaled(0.9)          # every frequency x 0.9, half up
    assert m["actuation"]["search"]["freq_khz"] == want.search.freq_khz == 51     # 57 x 0.9
    assert m["actuation"]["left"]["freq_khz"] == want.left.freq_khz


@pytest.mark.slow
def test_policy_is_driven_scaled(tmp_path):
    out = tmp_path / "p"
    assert main(["evaluate", "--controller", "policy", "--policy", "ppo-freq-duration", "--freq-scale", "1.1",
                 "--episodes", "2", "--out", str(out)]) == 0
    m = json.loads((out / "metrics.json").read_text())
    assert m["freq_scale"] == 1.1 and m["controller"].endswith("x1.1")


@pytest.mark.slow
@pytest.mark.parametrize("builds", [1, 2])
def test_policy_is_driven_through_the_scale_filter(tmp_path, builds):
    out = tmp_path / "f"
    assert main(["evaluate", "--controller", "policy", "--policy", "ppo-freq-duration", "--scale-filter",
                 "--filter-builds", str(builds),
                 "--set", "robot.f0_scale=0.9", "--scenario", "static", "--episodes", "8", "--seed", "1000",
                 "--out", str(out)]) == 0
    m = json.loads((out / "metrics.json").read_text())
    assert m["scale_filter"] is True and m["controller"].endswith("+ scale filter")
    assert m["success_rate"]["n"] == 8 and m["filter_builds"] == builds


@pytest.mark.parametrize("given, trained, warns", [
    (["robot.f0_scale=1.10"], ["robot.f0_scale=1.10"], True),     # x 1.21, not x 1.10
    (["robot.f0_shift=0.5"], ["robot.f0_scale=0.9"], True),
    (["robot.f0_scale=1.10"], [], False),                         # a nominal run: the robot x 1.10
    (["robot.substrate=teflon"], ["robot.f0_scale=1.10"], False),  # absolute: replaces
    ([], ["robot.f0_scale=1.10"], False),
])
def test_evaluate_says_when_a_scale_compounds_the_runs_own(capsys, given, trained, warns):
    from favbot_rl.cli.evaluate import _warn_compounded_robot

    assert _warn_compounded_robot(given, trained, "RUN") is warns
    out = capsys.readouterr().out
    assert ("compound" in out) is warns
    if warns:
        assert given[0] in out and trained[0] in out
