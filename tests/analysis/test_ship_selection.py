"""The checkpoint rule of experiments/ship_policies.py: success >= 0.995, else the highest
success, then the shortest mission time (among every checkpoint tied at the highest success,
not only the first of them)."""

from __future__ import annotations

import pytest


@pytest.fixture(scope="module")
def sp(load_script):
    return load_script("experiments/ship_policies.py")


def _rows(*pairs):
    return [{"checkpoint": f"ckpt_{i:08d}", "success": s, "mission_time_s": t} for i, (s, t) in enumerate(pairs)]


def test_below_the_floor_ties_at_the_highest_success_go_to_the_shortest_time(sp):
    # ppo-freq-duration seed 0's validation (info.json): all five at 0.98667, 280 the shortest
    rows = _rows((0.98667, 49.98), (0.98667, 50.08), (0.98667, 48.25), (0.98667, 49.37), (0.98667, 50.06))
    assert sp.pick(rows)["checkpoint"] == "ckpt_00000002"


def test_the_floor_first_then_time(sp):
    rows = _rows((0.99, 40.0), (0.996, 55.0), (1.0, 52.0))
    assert sp.pick(rows)["checkpoint"] == "ckpt_00000002"
    # below the floor, a faster checkpoint with lower success loses to the most successful one
    rows = _rows((0.98, 40.0), (0.99, 60.0), (0.97, 30.0))
    assert sp.pick(rows)["checkpoint"] == "ckpt_00000001"


def test_equal_times_keep_the_earliest(sp):
    rows = _rows((1.0, 50.0), (1.0, 50.0))
    assert sp.pick(rows)["checkpoint"] == "ckpt_00000000"


def test_a_finished_run_is_reused_only_on_the_model_it_trained_on(sp, tmp_path):
    """A run trained before the robot was refitted must not be shipped as today's policy."""
    import json
    import re

    from favbot_rl.config import save
    from favbot_rl.envs.config import EnvConfig
    from favbot_rl.envs.core import FavbotEnv
    from favbot_rl.physics.dynamics import model_version

    save(EnvConfig(), tmp_path / "env_config.yaml")
    today = model_version(*FavbotEnv(EnvConfig()).robot_cfgs)
    (tmp_path / "metrics.json").write_text(json.dumps({"model": today, "rows": []}))
    sp.check_run_model(tmp_path)
    for trained, shown in (("dynamics-2/favbot@0000000000", "dynamics-2/favbot@0000000000"),
                           (None, "(none recorded)")):
        (tmp_path / "metrics.json").write_text(json.dumps({"model": trained, "rows": []}))
        with pytest.raises(SystemExit, match=f"trained on the model {re.escape(shown)}, today's is dynamics-2/favbot@"):
            sp.check_run_model(tmp_path)
