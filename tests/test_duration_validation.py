"""One duration validation wherever a duration enters: the env config, tables (as files, and
as something the env drives), ablation grids, the firmware protocol."""

from __future__ import annotations

import pytest

from favbot_rl.actuation import ModeSetting, check_action_duration, check_drivable_table, load_table
from favbot_rl.bridge.firmware import Firmware, FirmwareError
from favbot_rl.cli import main
from favbot_rl.config import ConfigError
from favbot_rl.envs.config import EnvConfig

LONG_TABLE = ("straight: {freq_khz: 5, duration_s: 8.0}\nleft: {freq_khz: 11, duration_s: 1.0}\n"
              "right: {freq_khz: 9, duration_s: 1.0}\nsearch: {freq_khz: 57, duration_s: 1.0}\n")


@pytest.mark.parametrize("d", [5.1, 6.0, 25.5, 30.0])
def test_env_duration_above_the_action_range(d):
    with pytest.raises(ConfigError, match=r"env.duration_s .* 0.1 to 5.0 s .*25.5 s"):
        EnvConfig(duration_s=d)


def test_action_range_edges():
    assert check_action_duration(0.1) == pytest.approx(0.1) and check_action_duration(5.0) == 5.0
    for bad in (0.0, 0.05, 0.15, -1.0, float("nan")):
        with pytest.raises(ConfigError):
            check_action_duration(bad)


def test_tables_hold_up_to_the_firmware_limit_but_the_env_drives_up_to_5_s(tmp_path):
    assert ModeSetting(5, 25.5).duration_units == 255
    with pytest.raises(ConfigError, match=r"25.5 s"):
        ModeSetting(5, 25.6)
    path = tmp_path / "long.yaml"
    path.write_text(LONG_TABLE)
    table = load_table(path)                     # a valid firmware table ...
    with pytest.raises(ConfigError, match=r"long.yaml: straight.duration_s 8.0 s is longer"):
        check_drivable_table(table, str(path))   # ... that the env cannot drive
    check_drivable_table(load_table("set1"))


def test_firmware_duration_value_limit():
    fw = Firmware()
    fw.feed([203, 255])
    with pytest.raises(FirmwareError, match=r"1\.\.255"):
        fw.feed([203, 256])
    with pytest.raises(FirmwareError, match=r"1\.\.255"):
        fw.feed([203, 0])


def test_evaluate_refuses_an_undrivable_table_before_writing(tmp_path, capsys):
    path = tmp_path / "long.yaml"
    path.write_text(LONG_TABLE)
    out = tmp_path / "out"
    assert main(["evaluate", "--actuation", str(path), "--episodes", "1", "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "straight.duration_s 8.0 s" in err[0] and "25.5" in err[0]
    assert not out.exists()


@pytest.mark.parametrize("d", [6.0, 30.0])
def test_ablate_dry_run_refuses_durations_above_the_range(tmp_path, capsys, d):
    grid = tmp_path / "g.yaml"
    grid.write_text("name: t\nbase:\n  controller: ppo\n  scenario: static\n  episodes: 2\n"
                    f"  train: {{config: easy}}\naxes:\n  env.duration_s: [1.0, {d}]\nseeds: [0]\n")
    assert main(["ablate", str(grid), "--out", str(tmp_path / "o"), "--dry-run"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and f"env.duration_s {d} s is longer" in err[0] and "5.0 s" in err[0]
    assert not (tmp_path / "o").exists()
