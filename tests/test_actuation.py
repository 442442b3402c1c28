"""Actuation tables: Table II values, validation, class ordering, scaling, YAML loading."""

import doctest

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from favbot_rl import actuation
from favbot_rl.actuation import CLASS_TO_MODE, MODE_TO_CLASS, ActuationTable, Mode, ModeSetting, load_table
from favbot_rl.config import ConfigError

TABLE_II = {  # mode: (set1 kHz, set1 s, set2 kHz, set2 s), paper Table II
    "left": (11, 1, 59, 2), "right": (9, 1, 57, 2),
    "straight": (5, 2, 5, 5), "search": (57, 1, 57, 1),
}


def test_doctests():
    assert doctest.testmod(actuation).failed == 0


def test_mode_and_class_order():
    assert [m.name for m in sorted(Mode)] == ["STRAIGHT", "LEFT", "RIGHT", "SEARCH"]
    assert [int(m) for m in sorted(Mode)] == [0, 1, 2, 3]
    assert CLASS_TO_MODE == (Mode.LEFT, Mode.STRAIGHT, Mode.RIGHT, Mode.SEARCH)
    assert all(CLASS_TO_MODE[c] == m for m, c in MODE_TO_CLASS.items())


@pytest.mark.parametrize("name,col", [("set1", 0), ("set2", 2)])
def test_configs_hold_table_ii(name, col):
    table = load_table(name)
    for key, row in TABLE_II.items():
        assert getattr(table, key) == ModeSetting(row[col], float(row[col + 1]))
    assert load_table(actuation.resolve_path(name, "actuation")) == table  # by path too


def test_as_arrays_indexed_by_cnn_class():
    freq, dur = load_table("set2").as_arrays()
    assert freq.dtype == np.int32 and dur.dtype == np.float32 and freq.shape == dur.shape == (4,)
    assert freq.tolist() == [59, 5, 57, 57] and dur.tolist() == [2.0, 5.0, 2.0, 1.0]
    pick = jax.jit(lambda f, d, logits: (f[jnp.argmax(logits)], d[jnp.argmax(logits)]))
    f, d = pick(freq, dur, jnp.array([0.0, 0.1, 3.0, 0.2]))   # class 2 -> RIGHT
    assert int(f) == 57 and float(d) == 2.0


@pytest.mark.parametrize("freq,dur,needle", [
    (0, 1.0, "1..100"), (101, 1.0, "1..100"), (5.0, 1.0, "not an integer"),
    (True, 1.0, "not an integer"), (5, 0.0, "0.1 to 25.5"), (5, -1.0, "0.1 to 25.5"),
    (5, 0.15, "0.15"), (5, 25.6, "25.6"), (5, float("nan"), "finite"), (5, "1", "finite"),
])
def test_mode_setting_rejects(freq, dur, needle):
    with pytest.raises(ConfigError, match=needle):
        ModeSetting(freq, dur)


def test_mode_setting_canonical_and_units():
    s = ModeSetting(np.int64(7), 0.1 + 0.2)       # numpy ints and float noise are accepted
    assert s.freq_khz == 7 and type(s.freq_khz) is int and s.duration_s == 0.3
    assert s.duration_units == 3 and ModeSetting(100, 25.5).duration_units == 255
    assert ModeSetting.from_units(9, 12) == ModeSetting(9, 1.2)
    with pytest.raises(ConfigError, match="1..255"):
        ModeSetting.from_units(9, 0)


def test_scaled():
    t = load_table("set1")
    half = t.scaled(0.5)
    assert [half[m].duration_s for m in Mode] == [1.0, 0.5, 0.5, 0.5]
    assert [half[m].freq_khz for m in Mode] == [t[m].freq_khz for m in Mode]
    assert [t.scaled(0.01)[m].duration_s for m in Mode] == [0.1] * 4   # floor at 100 ms
    assert t.scaled(0.25).straight.duration_s == 0.5                     # 20 x .25 = 5 units
    assert t.scaled(0.125).left.duration_s == 0.1 and t.scaled(0.15).left.duration_s == 0.2
    assert t.scaled(1.0) == t
    for bad in (0, -1, float("inf")):
        with pytest.raises(ValueError, match="factor"):
            t.scaled(bad)
    with pytest.raises(ValueError, match="straight.*exceeds"):
        t.scaled(20)


def test_resonance_scaled():
    # a fixed table (the shipped tuned one is re-tuned with the robot): RIGHT at 5 kHz tests the
    # half-up rounding, SEARCH at 57 kHz the shifted robots' turn
    t = ActuationTable(straight=ModeSetting(3, 3.7), left=ModeSetting(10, 3.4),
                       right=ModeSetting(5, 3.7), search=ModeSetting(57, 2.9))
    low, high = t.resonance_scaled(0.9), t.resonance_scaled(1.1)
    assert [low[m].freq_khz for m in Mode] == [round(t[m].freq_khz * 0.9 + 1e-9) for m in Mode]
    assert low.search.freq_khz == 51 and high.search.freq_khz == 63     # 57 x 0.9, 57 x 1.1
    assert low.right.freq_khz == 5 and high.right.freq_khz == 6         # 4.5 and 5.5 round half up
    assert [high[m].duration_s for m in Mode] == [t[m].duration_s for m in Mode]
    assert t.resonance_scaled(1.0) == t
    assert t.resonance_scaled(0.01).search.freq_khz == 1 and t.resonance_scaled(5).search.freq_khz == 100
    for bad in (0, -0.5, float("nan"), True):
        with pytest.raises(ValueError, match="resonance scale"):
            t.resonance_scaled(bad)


def test_yaml_errors_name_mode_and_value(tmp_path):
    def write(text):
        path = tmp_path / "t.yaml"
        path.write_text(text)
        return path

    ok = "straight: {freq_khz: 5, duration_s: 2}\nleft: {freq_khz: 11, duration_s: 1}\n" \
         "right: {freq_khz: 9, duration_s: 1}\n"
    assert load_table(write(ok + "search: {freq_khz: 57, duration_s: 1}\n")) == load_table("set1")
    cases = {
        "search: {freq_khz: 157, duration_s: 1}": r"search: freq_khz 157 .*1..100",
        "search: {freq_khz: 57, duration_s: 0.05}": r"search: duration_s 0.05 .*0.1 to 25.5",
        "search: {freq_khz: 57, duration: 1}": r"unknown key 'search.duration'",
        "search: {freq_khz: 57.5, duration_s: 1}": r"search.freq_khz: expected an integer",
        "": r"missing modes \['search'\]",
        "search: {freq_khz: 57, duration_s: 1}\nup: {}": r"unknown modes \['up'\]",
    }
    for extra, pattern in cases.items():
        with pytest.raises(ConfigError, match=pattern):
            load_table(write(ok + extra))
    with pytest.raises(ConfigError, match="set1"):   # unknown names list the choices
        load_table("set9")


def test_table_indexing_and_type_checks():
    t = load_table("set1")
    assert t[Mode.SEARCH] is t.search and t[1] is t.left and t.for_class(0) is t.left
    assert ActuationTable.from_dict(t.to_dict()) == t
    with pytest.raises(ConfigError, match="left: expected a ModeSetting"):
        ActuationTable(t.straight, (11, 1.0), t.right, t.search)
