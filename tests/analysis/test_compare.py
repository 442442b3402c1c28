"""``favbot-rl compare``'s pieces (the full comparison is too long for a test): the
perturbed robot, the markdown table, the plot and bad arguments."""

from __future__ import annotations

import pytest

from favbot_rl import cli
from favbot_rl.analysis.compare import markdown, perturbed_robot
from favbot_rl.analysis.plots.compare import plot
from favbot_rl.physics.params import load_robot


def test_perturbed_robot_shifts_every_resonance(tmp_path):
    path = perturbed_robot(0.05, tmp_path / "r.yaml")
    base, shifted = load_robot("favbot"), load_robot(str(path))
    assert len(base.modes) == len(shifted.modes)
    for a, b in zip(base.modes, shifted.modes):
        assert b.calib == pytest.approx(1.05 * a.calib)
        assert (b.q, b.gain, b.bristle) == (a.q, a.gain, a.bristle)


def _metrics(sr, t):
    stat = lambda m: {"mean": m, "ci95": [m - 1, m + 1]}
    return {"success_rate": {"mean": sr, "ci95": [sr - 0.01, min(1.0, sr + 0.01)]},
            "mission_time_s": stat(t), "energy_j": stat(50.0), "cycles": stat(10.0)}


def test_markdown_and_plot(tmp_path):
    rows = [{"robot": "nominal", "controller": "set1", "label": "Set 1", "metrics": _metrics(1.0, 72.0)},
            {"robot": "nominal", "controller": "policy:x", "label": "PPO x", "metrics": _metrics(0.99, 36.0)}]
    md = markdown(rows, {"episodes": 10, "scenario": "static", "seed": 1000, "command": "favbot-rl compare"})
    assert "| nominal | PPO x | 0.990 [0.980, 1.000] | 36.0 [35.0, 37.0]" in md and "-50.0 %" in md
    plot(rows, tmp_path / "p.png")
    assert (tmp_path / "p.png").stat().st_size > 1000


@pytest.mark.parametrize("argv, needle", [(["--episodes", "0"], "--episodes"),
                                          (["--f0-shift", "2"], "--f0-shift"),
                                          (["--policy", "nope"], "shipped policies")])
def test_bad_arguments_exit_2(tmp_path, capsys, argv, needle):
    assert cli.main(["compare", "--out", str(tmp_path), *argv]) == 2
    assert needle in capsys.readouterr().err


def test_plot_tolerates_a_ci_end_a_rounding_below_the_mean(tmp_path):
    m = _metrics(1.0, 72.0)
    m["success_rate"]["ci95"] = [0.996, 0.9999999999]
    plot([{"robot": "nominal", "controller": "set1", "label": "Set 1", "metrics": m}], tmp_path / "p.png")


def test_kind_summary_aggregates_training_seeds():
    from favbot_rl.analysis.compare import kind_summary, policy_kind

    assert policy_kind("ppo-freq-seed2", {}) == "ppo-freq"
    assert policy_kind("x", {"kind": "ppo-freq-duration"}) == "ppo-freq-duration"
    rows = [{"robot": "nominal", "controller": "set1", "label": "Set 1", "metrics": _metrics(1.0, 80.0)}]
    for seed, (sr, t) in enumerate([(1.0, 40.0), (0.98, 48.0), (1.0, 44.0)]):
        rows.append({"robot": "nominal", "controller": f"policy:p{seed}", "label": f"PPO p{seed}",
                     "kind": "ppo-fd", "train_seed": seed, "metrics": _metrics(sr, t)})
    rows.append({"robot": "nominal", "controller": "policy:lone", "label": "PPO lone", "kind": "lone",
                 "train_seed": 0, "metrics": _metrics(1.0, 60.0)})
    (k,) = kind_summary(rows)          # a kind with one seed gets no aggregate row
    assert k["kind"] == "ppo-fd" and k["seeds"] == [0, 1, 2]
    assert k["success_rate"]["mean"] == pytest.approx(0.99333, abs=1e-4)
    assert k["success_range"] == [0.98, 1.0] and k["time_range"] == [40.0, 48.0]
    assert k["mission_time_s"]["mean"] == pytest.approx(44.0)
    assert k["mission_time_s"]["ci95"][0] < 44.0 < k["mission_time_s"]["ci95"][1]
    assert k["vs_set1_time"]["mean"] == pytest.approx(-45.0)
    assert 0.0 <= k["success_rate"]["ci95"][0] and k["success_rate"]["ci95"][1] == 1.0   # clipped
    md = markdown(rows, {"episodes": 10, "scenario": "static", "seed": 1000, "command": "c"})
    assert "| nominal | ppo-fd | 3 (0, 1, 2) | 0.993" in md and "-45.0 %" in md
