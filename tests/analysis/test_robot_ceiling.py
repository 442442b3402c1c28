"""``experiments/robot_ceiling.py``'s pieces: which runs count as finished (reused, not
retrained), the overrides each held-out robot is trained and tuned with, and its table."""

from __future__ import annotations

import json

import pytest
import yaml


@pytest.fixture(scope="module")
def ceiling(load_script):
    return load_script("experiments/robot_ceiling.py")


def _run(tmp_path, last: str | None, updates: int = 3):
    run = tmp_path / "run"
    (run / "checkpoints").mkdir(parents=True)
    (run / "config.yaml").write_text(yaml.safe_dump({"total_timesteps": 8 * 4 * updates, "num_envs": 8,
                                                     "num_steps": 4}))
    if last is not None:
        (run / "checkpoints" / "latest.json").write_text(json.dumps({"name": last}))
    return run


def test_a_run_is_finished_only_at_its_configs_last_update(ceiling, tmp_path):
    assert ceiling.run_finished(_run(tmp_path / "a", "ckpt_00000003"))
    assert not ceiling.run_finished(_run(tmp_path / "b", "ckpt_00000002"))     # cut short: resumed
    assert not ceiling.run_finished(_run(tmp_path / "c", None))
    assert not ceiling.run_finished(tmp_path / "absent")


def test_each_held_out_robot_is_trained_and_tuned_on_its_own_overrides(ceiling):
    assert ceiling._sets("f0_-10") == ["--set", "robot.f0_scale=0.90"]
    assert ceiling._sets("teflon") == ["--set", "robot.substrate=teflon"]
    assert set(ceiling.HELD_OUT) <= set(ceiling.ROBOTS) and "nominal" not in ceiling.HELD_OUT


def test_markdown_counts_failures_and_names_the_model(ceiling):
    row = {"robot": "f0_+10", "row": "policy-seed0", "model": "dynamics-2/favbot_f0x1.100@x", "episodes": 10,
           "success": 0.9, "success_ci95": [0.6, 0.98], "failures": 1, "mission_time_s": 60.0,
           "mission_time_ci95": [50.0, 70.0], "time_with_failures_s": 84.0, "time_with_failures_ci95": [60.0, 110.0]}
    md = ceiling.markdown([row], {"episodes": 10, "seed": 1000})
    assert "| f0_+10 | policy-seed0 | 0.900 [0.600, 0.980] | 1 | 60.0 [50.0, 70.0] | 84.0 [60.0, 110.0] |" in md
    assert "`dynamics-2/favbot_f0x1.100@x`" in md
