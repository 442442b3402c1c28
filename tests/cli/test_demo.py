"""README's main job runs end to end (tiny budget) and writes what it promises."""

import json

import pytest

from favbot_rl.cli import main


@pytest.mark.slow
def test_demo_end_to_end(tmp_path, capsys):
    assert main(["demo", "--out", str(tmp_path), "--episodes", "4", "--trials", "1"]) == 0
    out = capsys.readouterr().out
    assert "CNN + Set 1" in out and "CNN + Set 2" in out and "oracle + Set 1" in out
    assert "PPO ppo-freq-duration" in out and "learned policy vs the paper's Set 1" in out
    metrics = json.loads((tmp_path / "metrics.json").read_text())
    assert set(metrics) == {"CNN + Set 1", "CNN + Set 2", "oracle + Set 1", "PPO ppo-freq-duration"}
    assert all(m["episodes"] == 4 for m in metrics.values())
    for name in ("sweep.png", "trajectories.png", "trajectories_set1.png", "trajectories_policy.png",
                 "episode_set1.gif", "episode_policy.gif"):
        assert (tmp_path / name).stat().st_size > 1000, name


def test_demo_refuses_bad_episodes(tmp_path, capsys):
    assert main(["demo", "--out", str(tmp_path), "--episodes", "0"]) == 2
    assert "--episodes" in capsys.readouterr().err
