"""``evaluate --controller policy`` runs the scenario saved with the policy unless
``--scenario`` overrides it, and says which."""

from __future__ import annotations

import json

import pytest

from favbot_rl.analysis import evaluate as E
from favbot_rl.cli import main
from favbot_rl.config import to_dict
from favbot_rl.control.learned import load_policy


@pytest.fixture
def captured(monkeypatch):
    seen = {}

    def fake_evaluate(controller, table, episodes, seed, scenario, env_cfg, **kw):
        seen.update(scenario=scenario, env_cfg=env_cfg)
        m = {"success_rate": {"mean": 1.0, "ci95": [1.0, 1.0]}, "scenario": to_dict(scenario),  # as evaluate
             "model": "dynamics-2/favbot@fake"}
        for k in ("mission_time_s", "energy_j", "cycles", "search_cycles", "turn_reversals_per_episode",
                  "final_distance_cm", "time_with_failures_s"):
            m[k] = {"mean": 1.0, "ci95": [1.0, 1.0]}
        return m
    monkeypatch.setattr(E, "evaluate", fake_evaluate)
    return seen


def test_policy_scenario_by_default(tmp_path, capsys, captured):
    pol = load_policy("ppo-freq")
    assert main(["evaluate", "--controller", "policy", "--policy", "ppo-freq", "--episodes", "2",
                 "--out", str(tmp_path / "e")]) == 0
    assert captured["scenario"] == pol.env_cfg.scenario and captured["env_cfg"] == pol.env_cfg
    assert "scenario = the one ppo-freq was trained on" in capsys.readouterr().out
    m = json.loads((tmp_path / "e" / "metrics.json").read_text())
    assert m["scenario"] == to_dict(pol.env_cfg.scenario)


def test_scenario_override_is_said(tmp_path, capsys, captured):
    pol = load_policy("ppo-freq")
    other = "moving" if pol.env_cfg.scenario != E.load_scenario("moving") else "static"
    assert main(["evaluate", "--controller", "policy", "--policy", "ppo-freq", "--episodes", "2",
                 "--scenario", other, "--out", str(tmp_path / "e")]) == 0
    assert captured["scenario"] == E.load_scenario(other)
    assert f"--scenario {other}, not the one ppo-freq was trained on" in capsys.readouterr().out


def test_table_controller_keeps_static_default(tmp_path, captured):
    assert main(["evaluate", "--episodes", "2", "--out", str(tmp_path / "e")]) == 0
    assert captured["scenario"] == E.load_scenario("static")
