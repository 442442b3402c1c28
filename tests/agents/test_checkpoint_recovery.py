"""Checkpoint errors name the file and the problem; a directory falls back to the newest
intact checkpoint and says which; the learning curve is committed with the checkpoint."""

from __future__ import annotations

import json

import jax.numpy as jnp
import pytest

from favbot_rl.agents import checkpoint
from favbot_rl.agents.checkpoint import CheckpointError

TREE = {"a": jnp.arange(4, dtype=jnp.float32), "n": jnp.int32(1)}


def _three(tmp_path):
    for u in (1, 2, 3):
        checkpoint.save(tmp_path, {**TREE, "n": jnp.int32(u)}, {"update": u, "rows": [{"update": u}]}, keep=3)
    return tmp_path / "ckpt_00000003"


def test_corrupt_json_names_the_file(tmp_path):
    last = _three(tmp_path)
    last.with_suffix(".json").write_text("{not json")
    with pytest.raises(CheckpointError, match=r"ckpt_00000003.json: corrupt JSON"):
        checkpoint.check(last.with_suffix(".npz"))


def test_missing_sha256_is_a_clear_error_not_keyerror(tmp_path):
    last = _three(tmp_path)
    info = json.loads(last.with_suffix(".json").read_text())
    del info["sha256"]
    last.with_suffix(".json").write_text(json.dumps(info))
    with pytest.raises(CheckpointError, match=r"ckpt_00000003.json: no 'sha256' field"):
        checkpoint.restore(last.with_suffix(".npz"), TREE)


@pytest.mark.parametrize("damage", ["npz_bytes", "json_garbage", "npz_missing", "latest_garbage"])
def test_falls_back_to_newest_intact_and_says_which(tmp_path, damage):
    last = _three(tmp_path)
    if damage == "npz_bytes":
        b = last.with_suffix(".npz").read_bytes()
        last.with_suffix(".npz").write_bytes(b[:-8] + b"XXXXXXXX")
    elif damage == "json_garbage":
        last.with_suffix(".json").write_text("")
    elif damage == "npz_missing":
        last.with_suffix(".npz").unlink()
    else:
        (tmp_path / "latest.json").write_text("{")
    lines = []
    tree, meta = checkpoint.restore(tmp_path, TREE, report=lines.append)
    want = 3 if damage == "latest_garbage" else 2
    assert int(tree["n"]) == want and meta["rows"] == [{"update": want}]
    if damage != "latest_garbage":
        assert len(lines) == 1 and "ckpt_00000003" in lines[0] and "resuming from ckpt_00000002.npz" in lines[0]


def test_nothing_intact_lists_every_problem(tmp_path):
    last = _three(tmp_path)
    for p in tmp_path.glob("ckpt_*.json"):
        p.write_text("[]")
    with pytest.raises(CheckpointError, match=r"no intact checkpoint in .*ckpt_00000003.json.*ckpt_00000001.json"):
        checkpoint.restore(tmp_path, TREE)
    assert last.with_suffix(".npz").exists()


def test_other_state_names_the_saving_env(tmp_path):
    checkpoint.save(tmp_path, TREE, {"update": 1, "config": {"env_id": "favbot/FAVbotDuration-v0"}})
    with pytest.raises(CheckpointError, match=r"saved by a run of 'favbot/FAVbotDuration-v0'"):
        checkpoint.restore(tmp_path, {"b": jnp.zeros(2)})
