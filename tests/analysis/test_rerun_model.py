"""experiments/rerun_model.py: every model-dependent result, its command, and whether it names
today's model; ``--run`` reruns what does not, in dependency order, and counts a step whose
files still name another model as failed."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def rm(load_script):
    return load_script("experiments/rerun_model.py")


def test_every_step_runs_a_real_command_and_needs_real_steps(rm):
    steps = rm.steps()
    names = [s.name for s in steps]
    assert len(names) == len(set(names))
    for s in steps:
        assert s.commands and s.probes and s.minutes > 0, s.name
        for argv in s.commands:
            if argv[1].startswith("experiments/"):
                assert (ROOT / argv[1]).exists(), argv
            for a in argv:
                if a.startswith("configs/ablations/"):
                    assert (ROOT / a).exists(), a
        for need in s.needs:
            assert any(n == need or (need.endswith(":") and n.startswith(need)) for n in names), need
            assert names.index(s.name) > max(i for i, n in enumerate(names)
                                             if n == need or (need.endswith(":") and n.startswith(need)))
    # every shipped policy kind x seed is a step (the benchmark needs them all)
    shipped = {p.name for p in (ROOT / "favbot_rl" / "data" / "policies").iterdir() if p.is_dir()}
    assert {n.split(":", 1)[1] for n in names if n.startswith("policy:")} == shipped


def test_probes_tell_current_stale_and_missing(rm, tmp_path, monkeypatch):
    monkeypatch.setattr(rm, "ROOT", tmp_path)
    today = rm.nominal_model()
    probe = rm.Json("r.json", ("meta", "model"))
    assert probe.state() == "missing"
    (tmp_path / "r.json").write_text(json.dumps({"meta": {"model": today}}))
    assert probe.state() == "current"
    (tmp_path / "r.json").write_text(json.dumps({"meta": {"model": "dynamics-2/favbot@0000000000"}}))
    assert probe.state() == "stale"
    (tmp_path / "r.json").write_text(json.dumps({"meta": {}}))     # a result naming no model
    assert probe.state() == "stale"
    table = rm.Text("t.yaml")
    (tmp_path / "t.yaml").write_text(f"# A table.\n# Model: {today}.\n# Generated, do not edit: x\n")
    assert table.state() == "current"
    (tmp_path / "t.yaml").write_text("# A table.\n# Generated, do not edit: x\n")
    assert table.state() == "stale"


def _writer(path: Path, model: str) -> list[str]:
    return [sys.executable, "-c", f"import json; open({str(path)!r}, 'w').write(json.dumps({{'model': {model!r}}}))"]


def test_run_follows_needs_and_counts_a_wrong_model_as_failed(rm, tmp_path, monkeypatch, capsys):
    monkeypatch.setattr(rm, "ROOT", tmp_path)
    today = rm.nominal_model()
    a = rm.Step("a", (_writer(tmp_path / "a.json", today),), (rm.Json("a.json", ("model",)),), minutes=1)
    b = rm.Step("b", (_writer(tmp_path / "b.json", today), _writer(tmp_path / "b2.json", today)),
                (rm.Json("b.json", ("model",)), rm.Json("b2.json", ("model",))), needs=("a",), minutes=1)
    # c's command succeeds but writes another model: failed, and d (which needs it) never starts
    c = rm.Step("c", (_writer(tmp_path / "c.json", "dynamics-2/favbot@0000000000"),),
                (rm.Json("c.json", ("model",)),), minutes=1)
    d = rm.Step("d", (_writer(tmp_path / "d.json", today),), (rm.Json("d.json", ("model",)),),
                needs=("c",), minutes=1)
    state = rm.run([a, b, c, d], [a, b, c, d], jobs=2, log_dir=tmp_path / "logs")
    assert state == {"a": "current", "b": "current", "c": "failed", "d": "failed"}
    assert not (tmp_path / "d.json").exists()
    out = capsys.readouterr().out
    assert out.index("start a") < out.index("start b (1/2)") < out.index("start b (2/2)")
    assert "d: not run (a step it needs failed)" in out
    assert (tmp_path / "logs" / "b.log").read_text().count("$ ") == 2
    # a second run starts nothing that is current
    assert rm.run([a, b], [a, b], jobs=1, log_dir=tmp_path / "logs") == {"a": "current", "b": "current"}
    assert "start" not in capsys.readouterr().out


def test_cli_status_and_a_bad_step_name(rm, capsys):
    assert rm.main([]) == 0
    out = capsys.readouterr().out
    assert out.startswith(f"today's model: {rm.nominal_model()}") and "policy:ppo-freq " in out
    with pytest.raises(SystemExit):
        rm.main(["--only", "policy:ppo-mars"])
    err = capsys.readouterr().err
    assert "no step 'policy:ppo-mars'" in err and "policy:ppo-freq-duration" in err


def test_a_training_run_cut_short_resumes(rm, tmp_path, monkeypatch):
    monkeypatch.setattr(rm, "ROOT", tmp_path)
    run = tmp_path / "runs" / "adaptive" / rm.model_hash() / "ppo-adaptive-seed1"
    (run / "checkpoints").mkdir(parents=True)
    (run / "checkpoints" / "latest.json").write_text("{}")
    by = {s.name: s for s in rm.steps()}
    assert by["run:ppo-adaptive-seed1"].commands[0][-2:] == ["--resume", str(run.relative_to(tmp_path))]
    assert "--config" in by["run:ppo-adaptive-seed0"].commands[0]
