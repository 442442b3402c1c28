"""``favbot-rl export``: the CNN as one C99 header + footprint; a bad ``--policy`` is refused
clearly (the policy export itself: tests/bridge/test_export_policy.py)."""

import json
import re
import shutil
import subprocess
import sys

import numpy as np
import pytest
import torch
from safetensors.numpy import save_file as save_numpy
from safetensors.torch import save_file

from favbot_rl import cli
from favbot_rl.bridge import export_c
from favbot_rl.cli import export as export_cmd

CC = shutil.which("cc") or shutil.which("gcc")

from favbot_rl.vision.cnn import LeNet

MAIN_C = r"""
#include <stdio.h>
#include "favbot_cnn.h"
int main(int argc, char **argv) {
    uint8_t img[30 * 40];
    float probs[4], probs_q8[4];
    FILE *f = fopen(argv[1], "rb");
    (void)argc;
    while (fread(img, 1, sizeof img, f) == sizeof img) {
        int c = favbot_cnn_predict(img, probs), q = favbot_cnn_predict_q8(img, probs_q8);
        printf("%d %d %.9g %.9g %.9g %.9g\n", c, q, probs[0], probs[1], probs[2], probs[3]);
    }
    fclose(f);
    return 0;
}
"""


@pytest.fixture(scope="module")
def weights(tmp_path_factory):
    torch.manual_seed(7)
    model = LeNet().eval()
    path = tmp_path_factory.mktemp("cnn") / "lenet.safetensors"
    save_file({k: v.detach().contiguous() for k, v in model.state_dict().items()}, str(path))
    return model, path


def export(tmp_path, *args):
    return cli.main(["export", *args, "--out", str(tmp_path / "out")])


def test_export_cnn_header_compiles_alone_and_matches_torch(tmp_path, capsys, weights):
    model, path = weights
    assert export(tmp_path, "--cnn", str(path)) == 0
    out = capsys.readouterr().out
    header = (tmp_path / "out" / "favbot_cnn.h").read_text()
    assert "static inline int favbot_cnn_predict(const uint8_t in[1200], float probs[4])" in header
    assert "favbot_cnn_predict_q8(" in header
    fp = json.loads((tmp_path / "out" / "footprint.json").read_text())
    expected = export_c.footprint(header)
    assert {k: fp[k] for k in expected} == expected
    assert fp["flash_limit_bytes"] == 1024 * 1024 and fp["ram_limit_bytes"] == 256 * 1024
    assert 0 < fp["both"]["flash_fraction"] < 0.05 and 0 < fp["both"]["ram_fraction"] < 0.5
    assert fp["weights"] == str(path) and len(fp["weights_sha256"]) == 64
    assert "nRF52840" in out
    kib = f"{fp['q8']['flash_bytes'] / 1024:.1f} KiB"
    assert re.search(r"favbot_cnn_predict_q8 \(int8\)\s+flash\s+" + re.escape(kib), out), out

    if CC is None:
        pytest.skip("no C compiler (cc/gcc) on PATH")
    (tmp_path / "out" / "main.c").write_text(MAIN_C)
    exe = tmp_path / "out" / "predict"
    subprocess.run([CC, "-std=c99", "-Wall", "-Wextra", "-pedantic", "-Werror", "-O1",
                    "-I", str(tmp_path / "out"), str(tmp_path / "out" / "main.c"), "-o", str(exe),
                    "-lm"], check=True, capture_output=True)
    frames = np.random.default_rng(0).integers(0, 256, (16, 30, 40), dtype=np.uint8)
    frames[:8] //= 4                                   # some darker frames too
    (tmp_path / "frames.bin").write_bytes(frames.tobytes())
    res = subprocess.run([str(exe), str(tmp_path / "frames.bin")], check=True,
                         capture_output=True, text=True)
    rows = np.array([line.split() for line in res.stdout.splitlines()], float)
    with torch.no_grad():
        ref = torch.softmax(model(torch.from_numpy(frames / 255.0).float().unsqueeze(1)), 1).numpy()
    assert rows.shape == (16, 6)
    np.testing.assert_allclose(rows[:, 2:], ref, atol=1e-4)          # the exported weights
    np.testing.assert_array_equal(rows[:, 0], ref.argmax(1))
    assert set(rows[:, 1]) <= {0, 1, 2, 3}


