"""kill -9 during a short training run, then resume: the learning curve is contiguous and
equal to an uninterrupted run's (``benchmarks/kill_resume.py`` with fewer kill points; the
README gives the 20-kill count). Also, fast: a kill between the checkpoint and
``metrics.json`` loses no row, since the curve is committed with the checkpoint."""

from __future__ import annotations

import json

import pytest


@pytest.fixture(scope="module")
def bench(load_script):
    return load_script("benchmarks/kill_resume.py")


@pytest.mark.slow
def test_kill_at_random_points_then_resume(bench, tmp_path, capsys):
    assert bench.main(["--kills", "3", "--updates", "12", "--seed", "1", "--workdir", str(tmp_path)]) == 0
    assert "kills survived: 3/3" in capsys.readouterr().out


@pytest.mark.slow
def test_metrics_json_lagging_the_checkpoint_loses_no_row(tmp_path, capsys):
    """The kill of issue 15: after the checkpoint, before metrics.json. Simulated by putting
    back the previous metrics.json; the resumed curve is still 1..N."""
    from favbot_rl.agents import ppo
    from favbot_rl.agents.config import load_ppo_config, resolve_env_config

    cfg = load_ppo_config("easy", num_envs=8, num_steps=4, minibatches=2, epochs=1, updates_per_chunk=2,
                          total_timesteps=6 * 32, max_time_s=20.0)
    env_cfg = resolve_env_config(cfg)
    trainer = ppo.make_trainer(cfg, env_cfg)
    _, ref = ppo.train_loop(cfg, env_cfg, tmp_path / "ref", progress=False, trainer=trainer)
    out = tmp_path / "run"
    ppo.train_loop(cfg, env_cfg, out, progress=True, trainer=trainer, max_chunks=1)
    cap = capsys.readouterr()
    assert "ppo-jax: compiling the update chunk" in cap.out   # said before the bar sits at 0 %
    assert cap.out.index("compiling") < cap.out.index("compiled the update chunk in")
    stale = (out / "metrics.json").read_text()
    ppo.train_loop(cfg, env_cfg, out, resume=True, progress=False, trainer=trainer, max_chunks=1)
    (out / "metrics.json").write_text(stale)          # metrics.json one checkpoint behind
    _, rows = ppo.train_loop(cfg, env_cfg, out, resume=True, progress=False, trainer=trainer)
    strip = lambda rs: [{k: v for k, v in r.items() if not k.startswith("perf/")} for r in rs]
    assert [r["update"] for r in rows] == list(range(1, 7))
    assert strip(rows) == strip(ref)
    assert strip(json.loads((out / "metrics.json").read_text())["rows"]) == strip(ref)
