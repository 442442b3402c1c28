"""experiments/tolerances.py --caps-only: the continuous maxima of robots drawn from the
tolerances, without the sweeps (a fit stage's check of issue 12's 99 % target)."""

import json

import pytest

from favbot_rl.physics.dynamics import model_version
from favbot_rl.physics.params import load_robot


@pytest.mark.slow
def test_caps_only_writes_the_fraction_within_and_the_model(load_script, tmp_path):
    tol = load_script("experiments/tolerances.py")
    out = tmp_path / "caps.json"
    got = tol.main(["--robots", "30", "--seed", "3", "--caps-only", "--out", str(out)])
    saved = json.loads(out.read_text())
    assert saved["model"] == model_version(load_robot("favbot")) and saved["robots"] == 30
    assert 0.0 <= saved["continuous_within_1.25x"] <= 1.0
    for q in ("max_v_cm_s_quantiles", "max_abs_omega_quantiles"):
        assert saved[q] == sorted(saved[q]) and saved[q][0] > 0.0
    assert "fraction_holds" not in saved and got["continuous_within_1.25x"] == saved["continuous_within_1.25x"]
    # the fraction is the share of robots within both caps: the count of 30 robots, exactly
    assert abs(30 * saved["continuous_within_1.25x"] - round(30 * saved["continuous_within_1.25x"])) < 1e-9