def test_default_cnn_is_the_shipped_weights(tmp_path, capsys, weights, monkeypatch):
    missing = tmp_path / "data" / "cnn" / "lenet.safetensors"
    monkeypatch.setattr(export_cmd, "SHIPPED_CNN", missing)
    assert export(tmp_path, "--cnn") == 2
    err = capsys.readouterr().err
    assert f"the shipped CNN weights {missing} are not there yet" in err and "--cnn PATH" in err
    assert len(err.strip().splitlines()) == 1
    monkeypatch.setattr(export_cmd, "SHIPPED_CNN", weights[1])
    assert export(tmp_path, "--cnn") == 0
    assert json.loads((tmp_path / "out" / "footprint.json").read_text())["weights"] == str(weights[1])


def test_bad_cnn_weights(tmp_path, capsys):
    assert export(tmp_path, "--cnn", str(tmp_path / "none.safetensors")) == 2
    assert "none.safetensors': no such file" in capsys.readouterr().err
    (tmp_path / "junk.safetensors").write_bytes(b"not a safetensors file at all")
    assert export(tmp_path, "--cnn", str(tmp_path / "junk.safetensors")) == 2
    assert "junk.safetensors' is not a readable safetensors file" in capsys.readouterr().err
    save_numpy({"foo.weight": np.zeros((2, 2), np.float32)}, str(tmp_path / "other.safetensors"))
    assert export(tmp_path, "--cnn", str(tmp_path / "other.safetensors")) == 2
    assert "state dict lacks ('conv1.weight', 'conv1.bias')" in capsys.readouterr().err
    assert not (tmp_path / "out" / "favbot_cnn.h").exists()


def test_bad_policy_is_refused_naming_the_value(tmp_path, capsys):
    assert export(tmp_path, "--policy", "chase-v0") == 2
    err = capsys.readouterr().err
    from favbot_rl.control.learned import shipped_policies
    names = shipped_policies()
    assert "--policy 'chase-v0': no shipped policy of that name" in err
    assert all(n in err for n in names) if names else "none yet" in err
    (tmp_path / "runs").mkdir()
    assert export(tmp_path, "--policy", str(tmp_path / "runs")) == 2
    assert f"--policy '{tmp_path / 'runs'}' is not a policy directory" in capsys.readouterr().err
    assert not (tmp_path / "out").exists()


def test_export_needs_exactly_one_of_cnn_or_policy(tmp_path, capsys):
    for args in ([], ["--cnn", "a", "--policy", "b"]):
        with pytest.raises(SystemExit) as exc:
            export(tmp_path, *args)
        assert exc.value.code == 2
    assert "one of the arguments --cnn --policy is required" in capsys.readouterr().err


@pytest.mark.slow
def test_bridge_commands_as_a_subprocess(tmp_path):
    """The real entry point: the three commands are registered; a bad value is one line, rc 2."""
    res = subprocess.run([sys.executable, "-m", "favbot_rl.cli", "--help"], capture_output=True,
                         text=True, check=True)
    for name in ("replay", "calibrate", "export"):
        assert re.search(rf"^\s+{name}\b", res.stdout, re.M), res.stdout
    res = subprocess.run([sys.executable, "-m", "favbot_rl.cli", "export", "--policy", "nope",
                          "--out", str(tmp_path)], capture_output=True, text=True)
    assert res.returncode == 2 and res.stdout == ""
    assert res.stderr.startswith("favbot-rl export: error: --policy 'nope'")
    assert len(res.stderr.strip().splitlines()) == 1
