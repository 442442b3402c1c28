"""``favbot-rl ablate`` training cells, end to end on a tiny budget: a killed training is
recorded as a failed cell while the other cell resumes its checkpoint and finishes, cells
that train the same thing share one run, a rerun reuses it and skips finished cells."""

from __future__ import annotations

import json

import pytest
import yaml

from favbot_rl import cli
from favbot_rl.analysis.ablate import expand, parse_grid, run_grid

# 4 PPO updates of 64 env steps in 2 chunks, a tiny network; 8 evaluation episodes
TINY_PPO = {"controller": "ppo", "episodes": 8,
            "train": {"config": "easy", "timesteps": 256,
                      "ppo": {"num_envs": 8, "num_steps": 8, "minibatches": 1, "epochs": 1,
                              "updates_per_chunk": 2, "channels": [4, 4], "hidden": 8},
                      "env": {"robot": "favbot"}}}
# the same training run (nominal robot, seed 0), evaluated on the nominal and a -5 % robot
GRID = {"name": "tiny_train", "base": TINY_PPO, "axes": {"robot.f0_shift": [0.0, -0.05]},
        "seeds": [0]}
A, B = "000_f0_shift=0_seed=0", "001_f0_shift=-0.05_seed=0"


def _kill_after_one_chunk(monkeypatch):
    """Make training stop after one chunk (checkpoint written) and raise, as if killed."""
    from favbot_rl.agents import ppo

    real = ppo.train_loop

    def killed(cfg, env_cfg, out, **kw):
        runner, rows = real(cfg, env_cfg, out, max_chunks=1, **kw)
        if rows[-1]["update"] < cfg.num_updates:
            raise RuntimeError("training killed for the test")
        return runner, rows
    monkeypatch.setattr(ppo, "train_loop", killed)


@pytest.mark.slow
def test_training_cells_fail_resume_share_and_skip(tmp_path, capsys, monkeypatch):
    out = tmp_path / "out"
    grid = parse_grid(GRID)
    _kill_after_one_chunk(monkeypatch)
    s = run_grid(grid, out, log=lambda *a: None)
    # A: killed mid-training -> a failed cell; B: resumed the run from A's checkpoint, finished it
    assert "training killed for the test" in (out / "cells" / A / "error.txt").read_text()
    assert not (out / "cells" / A / "metrics.json").exists()
    mb = json.loads((out / "cells" / B / "metrics.json").read_text())
    t = mb["train"]
    assert t["trained_here"] and t["resumed"] and (t["env_steps"], t["updates"]) == (256, 4)
    assert t["wall_s"] > 0 and mb["seed"] == 1000 and mb["episodes"] == 8       # eval seed 1000 + 0
    assert [len(r["done"]) for r in s["rows"]] == [0, 1] and s["rows"][0]["failed"] == [0]
    runs = sorted(p.name for p in (out / "runs").iterdir() if p.is_dir())
    assert runs == [t["run"]] and t["run"].startswith("easy_seed=0_")
    run = out / "runs" / t["run"]
    assert yaml.safe_load((run / "env_config.yaml").read_text())["robot"] == "favbot"
    assert json.loads((run / "train_info.json").read_text())["updates"] == 4
    # B's evaluation robot: the derived one, every resonance 5 % lower
    cfg_b = json.loads((out / "cells" / B / "config.json").read_text())["resolved"]
    assert cfg_b["robot"]["name"] == "favbot_f0x0.950" and cfg_b["train"]["env"]["robot"] == "favbot"
    assert cfg_b["env"]["robot"].endswith(".yaml") and (out / "derived").is_dir()
    assert cfg_b["train"]["config"]["seed"] == 0 and cfg_b["eval_seed"] == 1000

    # rerun through the CLI, nothing killed: B skipped, A reuses the finished run (no training)
    monkeypatch.undo()
    path = tmp_path / "grid.yaml"
    path.write_text(yaml.safe_dump(GRID))
    mtime = (out / "cells" / B / "metrics.json").stat().st_mtime_ns
    capsys.readouterr()
    assert cli.main(["ablate", str(path), "--out", str(out)]) == 0
    assert "1 already done, running 1" in capsys.readouterr().out
    assert (out / "cells" / B / "metrics.json").stat().st_mtime_ns == mtime
    ma = json.loads((out / "cells" / A / "metrics.json").read_text())
    assert not ma["train"]["trained_here"] and ma["train"]["run"] == t["run"]
    assert not (out / "cells" / A / "error.txt").exists()
    s = json.loads((out / "summary.json").read_text())
    assert [len(r["done"]) for r in s["rows"]] == [1, 1]
    assert s["rows"][1]["train_env_steps"]["mean"] == 256
    md = (out / "summary.md").read_text()
    assert "| f0_shift |" not in md and "| robot.f0_shift |" in md and "train wall (s)" in md
    assert (out / "summary.png").exists()
    assert len(expand(grid)) == 2


def test_failed_training_cell_recorded_others_run(tmp_path, monkeypatch):
    """A training that raises (bad luck, out of memory, ...) fails its cell only."""
    from favbot_rl.agents import ppo

    def broken(cfg, env_cfg, out, **kw):
        if cfg.seed == 1:
            raise MemoryError("no memory left for the test")
        raise RuntimeError("unexpected")
    monkeypatch.setattr(ppo, "train_loop", broken)
    grid = parse_grid({"name": "mixed", "base": {"episodes": 4, "eval_seed": 100},
                       "axes": {"cases": [{"label": "rl", "controller": "ppo",
                                           "train": TINY_PPO["train"]},
                                          {"label": "oracle", "controller": "oracle",
                                           "env": {"max_time_s": 30.0}}]},
                       "seeds": [1]})
    s = run_grid(grid, tmp_path, log=lambda *a: None)
    err = (tmp_path / "cells" / "000_rl_seed=1" / "error.txt").read_text()
    assert err.startswith("MemoryError: no memory left for the test")
    assert json.loads((tmp_path / "cells" / "000_rl_seed=1" / "config.json").read_text())[
        "resolved"]["train"]["config"]["seed"] == 1
    m = json.loads((tmp_path / "cells" / "001_oracle_seed=1" / "metrics.json").read_text())
    assert m["seed"] == 101 and m["episodes"] == 4 and "train" not in m
    assert [r["failed"] for r in s["rows"]] == [[1], []]
