"""Every command checks ``--out`` before it starts (``favbot_rl.io.claim_out_dir``): a file, a
folder it cannot write, a run of another command are refused in one line, nothing written."""

from __future__ import annotations

import errno
import json
import tempfile

import pytest

from favbot_rl import io
from favbot_rl.cli import main
from favbot_rl.io import RUN_MARKER, OutDirError, check_out_file, claim_out_dir


def _one_error_line(capsys) -> str:
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "Traceback" not in err[0], err
    return err[0]


def _train_run(tmp_path):
    run = tmp_path / "run"
    (run / "checkpoints").mkdir(parents=True)
    (run / "metrics.json").write_text(json.dumps({"rows": [{"update": 1}]}))
    return run


def test_claim_marks_and_refuses_other_kinds(tmp_path):
    d = claim_out_dir(tmp_path / "a", "evaluate")
    assert json.loads((d / RUN_MARKER).read_text())["kind"] == "evaluate"
    claim_out_dir(d, "evaluate")                 # its own folder again: fine
    with pytest.raises(OutDirError, match=r"holds a 'evaluate' run; ablate does not write"):
        claim_out_dir(d, "ablate")
    with pytest.raises(OutDirError, match="holds a 'train' run"):   # unmarked run of older versions
        claim_out_dir(_train_run(tmp_path), "evaluate")
    (tmp_path / "junk").mkdir()
    (tmp_path / "junk" / "notes.txt").write_text("mine")
    with pytest.raises(OutDirError, match="non-empty folder that is not a train run"):
        claim_out_dir(tmp_path / "junk", "train", fresh=True)
    with pytest.raises(OutDirError, match="no such folder"):
        claim_out_dir(tmp_path / "none", "train", resume=True)


def test_file_and_unwritable(tmp_path, monkeypatch):
    f = tmp_path / "f.txt"
    f.write_text("x")
    with pytest.raises(OutDirError, match="is a file, not a folder"):
        claim_out_dir(f, "evaluate")
    with pytest.raises(OutDirError, match="f.txt is a file, not a folder"):
        claim_out_dir(f / "sub", "evaluate")
    with pytest.raises(OutDirError, match="is a folder; give a file path"):
        check_out_file(tmp_path, "--out")

    def read_only(*a, **k):
        raise OSError(errno.EROFS, "Read-only file system")
    monkeypatch.setattr(tempfile, "mkstemp", read_only)
    with pytest.raises(OutDirError, match=r"is not writable \(Read-only file system\)"):
        claim_out_dir(tmp_path / "ro", "evaluate")
    with pytest.raises(OutDirError, match="not writable"):
        check_out_file(tmp_path / "x.yaml")


def test_evaluate_refuses_a_training_run_before_work(tmp_path, capsys):
    run = _train_run(tmp_path)
    before = (run / "metrics.json").read_text()
    assert main(["evaluate", "--episodes", "1", "--out", str(run)]) == 2
    line = _one_error_line(capsys)
    assert "holds a 'train' run" in line and "evaluate does not write" in line
    assert (run / "metrics.json").read_text() == before and not (run / RUN_MARKER).exists()


@pytest.mark.parametrize("argv", [
    ["evaluate", "--episodes", "1"],
    ["train", "--timesteps", "64"],
    ["ablate", "GRID"],
    ["replay", "--commands", "CMDS"],
])
def test_commands_refuse_a_file_out(tmp_path, capsys, argv):
    f = tmp_path / "out.txt"
    f.write_text("not a folder")
    grid = tmp_path / "g.yaml"
    grid.write_text("name: t\ncontroller: table\nepisodes: 1\nseeds: [0]\ngrid: {}\n")
    cmds = tmp_path / "c.txt"
    cmds.write_text("101\n")
    argv = [{"GRID": str(grid), "CMDS": str(cmds)}.get(a, a) for a in argv]
    code = main(argv + ["--out", str(f)])
    line = _one_error_line(capsys)
    assert code == 2 and ("is a file" in line or "error:" in line), line
    assert f.read_text() == "not a folder"


def test_train_out_refuses_foreign_folder(tmp_path, capsys):
    d = tmp_path / "mine"
    d.mkdir()
    (d / "thesis.tex").write_text("x")
    assert main(["train", "--timesteps", "2048", "--config", "easy", "--out", str(d)]) == 2
    assert "not a train run" in _one_error_line(capsys)
    assert sorted(p.name for p in d.iterdir()) == ["thesis.tex"]
