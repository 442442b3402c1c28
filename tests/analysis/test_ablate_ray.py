"""``favbot-rl ablate --address local``: a tiny grid as Ray tasks on a private Ray instance
started (and shut down) by the runner on this machine: a finished cell skipped, a cell run,
a cell failing in its worker recorded, the summary written."""

from __future__ import annotations

import json
import shutil
import tempfile

import pytest

from favbot_rl import cli
from favbot_rl.analysis.ablate import parse_grid, run_grid
from favbot_rl.config import resolve_path
from favbot_rl.physics.dynamics import model_version
from favbot_rl.physics.params import load_robot


@pytest.fixture
def ray_tmpdir(monkeypatch):
    """Ray's session files in a short private directory (its socket paths must stay short)."""
    d = tempfile.mkdtemp(prefix="ray-")
    monkeypatch.setenv("RAY_TMPDIR", d)
    yield d
    shutil.rmtree(d, ignore_errors=True)


@pytest.mark.slow
def test_ray_local_instance_runs_resumes_and_records_failure(tmp_path, ray_tmpdir):
    import ray

    robot = tmp_path / "robot.yaml"
    shutil.copy(resolve_path("favbot", "robot"), robot)
    grid = parse_grid({"name": "tiny_ray",
                       "base": {"controller": "oracle", "episodes": 8, "env": {"max_time_s": 60.0}},
                       "axes": {"cases": [{"label": "done", "env": {"vision_s": 3.59}},
                                          {"label": "fast", "env": {"vision_s": 1.0}},
                                          {"label": "gone", "env": {"robot": str(robot)}}]},
                       "seeds": [7]})
    robot.unlink()          # valid when the grid loaded; missing when its worker runs it
    out = tmp_path / "out"
    fake = {"episodes": 8, "seed": 7, "success_rate": {"mean": 0.5}, "mission_time_s": {"mean": 40.0},
            "energy_j": {"mean": 30.0}, "model": model_version(load_robot("favbot"))}   # done on today's model
    (out / "cells" / "000_done_seed=7").mkdir(parents=True)
    (out / "cells" / "000_done_seed=7" / "metrics.json").write_text(json.dumps(fake))
    logs = []
    s = run_grid(grid, out, jobs=2, address="local", log=logs.append)
    assert not ray.is_initialized()                    # the runner shut its instance down
    assert logs[0] == "3 cells, 1 already done, running 2 (Ray tasks at 'local')"
    assert json.loads((out / "cells" / "000_done_seed=7" / "metrics.json").read_text()) == fake
    m = json.loads((out / "cells" / "001_fast_seed=7" / "metrics.json").read_text())
    assert m["episodes"] == 8 and m["seed"] == 7 and 0.0 <= m["success_rate"]["mean"] <= 1.0
    cfg = json.loads((out / "cells" / "001_fast_seed=7" / "config.json").read_text())
    assert cfg["resolved"]["env"]["vision_s"] == 1.0
    err = (out / "cells" / "002_gone_seed=7" / "error.txt").read_text()
    assert "robot.yaml" in err and not (out / "cells" / "002_gone_seed=7" / "metrics.json").exists()
    assert [(len(r["done"]), r["failed"]) for r in s["rows"]] == [(1, []), (1, []), (0, [7])]
    assert s["rows"][1]["success_rate"]["mean"] == m["success_rate"]["mean"]
    assert (out / "summary.md").exists() and (out / "summary.png").exists()
    assert any("failed 002_gone_seed=7" in line for line in logs)


def test_cli_passes_the_ray_options(tmp_path, monkeypatch, capsys):
    import favbot_rl.analysis.ablate as ablate

    seen = {}

    def fake_run_grid(grid, out, **kw):
        seen.update(kw)
        return {"rows": []}
    monkeypatch.setattr(ablate, "run_grid", fake_run_grid)
    path = tmp_path / "g.yaml"
    path.write_text("axes: {env.vision_s: [1.0]}\n")
    assert cli.main(["ablate", str(path), "--out", str(tmp_path), "--address", "ray://head:10001",
                     "--cpus-per-cell", "4", "--gpus-per-cell", "0.5"]) == 0
    assert seen == {"jobs": None, "address": "ray://head:10001", "cpus_per_cell": 4.0,
                    "gpus_per_cell": 0.5}
    assert cli.main(["ablate", str(path), "--out", str(tmp_path), "--cpus-per-cell", "4"]) == 2
    assert "apply to Ray (--address) only" in capsys.readouterr().err
