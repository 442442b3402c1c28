"""The model's own sweep (nominal robot, glass, 16 trials) shows what the paper measured."""

import json

import numpy as np
import pytest

from favbot_rl.analysis.characterise import run_sweep
from favbot_rl.physics.dynamics import model_version
from favbot_rl.physics.params import load_robot

DEAD = [f for f in range(1, 101) if 13 <= f <= 34 or 36 <= f <= 55 or f >= 63]
MOVING = list(range(1, 13)) + [35] + list(range(56, 63))


@pytest.fixture(scope="module")
def rec():
    out = run_sweep(load_robot("favbot"), trials=16, seed=0)
    return {r["freq_khz"]: r for r in out["records"]}


def v(rec, f):
    return rec[f]["v"]


def w(rec, f):
    return rec[f]["omega"]


def radius(rec, f):
    return v(rec, f) / abs(w(rec, f))


def still(rec, f):
    return v(rec, f) < 0.2 and abs(w(rec, f)) < 0.01


def test_fastest_linear_speed_is_at_9khz(rec):
    best = max(rec, key=lambda f: v(rec, f))
    assert best == 9
    assert v(rec, 9) == pytest.approx(6.9, abs=0.35)


def test_fastest_turning_is_ccw_at_59khz(rec):
    best = max(rec, key=lambda f: abs(w(rec, f)))
    assert best == 59
    assert w(rec, 59) == pytest.approx(0.19, abs=0.02)


def test_no_motion_bands_emerge(rec):
    assert [f for f in DEAD if not still(rec, f)] == []
    assert [f for f in MOVING if still(rec, f)] == []


def test_turning_directions_and_tight_radii(rec):
    assert w(rec, 9) < 0 < w(rec, 11)                   # 9 kHz RIGHT, 11 kHz LEFT
    for f in (56, 57, 58):
        assert w(rec, f) < 0 and radius(rec, f) <= 5.0, f
    for f in (59, 60, 61, 62):
        assert w(rec, f) > 0 and radius(rec, f) <= 5.0, f
    assert min(abs(w(rec, 57)), abs(w(rec, 59))) >= 2 * max(abs(w(rec, 9)), abs(w(rec, 11)))


def test_low_band_straight_and_competing_modes(rec):
    assert radius(rec, 5) >= 50.0
    assert w(rec, 4) * w(rec, 7) < 0
    assert w(rec, 2) * w(rec, 8) < 0 and rec[2]["v_t"] > 0 and rec[8]["v_t"] > 0
    signs = np.sign([w(rec, f) for f in range(1, 13)])
    assert np.sum(signs[1:] != signs[:-1]) >= 3


def test_lateral_drift_dominates_at_higher_order_modes(rec):
    for f in [35] + list(range(56, 63)):
        assert abs(rec[f]["v_l"]) > abs(rec[f]["v_t"]), f


def test_9_to_11khz_are_the_fragile_modes(rec):
    for f in (9, 10, 11):
        assert rec[f]["omega_std"] >= 1.5 * rec[5]["omega_std"], f


@pytest.mark.slow
def test_sweep_cli_writes_json_csv_and_figures(tmp_path):
    from favbot_rl.cli import main
    assert main(["sweep", "--out", str(tmp_path), "--trials", "2", "--seed", "1"]) == 0
    data = json.loads((tmp_path / "sweep.json").read_text())
    assert data["model"] == model_version(load_robot("favbot")) and (data["trials"], data["seed"]) == (2, 1)
    assert [r["freq_khz"] for r in data["records"]] == list(range(1, 101))
    assert set(data["records"][0]) == {"freq_khz", "v", "v_t", "v_l", "omega", "v_std", "omega_std"}
    assert (tmp_path / "sweep.csv").read_text().splitlines()[0].startswith("freq_khz,v,v_t,v_l,omega")
    for png in ("sweep.png", "trajectories.png"):
        assert (tmp_path / png).stat().st_size > 10_000


def test_sweep_cli_refuses_bad_values(tmp_path, capsys):
    from favbot_rl.cli import main
    assert main(["sweep", "--out", str(tmp_path), "--trials", "0"]) == 2
    assert "--trials" in capsys.readouterr().err
    assert main(["sweep", "--out", str(tmp_path), "--robot", "nosuchrobot"]) == 2
    assert "favbot" in capsys.readouterr().err   # lists the valid choices


def test_same_seed_same_sweep():
    cfg = load_robot("favbot")
    a = run_sweep(cfg, trials=2, seed=5)["metrics"]
    b = run_sweep(cfg, trials=2, seed=5)["metrics"]
    np.testing.assert_array_equal(a, b)


def test_sweep_cli_set_shifts_the_swept_robot(tmp_path):
    """``sweep --set robot.f0_scale=0.9`` drives the shifted robot (every resonance x 0.9):
    its fastest frequency moves down from the nominal 9 kHz, and the robot it swept is saved."""
    from favbot_rl.cli import main
    peaks = {}
    for name, sets in (("nominal", []), ("shifted", ["--set", "robot.f0_scale=0.9"])):
        out = tmp_path / name
        assert main(["sweep", "--noise-free", "--step-khz", "0.5", "--no-plots", "--out", str(out), *sets]) == 0
        rec = json.loads((out / "response.json").read_text())["records"]
        peaks[name] = max(rec, key=lambda r: r["v"])["freq_khz"]
    assert peaks["nominal"] == pytest.approx(9.0, abs=0.5)
    assert peaks["shifted"] == pytest.approx(0.9 * peaks["nominal"], abs=0.5)
    saved = load_robot(str(tmp_path / "shifted" / "robot.yaml"))
    nominal = load_robot("favbot")
    assert [m.calib for m in saved.modes] == pytest.approx([0.9 * m.calib for m in nominal.modes])
    assert not (tmp_path / "nominal" / "robot.yaml").exists()


@pytest.mark.parametrize("bad, names", [("env.max_time_s=30", "robot.* keys only"),
                                        ("robot.colour=red", "RobotConfig field"),
                                        ("robot.f0_scale=fast", "f0_scale")])
def test_sweep_cli_set_refuses_bad_keys(tmp_path, capsys, bad, names):
    from favbot_rl.cli import main
    assert main(["sweep", "--out", str(tmp_path / "o"), "--set", bad]) == 2
    assert names in capsys.readouterr().err
    assert not (tmp_path / "o").exists()      # refused before the folder is claimed
