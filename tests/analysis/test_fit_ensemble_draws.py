"""The ensemble's target tables (experiments/fit_ensemble.py): each draw is a reading of the
paper (its statements hold on the table with the fit's margins), no unprinted low-band row is
flatter than the floor, the printed numbers are kept, and the same seed gives the same draws."""

from __future__ import annotations

import numpy as np
import pytest


@pytest.fixture(scope="module")
def fe(load_script):
    return load_script("experiments/fit_ensemble.py")   # it puts experiments/ on sys.path itself


def _row(t, f):
    return int(np.flatnonzero(np.asarray(t.freq_khz) == f)[0])


def test_draws_are_plausible_floored_and_keep_the_printed_numbers(fe):
    from favbot_rl.analysis import calibrate, paper

    base = calibrate.read_sweep_csv(fe.TARGETS)
    assert fe.plausible(base) == []
    rng = np.random.default_rng(0)
    raw = [fe._draw_once(base, rng) for _ in range(200)]
    rejected = sum(bool(fe.plausible(t)) for t in raw)
    assert 0 < rejected < 200          # the condition bites, and most tables pass it
    for t in (fe.draw_targets(base, np.random.default_rng(s)) for s in range(20)):
        assert fe.plausible(t) == []
        assert t.v[_row(t, paper.V_MAX_KHZ)] == pytest.approx(base.v[_row(base, paper.V_MAX_KHZ)])
        assert t.omega[_row(t, paper.W_MAX_KHZ)] == pytest.approx(base.omega[_row(base, paper.W_MAX_KHZ)])
        for f in range(1, 13):
            i = _row(t, f)
            if f != paper.STRAIGHTEST_KHZ:
                assert abs(t.omega[i]) >= fe.CURV_FLOOR * t.v[i] - 1e-12, f
        assert t.omega[_row(t, 9)] < 0 < t.omega[_row(t, 11)]     # stated signs kept
        for f in paper.MOVING_KHZ:      # no moving row within 2x of the still criterion
            i = _row(t, f)
            assert t.v[i] >= fe.SPEED_FLOOR - 1e-9 or abs(t.omega[i]) >= 2 * paper.STILL_OMEGA, f
        for f in paper.DEAD_KHZ:
            assert t.v[_row(t, f)] == 0.0
    a = fe.draw_targets(base, np.random.default_rng(7))
    b = fe.draw_targets(base, np.random.default_rng(7))
    assert np.array_equal(a.omega, b.omega) and np.array_equal(a.v, b.v)


def test_plausible_names_what_a_table_breaks(fe):
    from favbot_rl.analysis import calibrate

    base = calibrate.read_sweep_csv(fe.TARGETS)
    v, w = base.v.copy(), base.omega.copy()
    w[_row(base, 57)] = -0.25                        # a 57 kHz turn faster than the printed 59 kHz one
    v[_row(base, 10)] = 7.2                          # 10 kHz faster than 9 kHz
    bad = calibrate.Sweep(base.freq_khz, v, base.v_t, base.v_l, w)
    assert fe.plausible(bad) == ["9 kHz the fastest", "59 kHz the fastest turn"]


def test_band_offenders_name_the_rows_that_break_a_band():
    from favbot_rl.analysis import paper

    rec = [{"freq_khz": f, "v": 1.0 if f in paper.MOVING_KHZ else 0.0, "omega": 0.0} for f in range(1, 101)]
    assert paper.band_offenders(rec) == {"moving_dead": [], "still_moving": []}
    rec[0]["v"] = 0.1                                # 1 kHz still
    rec[12]["omega"] = 0.02                          # 13 kHz turns
    assert paper.band_offenders(rec) == {"moving_dead": [13], "still_moving": [1]}
