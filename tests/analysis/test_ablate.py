"""``favbot-rl ablate``: grid validation and expansion, dry run, a tiny real run, resume,
a failed cell recorded while the others complete, and the spawn worker pool."""

from __future__ import annotations

import json

import pytest
import yaml

from favbot_rl import cli
from favbot_rl.analysis.ablate import expand, load_grid, parse_grid, run_grid

# tiny and fast: oracle controller, 8 episodes, short missions
TINY = {"name": "tiny",
        "base": {"controller": "oracle", "episodes": 8, "env": {"max_time_s": 60.0}},
        "axes": {"table_scale": [1.0, 2.0]},
        "seeds": [3]}


def _fail_scaled_cells(monkeypatch):
    """Force every cell whose table was scaled to fail inside ``evaluate``."""
    from favbot_rl.analysis.ablate import cells as ev

    real = ev.evaluate

    def flaky(controller, table, *a, **kw):
        if table.straight.duration_s != 2.0:     # Set 1 straight is 2.0 s; scaled 2x: 4.0 s
            raise RuntimeError("forced failure for the test")
        return real(controller, table, *a, **kw)
    monkeypatch.setattr(ev, "evaluate", flaky)


def _write(tmp_path, data, name="grid.yaml"):
    path = tmp_path / name
    path.write_text(yaml.safe_dump(data))
    return path


def test_shipped_grids_expand():
    act = load_grid("configs/ablations/actuation.yaml")
    cells = expand(act)
    assert len(cells) == 4 * len(act.seeds)      # Set 1, Set 2, Set 1 x 0.5, Set 1 x 2
    assert {(c.settings["actuation"], c.settings["table_scale"]) for c in cells} == \
        {("set1", 1.0), ("set2", 1.0), ("set1", 0.5), ("set1", 2.0)}
    assert cells[0].id == "000_actuation=set1+table_scale=1_seed=1000"
    vis = load_grid("configs/ablations/vision_latency.yaml")
    cells = expand(vis)
    assert len(cells) == 3 * len(vis.seeds)
    assert {c.settings["env"]["vision_s"] for c in cells} == {3.59, 1.0, 0.3}
    assert len({c.id for c in cells}) == len(cells)


def test_expansion_count_and_nested_env_keys():
    g = parse_grid({"axes": {"actuation": ["set1", "set2"], "env.vision_s": [1.0, 2.0, 3.0],
                             "env.scenario.robot_randomization": [0.0, 1.0]},
                    "seeds": [0, 1]})
    cells = expand(g)
    assert len(cells) == 2 * 3 * 2 * 2
    c = cells[-1]
    assert c.settings["env"] == {"vision_s": 3.0, "scenario": {"robot_randomization": 1.0}}
    assert c.settings["controller"] == "table" and c.seed == 1


@pytest.mark.parametrize("data, needle", [
    ({"axes": {"env.vision_latency": [1.0]}}, "vision_latency"),          # unknown env key
    ({"axes": {"temperature": [1.0]}}, "unknown key 'temperature'"),      # unknown plain key
    ({"axes": {"env.vision_s": []}}, "axis 'env.vision_s' is empty"),     # empty axis
    ({"axes": {"env.vision_s": [1.0, "fast"]}}, "'fast'"),                # wrong type (env)
    ({"axes": {"table_scale": ["big"]}}, "table_scale"),                  # wrong type (plain)
    ({"axes": {"env.scenario.moves": [1.5]}}, "env.scenario.moves"),      # wrong type (nested)
    ({"axes": {"controller": ["ppo"]}}, "controller"),
    ({"axes": {"actuation": ["set9"]}}, "no config 'set9'"),
    ({"axes": {"table_scale": [1.0, 100.0]}}, "exceeds the maximum"),   # over-range scale
    ({"axes": {"actuation": ["set1", "set2"], "table_scale": [2.0]}}, "outside the env"),
    ({"axes": {"cases": [{"actuation": "set1"}, 3]}}, "non-empty mapping"),
    ({"axes": {"cases": [{"env": {"vision_s": "x"}}]}}, "env.vision_s"),
    ({"base": {"actuation": "set2"}, "axes": {"cases": [{"actuation": "set1"}]}}, "also in base"),
    ({"axes": {"actuation": ["set1"]}, "seeds": []}, "seeds"),
])
def test_invalid_grid_refused_before_running(tmp_path, capsys, data, needle):
    with pytest.raises(ValueError, match=needle.replace("(", r"\(")):
        parse_grid(data)
    rc = cli.main(["ablate", str(_write(tmp_path, data)), "--out", str(tmp_path / "out")])
    assert rc == 2 and needle in capsys.readouterr().err
    assert not (tmp_path / "out").exists()


