"""Firmware protocol emulator: commands, errors, transactional feed, round trips, replay."""

import doctest
import random

import pytest

from favbot_rl.actuation import ActuationTable, Mode, ModeSetting, load_table
from favbot_rl.bridge import firmware
from favbot_rl.bridge.firmware import (
    Actuation,
    Firmware,
    FirmwareError,
    FirmwareState,
    commands_for_table,
    parse_command_log,
)


def test_doctests():
    assert doctest.testmod(firmware).failed == 0


def test_protocol_effects():
    fw = Firmware()
    fw.feed([9, 104, 204, 7, 30])
    assert fw.freq_khz == 30 and not fw.autonomous
    assert fw.state.mode_freq == (None, 9, None, None)
    assert fw.state.mode_units == (None, 7, None, None)
    assert fw.events == [("actuate", 9), ("register_freq", Mode.LEFT, 9),
                         ("register_duration", Mode.LEFT, 7), ("actuate", 30)]
    fw.feed(106)                                       # registers the *current* frequency
    assert fw.state.mode_freq[Mode.SEARCH] == 30
    fw.feed([204, 255, 205, 101])                      # 101 here is a duration value, not a command
    assert fw.state.mode_units[Mode.LEFT] == 255 and fw.state.mode_units[Mode.RIGHT] == 101
    assert not fw.autonomous


@pytest.mark.parametrize("name", ["set1", "set2"])
def test_round_trip_paper_tables(name):
    table = load_table(name)
    fw = Firmware()
    fw.feed(commands_for_table(table, autonomous=True))
    assert fw.table() == table and fw.autonomous
    assert fw.events[-1] == ("autonomous",)


def test_commands_for_table_actuates_each_frequency_once():
    cmds = commands_for_table(load_table("set2"))
    assert cmds == [5, 103, 59, 104, 57, 105, 106, 203, 50, 204, 20, 205, 20, 206, 10]


def test_round_trip_random_tables():
    rng = random.Random(0)
    for _ in range(200):
        table = ActuationTable(*[ModeSetting.from_units(rng.randint(1, 100), rng.randint(1, 255))
                                 for _ in Mode])
        fw = Firmware()
        fw.feed(commands_for_table(table))
        assert fw.table() == table


@pytest.mark.parametrize("cmds,needle", [
    ([0], "command 0 at index 0: unknown"), ([-5], "command -5 at index 0: unknown"),
    ([5, 102], "command 102 at index 1: unknown"), ([5, 107], "107 at index 1"),
    ([202], "202 at index 0"), ([207], "207 at index 0"), ([1000], "1000"),
    ([5, 203], "203 at index 1: the STRAIGHT duration value n is missing"),
    ([206, 0], "SEARCH duration value 0 at index 1"), ([205, 256], "value 256 at index 1"),
    ([205, -1], "value -1"), ([204, 2.0], "value 2.0"), ([5.0], "5.0 at index 0: not an integer"),
    (["5"], "not an integer"), ([True], "not an integer"),
    ([104], "104 at index 0: no current frequency to register to LEFT"),
    ([101], "101 at index 0: cannot enter autonomous mode, unset: STRAIGHT frequency"),
])
def test_invalid_commands_raise_and_leave_state_unchanged(cmds, needle):
    fw = Firmware()
    fw.feed([203, 4])                  # some state, but no current frequency yet
    before = fw.state
    with pytest.raises(FirmwareError, match=needle) as info:
        fw.feed(cmds)                  # commands before the bad one must be rolled back
    assert "valid commands: 1-100" in str(info.value)
    assert fw.state == before
    fw.feed([40, 104, 5, 204, 9])      # and the emulator still works afterwards
    assert fw.state.mode_freq[Mode.LEFT] == 40 and fw.freq_khz == 5


def test_autonomous_mode_rules():
    fw = Firmware()
    fw.feed(commands_for_table(load_table("set1")))
    fw.feed(101)
    with pytest.raises(FirmwareError, match="refused in autonomous mode"):
        fw.feed(20)
    fw.feed([204, 3])                                 # re-registration is still accepted
    assert fw.table().left == ModeSetting(11, 0.3)
    partial = Firmware()
    partial.feed([5, 103, 104, 105, 106, 203, 10])
    with pytest.raises(FirmwareError, match="unset: LEFT duration .204 n., RIGHT duration"):
        partial.feed(101)
    with pytest.raises(FirmwareError, match="incomplete, unset: LEFT duration"):
        partial.table()


def test_parse_command_log(tmp_path):
    text = "# characterisation\n9\n\n  104   # LEFT\n204\n+10\n-3\n"
    assert parse_command_log(text) == [9, 104, 204, 10, -3]
    path = tmp_path / "log.txt"
    path.write_text(text)
    assert parse_command_log(path) == parse_command_log(str(path)) == parse_command_log(text)
    for bad, line in [("9\n\nx\n", 3), ("9\n5 6\n", 2), ("1.5", 1), ("# c\n 0x10", 2)]:
        with pytest.raises(FirmwareError, match=f"line {line}:"):
            parse_command_log(bad)


def test_feed_log_names_lines(tmp_path):
    fw = Firmware()
    path = tmp_path / "bad.log"
    path.write_text("5\n103\n# next is wrong\n150\n")
    with pytest.raises(FirmwareError, match=r"command 150 at .*bad.log line 4: unknown"):
        fw.feed_log(path)
    assert fw.state == FirmwareState()
    with pytest.raises(FirmwareError, match="204 at <text> line 2: the LEFT duration value n is"):
        fw.feed_log("5\n204\n")
    fw.feed_log("\n".join(map(str, commands_for_table(load_table("set2")))))
    assert fw.table() == load_table("set2")


def test_actuation_schedule():
    fw = Firmware()
    fw.feed([9, 104, 204, 10, 9, 35, 57, 105])
    assert fw.actuation_schedule() == [Actuation(9, 1.0), Actuation(9, 1.0),
                                       Actuation(35, 1.0), Actuation(57, 1.0)]
    assert fw.actuation_schedule(hold_s=200 / 30)[2] == (35, pytest.approx(6.6667, abs=1e-4))
    assert [a.duration_s for a in fw.actuation_schedule(None)] == [None] * 4
    with pytest.raises(ValueError, match="hold_s"):
        fw.actuation_schedule(0)
    fw.reset()
    assert fw.actuation_schedule() == [] and fw.state == FirmwareState()
