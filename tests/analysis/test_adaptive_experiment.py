"""``experiments/adaptive.py``'s pieces (the full run trains nothing but evaluates for many
minutes): a held-out robot's own-sweep table, the issue's checks and the report."""

from __future__ import annotations

import json

import pytest


@pytest.fixture(scope="module")
def adaptive(load_script):
    return load_script("experiments/adaptive.py")


def _row(name, kind, success, time_s, ci=True):
    stat = lambda m: {"mean": m, "ci95": [m - 0.01, m + 0.01] if ci and m is not None else [None, None]}
    return {"controller": name, "kind": kind, "test_set": "x", "episodes": 100, "success": stat(success),
            "mission_time_s": stat(time_s), "time_with_failures_s": stat(time_s), "seeds": [0, 1, 2]}


def _results(adaptive_success, adaptive_time):
    res = {}
    for robot in ("nominal", "f0_-10", "f0_+10", "teflon"):
        rows = [_row("set1", "paper_table", 0.5, 200.0), _row("ppo-adaptive", "learned", adaptive_success, adaptive_time)]
        rows.append(_row("ppo-freq-duration", "learned", 0.99, 50.0) if robot == "nominal"
                    else _row("own-sweep", "sweep_table", 0.97, 90.0))
        res[robot] = {"rows": rows, "own_table": None if robot == "nominal" else "STRAIGHT 8 kHz / 2 s"}
    return res


def test_checks_pass_and_fail_on_the_numbers(adaptive):
    good = adaptive.checks(_results(0.97, 55.0), "ppo-adaptive", "ppo-freq-duration")
    assert len(good) == 8 and all(c["passed"] for c in good)
    slow = adaptive.checks(_results(0.97, 120.0), "ppo-adaptive", "ppo-freq-duration")
    assert [c["passed"] for c in slow if "1.3 x" in c["check"]] == [False] * 3     # 120 / 90 > 1.3
    assert [c["passed"] for c in slow if "1.15 x" in c["check"]] == [False]        # 120 / 50 > 1.15
    weak = adaptive.checks(_results(0.30, 55.0), "ppo-adaptive", "ppo-freq-duration")
    assert not any(c["passed"] for c in weak if c["check"].startswith("success"))
    none = adaptive.checks(_results(0.0, None), "ppo-adaptive", "ppo-freq-duration")   # no success at all
    assert not any(c["passed"] for c in none)


def test_report_lists_every_robot_and_check(adaptive):
    res = _results(0.5, 80.0)
    meta = {"episodes": 100, "seed": 1000, "trials": 16, "model": "m", "sweep_cost_h": 2.96,
            "command": "python experiments/adaptive.py"}
    md = adaptive.markdown(res, meta, adaptive.checks(res, "ppo-adaptive", "ppo-freq-duration"))
    for robot in ("nominal", "f0_-10", "f0_+10", "teflon"):
        assert f"## {robot} " in md
    assert "| f0_-10 | success >= 0.95 | 0.500 | NO |" in md and "2.96 h of driving" in md


@pytest.mark.slow
def test_own_sweep_table_follows_the_shifted_robot(adaptive, tmp_path):
    # 16 trials, as the experiment: with 2-4 the -10 % robot's CCW turns are too noisy for
    # make-table's LEFT rule (no frequency turns CCW at the speed floor)
    from favbot_rl.actuation import load_table
    table = adaptive.own_sweep_table("f0_-10", adaptive.ROBOTS["f0_-10"], tmp_path, trials=16)
    t = load_table(str(table))
    assert t.straight.freq_khz == 8          # the nominal robot's sweep gives 9 kHz; 0.9 x 9 = 8.1
    assert (tmp_path / "sweeps" / "f0_-10" / "robot.yaml").exists()
    stamp = table.stat().st_mtime_ns
    assert adaptive.own_sweep_table("f0_-10", adaptive.ROBOTS["f0_-10"], tmp_path, trials=16) == table   # reused
    assert table.stat().st_mtime_ns == stamp


def test_a_sweep_of_another_model_is_not_reused(adaptive, tmp_path):
    """A committed own sweep made on another model (a refit of favbot, a dynamics revision) or
    with other trials is stale: own_sweep_table reruns it instead of reusing it."""
    from favbot_rl.cli.sweep import sweep_robot
    from favbot_rl.physics.dynamics import model_version
    sets = adaptive.ROBOTS["f0_-10"]
    today = model_version(sweep_robot("favbot", list(sets)))
    assert today != model_version(sweep_robot("favbot", []))       # the shifted robot's own model
    d = tmp_path / "sweeps" / "f0_-10"
    d.mkdir(parents=True)
    assert not adaptive.sweep_is_current(d, sets, 16)               # no sweep
    for meta, current in [({"model": today, "trials": 16, "seed": adaptive.SWEEP_SEED}, True),
                          ({"model": "dynamics-2/favbot_f0x0.900@0000000000", "trials": 16,
                            "seed": adaptive.SWEEP_SEED}, False),
                          ({"trials": 16, "seed": adaptive.SWEEP_SEED}, False),   # names no model
                          ({"model": today, "trials": 2, "seed": adaptive.SWEEP_SEED}, False),
                          ({"model": today, "trials": 16, "seed": 0}, False)]:
        (d / "sweep.json").write_text(json.dumps({**meta, "records": []}))
        assert adaptive.sweep_is_current(d, sets, 16) is current, meta


def test_the_turning_band_moves_with_the_resonance_scale(adaptive):
    tb = adaptive.turns_by_scale((0.9, 1.0, 1.1))
    cw = [r["fastest_cw_khz"] for r in tb["per_scale"]]
    assert cw[0] < cw[1] < cw[2] and cw[1] == 57        # the nominal robot's SEARCH frequency
    assert tb["best_worst_case_cw_rad_s"] < 0.05          # no one frequency turns all three well


def test_known_scale_table_scales_the_tuned_table(adaptive, tmp_path):
    from favbot_rl.actuation import Mode, load_table
    assert adaptive.robot_scale(adaptive.ROBOTS["f0_+10"]) == 1.10
    assert adaptive.robot_scale(adaptive.ROBOTS["teflon"]) is None
    assert adaptive.known_scale_table("teflon", adaptive.ROBOTS["teflon"], tmp_path) is None
    path = adaptive.known_scale_table("f0_-10", adaptive.ROBOTS["f0_-10"], tmp_path)
    t, tuned = load_table(str(path)), load_table("tuned")
    assert t == tuned.resonance_scaled(0.9) and t.search.freq_khz == 51
    assert [t[m].duration_s for m in Mode] == [tuned[m].duration_s for m in Mode]


def test_insert_row_replaces_or_places_after_tuned(adaptive):
    rows = [_row("set1", "paper_table", 0.5, 200.0), _row("tuned", "tuned_table", 0.9, 70.0),
            _row("own-sweep", "sweep_table", 0.97, 90.0)]
    new = _row("tuned-scaled", "tuned_table", 0.98, 85.0)
    once = adaptive._insert_row(rows, new)
    assert [r["controller"] for r in once] == ["set1", "tuned", "tuned-scaled", "own-sweep"]
    twice = adaptive._insert_row(once, _row("tuned-scaled", "tuned_table", 0.5, 99.0))
    assert [r["controller"] for r in twice] == ["set1", "tuned", "tuned-scaled", "own-sweep"]
    assert twice[2]["success"]["mean"] == 0.5