def test_dry_run_lists_cells_and_writes_nothing(tmp_path, capsys):
    path = _write(tmp_path, {**TINY, "seeds": [0, 1, 2]})
    rc = cli.main(["ablate", str(path), "--out", str(tmp_path / "out"), "--dry-run"])
    out = capsys.readouterr().out
    assert rc == 0 and "6 cells" in out
    assert "000_table_scale=1_seed=0" in out and "001_table_scale=2_seed=2" in out
    assert not (tmp_path / "out").exists()


def test_tiny_run_failure_recorded_and_resume(tmp_path, capsys, monkeypatch):
    _fail_scaled_cells(monkeypatch)
    out = tmp_path / "out"
    path = _write(tmp_path, TINY)
    rc = cli.main(["ablate", str(path), "--out", str(out)])
    assert rc == 1                                  # one failed cell
    ok, bad = out / "cells" / "000_table_scale=1_seed=3", out / "cells" / "001_table_scale=2_seed=3"
    m = json.loads((ok / "metrics.json").read_text())
    assert m["episodes"] == 8 and 0.0 <= m["success_rate"]["mean"] <= 1.0
    cfg = json.loads((ok / "config.json").read_text())
    assert cfg["resolved"]["env"]["max_time_s"] == 60.0 and cfg["seed"] == 3
    assert not (bad / "metrics.json").exists() and "forced failure" in (bad / "error.txt").read_text()
    assert json.loads((bad / "config.json").read_text())["resolved"]["actuation"]["straight"] \
        == {"freq_khz": 5, "duration_s": 4.0}
    s = json.loads((out / "summary.json").read_text())
    assert [len(r["done"]) for r in s["rows"]] == [1, 0] and s["rows"][1]["failed"] == [3]
    assert s["rows"][0]["success_rate"]["mean"] == m["success_rate"]["mean"]
    md = (out / "summary.md").read_text()
    assert "| table_scale |" in md and "0/1 (1 failed)" in md
    # rerun: the finished cell is skipped (metrics untouched), the failed one retried
    mtime = (ok / "metrics.json").stat().st_mtime_ns
    capsys.readouterr()
    assert cli.main(["ablate", str(path), "--out", str(out)]) == 1
    assert "1 already done, running 1" in capsys.readouterr().out
    assert (ok / "metrics.json").stat().st_mtime_ns == mtime
    # a cell done on another model (the robot refitted since) is stale: it runs again
    m_ok = json.loads((ok / "metrics.json").read_text())
    (ok / "metrics.json").write_text(json.dumps({**m_ok, "model": "dynamics-2/favbot@0000000000"}))
    assert cli.main(["ablate", str(path), "--out", str(out)]) == 1
    assert "0 already done (1 more done on another model: rerun), running 2" in capsys.readouterr().out
    m_new = json.loads((ok / "metrics.json").read_text())
    assert m_new["model"] == m_ok["model"] and m_new["success_rate"] == m_ok["success_rate"]


def test_training_run_name_hashes_the_model(monkeypatch):
    """Two cells training the same recipe on a robot of the same name but other params (a
    refit) must not share a run: the run name hashes the training env's model."""
    import importlib

    from favbot_rl.analysis.ablate.cells import training_run

    rs = importlib.import_module("favbot_rl.analysis.ablate.resolve")   # the module, not the function
    cell = next(c for c in expand(load_grid("configs/ablations/robustness.yaml"))
                if c.settings.get("controller") == "ppo")
    a = training_run(cell)
    monkeypatch.setattr(rs, "env_model", lambda env, derived=(): "dynamics-2/favbot@0000000000")
    b = training_run(cell)
    assert a != b and a.split("_")[0] == b.split("_")[0]


@pytest.mark.slow
def test_spawn_workers_two_cells(tmp_path):
    grid = parse_grid({**TINY, "axes": {"env.vision_s": [3.59, 1.0]}, "seeds": [5]})
    s = run_grid(grid, tmp_path, jobs=2, log=lambda *a: None)
    assert [len(r["done"]) for r in s["rows"]] == [1, 1]
    for c in expand(grid):
        m = json.loads((tmp_path / "cells" / c.id / "metrics.json").read_text())
        assert m["episodes"] == 8 and m["seed"] == 5


def test_cases_axis_sets_keys_together():
    g = parse_grid({"base": {"env": {"max_time_s": 100.0}},
                    "axes": {"cases": [{"actuation": "set1", "table_scale": 0.5},
                                       {"actuation": "set2", "env": {"vision_s": 1.0}}],
                             "scenario": ["static", "moving"]}, "seeds": [0]})
    cells = expand(g)
    assert len(cells) == 2 * 2
    c = cells[2]
    assert c.settings["actuation"] == "set2" and c.settings["table_scale"] == 1.0
    assert c.settings["env"] == {"max_time_s": 100.0, "vision_s": 1.0}
    assert c.id == "002_actuation=set2+vision_s=1,scenario=static_seed=0"
