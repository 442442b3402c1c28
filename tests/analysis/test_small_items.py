"""Small visible things: GIFs hold the frame count they report and play at their fps; CIs of
positive quantities never go negative; the trajectory legend covers no axis label; ``train
--help`` lists env ids, configs and defaults."""

from __future__ import annotations

import types

import numpy as np
import pytest

from favbot_rl.analysis.plots import episode as E
from favbot_rl.analysis.stats import mean_ci


def fake_rollout(n=12, still=(4, 5)):
    """One episode of ``n`` cycles; the robot does not move during cycles ``still``."""
    pose = np.zeros((1, n + 1, 3))
    x = 0.0
    for t in range(1, n + 1):
        x += 0.0 if t in still else 1.0
        pose[0, t] = [x, 0.3 * t if t not in still else pose[0, t - 1, 1], 0.1 * t if t not in still else pose[0, t - 1, 2]]
    frames = np.zeros((1, n + 1, 30, 40), np.uint8)
    for t in range(n + 1):
        frames[0, t, :, : 3 * t % 40] = 200 if t not in still else frames[0, t - 1, 0, 0]
    for t in still:
        frames[0, t] = frames[0, t - 1]
    return types.SimpleNamespace(
        cycles=np.array([n]), pose=pose, target=np.tile([[[15.0, 3.0, 0.0]]], (1, n + 1, 1)),
        frames=frames, modes=np.zeros((1, n), np.int32), success=np.array([True]),
        time_s=np.linspace(0, 60, n + 1)[None])


def test_gif_frame_count_and_delay(tmp_path):
    from PIL import Image
    ro = fake_rollout()
    n = E.episode_gif(ro, 0, tmp_path / "e.gif", fps=4.0)
    with Image.open(tmp_path / "e.gif") as im:
        assert im.n_frames == n
        delays = []
        for k in range(im.n_frames):
            im.seek(k)
            delays.append(im.info["duration"])
    assert delays[0] == 250 and all(d % 250 == 0 and d >= 250 for d in delays)
    assert delays[-1] >= 5 * 250          # the last frame is held
    assert sum(delays) == 250 * (ro.cycles[0] + 1 + 4)   # every cycle shown, 250 ms each


def test_positive_ci_cannot_go_negative():
    x = [5.0, 10.0, 281.0]                     # 3 seeds, very spread: t interval goes below 0
    plain, pos = mean_ci(x), mean_ci(x, positive=True)
    assert plain["ci95"][0] < 0
    assert 0 < pos["ci95"][0] < pos["mean"] < pos["ci95"][1] and pos["mean"] == plain["mean"]
    assert mean_ci([0.0, 0.0], positive=True)["ci95"] == [0.0, 0.0]
    with pytest.raises(ValueError):
        mean_ci([-1.0, 2.0], positive=True)


def test_trajectory_legend_covers_no_axis_label(tmp_path, monkeypatch):
    got = {}
    monkeypatch.setattr(E, "_save", lambda fig, path: got.setdefault("fig", fig))
    ro = fake_rollout()
    ro.cycles = np.array([12, 12, 12])
    for k in ("pose", "target", "frames", "modes", "time_s"):
        setattr(ro, k, np.repeat(getattr(ro, k), 3, axis=0))
    ro.success = np.array([True, False, True])
    E.plot_trajectories(ro, [0, 1, 2], tmp_path / "t.png")
    fig = got["fig"]
    fig.canvas.draw()
    r = fig.canvas.get_renderer()
    legends = fig.legends + [a.get_legend() for a in fig.axes if a.get_legend() is not None]
    assert legends
    labels = [t.get_window_extent(r) for a in fig.axes for t in (a.xaxis.label, a.yaxis.label, a.title)]
    for leg in legends:
        box = leg.get_window_extent(r)
        assert not any(box.overlaps(lb) for lb in labels)
        for a in fig.axes:
            assert not box.overlaps(a.get_window_extent(r))


def test_train_help_lists_envs_configs_defaults(capsys):
    from favbot_rl.cli import main
    with pytest.raises(SystemExit):
        main(["train", "--help"])
    out = capsys.readouterr().out
    for s in ("favbot/FAVbot-v0", "favbot/FAVbotDuration-v0", "favbot/FAVbotDurationFlat-v0",
              "favbot/FAVbotModes-v0", "ppo_jax", "easy", "static_freq", "ppo_sb3", "dqn_sb3",
              "defaults: --algo ppo-jax"):
        assert s in out, s


def test_help_env_ids_are_the_registered_ones():
    from favbot_rl.cli.train import DEFAULT_CONFIGS
    from favbot_rl.envs.registration import ENV_CONFIGS
    assert set(DEFAULT_CONFIGS) == set(ENV_CONFIGS)
