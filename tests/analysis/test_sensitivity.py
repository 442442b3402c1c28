"""The sensitivity table (analysis.sensitivity): each headline comparison per robot, its
verdict from the CIs, and the robots where the nominal verdict holds."""

import json

import pytest

from favbot_rl.analysis import sensitivity


def _row(controller, test_set, t, half=5.0, success=0.9, kind=None):
    kind = kind or ("learned" if controller.startswith("ppo") else "paper_table")
    return {"controller": controller, "kind": kind, "test_set": test_set, "episodes": 200,
            "success": {"mean": success, "ci95": [success - 0.05, success + 0.05]},
            "mission_time_s": {"mean": t, "ci95": [t - half, t + half]},
            "time_with_failures_s": {"mean": t, "ci95": [t - half, t + half]}, "seeds": []}


def _rows():
    times = {"in_distribution": dict(set1=100, set2=102, tuned=65, **{"ppo-a": 52, "ppo-b": 60}),
             "ensemble/m0": dict(set1=117, set2=157, tuned=92, **{"ppo-a": 88, "ppo-b": 70}),
             "ensemble/m1": dict(set1=90, set2=60, tuned=80, **{"ppo-a": 95, "ppo-b": 50})}
    return [_row(c, ts, t) for ts, d in times.items() for c, t in d.items()]


def test_verdicts_follow_the_cis_and_the_best_learned_kind_is_the_nominal_one():
    s = sensitivity.sensitivity(_rows())
    assert s["learned"] == "ppo-a"          # 52 s on the nominal robot, though ppo-b is faster elsewhere
    nominal, m0, m1 = s["robots"]
    assert [e["robot"] for e in s["robots"]] == ["nominal", "ensemble/m0", "ensemble/m1"]
    assert nominal["set2_vs_set1"]["verdict"] == "level"          # 102 vs 100, CIs +-5 overlap
    assert m0["set2_vs_set1"]["verdict"] == "slower" and m1["set2_vs_set1"]["verdict"] == "faster"
    assert nominal["learned_vs_tuned"]["verdict"] == "faster"     # 52 vs 65
    assert m0["learned_vs_tuned"]["verdict"] == "level"           # 88 vs 92
    assert m1["learned_vs_set1"]["verdict"] == "level"            # 95 vs 90
    assert m0["learned_vs_set1"]["change"] == pytest.approx((88 - 117) / 117)
    assert s["holds"]["set2_vs_set1"] == {"nominal": "level", "holds_on": ["nominal"], "robots": 3}
    assert s["holds"]["learned_vs_set1"]["holds_on"] == ["nominal", "ensemble/m0"]


def test_write_reads_the_leaderboard_and_applies_only_with_an_ensemble(tmp_path):
    rows = _rows()
    (tmp_path / "leaderboard.json").write_text(json.dumps({"rows": rows}))
    s = sensitivity.write(tmp_path)
    md = (tmp_path / "sensitivity.md").read_text()
    assert json.loads((tmp_path / "sensitivity.json").read_text()) == s
    assert "| ensemble/m1 | -33.3 % (faster) |" in md and "holds on 2 of 3 robots" in md
    assert sensitivity.applies(rows)
    assert not sensitivity.applies([r for r in rows if not r["test_set"].startswith("ensemble/")])
    assert not sensitivity.applies([r for r in rows if r["controller"] != "tuned"])
    with pytest.raises(ValueError, match="no learned row"):
        sensitivity.sensitivity([r for r in rows if r["kind"] != "learned"])
