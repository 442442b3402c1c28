"""SB3 runs resume only from files this package wrote (sb3/manifest.json with sha256), never
through a pickle: a crafted ``model.zip`` / ``replay_buffer.pkl`` runs nothing."""

from __future__ import annotations

import json
import pickle
import zipfile

import pytest

from favbot_rl.agents import sb3_train
from favbot_rl.io import sha256_file
from favbot_rl.agents.sb3_train import UnsafeRunError, load_sb3_config
from favbot_rl.cli import main
from favbot_rl.config import save


class _Boom:
    """Unpickling this creates the file named by ``path``: proof that code ran."""

    def __init__(self, path):
        self.path = str(path)

    def __reduce__(self):
        return (open, (self.path, "w"))


def _malicious_run(tmp_path, *, replay: bool):
    run = tmp_path / "evil"
    run.mkdir()
    marker = tmp_path / "PWNED"
    save(load_sb3_config("dqn_sb3" if replay else "ppo_sb3"), run / "config.yaml")
    payload = pickle.dumps(_Boom(marker))
    with zipfile.ZipFile(run / "model.zip", "w") as zf:   # SB3's layout: "data" is JSON with pickles
        zf.writestr("data", json.dumps({"policy_class": {":serialized:": payload.hex()}}))
        zf.writestr("pytorch_variables.pth", payload)
        zf.writestr("policy.pth", payload)
    if replay:
        (run / "replay_buffer.pkl").write_bytes(payload)
    return run, marker


@pytest.mark.parametrize("replay", [False, True])
def test_crafted_pickle_folder_runs_nothing(tmp_path, capsys, replay):
    run, marker = _malicious_run(tmp_path, replay=replay)
    assert main(["train", "--resume", str(run), "--no-progress", "--no-tensorboard"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "refusing model.zip" in err[0] and "pickle" in err[0], err
    assert not marker.exists(), "a pickle from the folder was loaded"
    with pytest.raises(UnsafeRunError, match="refusing"):
        sb3_train.verify_run(run)
    assert not marker.exists()


def test_manifest_checks(tmp_path):
    d = tmp_path / "r" / sb3_train.MODEL_DIR
    d.mkdir(parents=True)
    (d / "model_1.safetensors").write_bytes(b"x")
    (d / "optim_1.safetensors").write_bytes(b"y")
    (d / "state_1.json").write_text("{}")
    ok = {role: {"name": n, "sha256": sha256_file(d / n)} for role, n in
          [("model", "model_1.safetensors"), ("optim", "optim_1.safetensors"), ("state", "state_1.json")]}
    (d / "manifest.json").write_text(json.dumps({"algo": "ppo-sb3", "step": 1, "files": ok}))
    assert sb3_train.verify_run(tmp_path / "r")["step"] == 1
    (d / "model_1.safetensors").write_bytes(b"tampered")
    with pytest.raises(UnsafeRunError, match=r"model_1.safetensors: sha256 differs"):
        sb3_train.verify_run(tmp_path / "r")
    bad = dict(ok, model={"name": "../../etc/passwd", "sha256": "0"})
    (d / "manifest.json").write_text(json.dumps({"algo": "ppo-sb3", "step": 1, "files": bad}))
    with pytest.raises(UnsafeRunError, match="not a plain name"):
        sb3_train.verify_run(tmp_path / "r")
    (d / "manifest.json").write_text("{not json")
    with pytest.raises(UnsafeRunError, match="manifest.json: not a valid manifest"):
        sb3_train.verify_run(tmp_path / "r")


def test_tampered_run_is_refused_before_anything_is_written(tmp_path, capsys):
    """A run folder with a manifest whose model file was swapped: one line, config untouched."""
    run = tmp_path / "r"
    d = run / sb3_train.MODEL_DIR
    d.mkdir(parents=True)
    save(load_sb3_config("ppo_sb3"), run / "config.yaml")
    files = {}
    for role, name in (("model", "model_1.safetensors"), ("optim", "optim_1.safetensors"), ("state", "state_1.json")):
        (d / name).write_bytes(b"original")
        files[role] = {"name": name, "sha256": sha256_file(d / name)}
    (d / "manifest.json").write_text(json.dumps({"algo": "ppo-sb3", "step": 1, "files": files}))
    (d / "model_1.safetensors").write_bytes(b"swapped")
    before = (run / "config.yaml").read_text()
    assert main(["train", "--resume", str(run), "--no-progress", "--no-tensorboard"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "model_1.safetensors: sha256 differs" in err[0]
    assert (run / "config.yaml").read_text() == before and not (run / "env_config.yaml").exists()
