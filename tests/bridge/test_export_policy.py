"""Policy export: ``favbot-rl export --policy`` writes one C99 header whose compiled act()
gives the JAX network's greedy actions (float32 exactly, int8 nearly) on rendered frames."""

import json
import re
import shutil
import subprocess
from types import SimpleNamespace

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from favbot_rl import cli
from favbot_rl.agents.networks import ActorCritic
from favbot_rl.bridge import export_c as E
from favbot_rl.bridge import export_policy as X
from favbot_rl.control.learned import LoadedPolicy, load_policy
from favbot_rl.envs.config import EnvConfig

CC = shutil.which("cc") or shutil.which("gcc")
needs_cc = pytest.mark.skipif(CC is None, reason="no C compiler (cc/gcc) on PATH")
FLAGS = ["-std=c99", "-Wall", "-Wextra", "-pedantic", "-Werror", "-O1"]
SHIPPED = ("ppo-freq", "ppo-freq-duration")
SEEDS = ("ppo-freq-seed1", "ppo-freq-seed2", "ppo-freq-duration-seed1", "ppo-freq-duration-seed2")

DRIVER = r"""
#include <stdio.h>
#include "favbot_policy.h"
int main(int argc, char **argv) {   /* per frame: k, j, logits (f32), then the same (q8) */
    uint8_t img[30 * 40];
    float lg[FAVBOT_POLICY_N_LOGITS];
    int32_t kj[2];
    int j;
    FILE *fi = fopen(argv[1], "rb"), *fo = fopen(argv[2], "wb");
    if (argc != 3 || !fi || !fo) return 2;
    while (fread(img, 1, sizeof img, fi) == sizeof img) {
        kj[0] = favbot_policy_act(img, &j); kj[1] = j;
        favbot_policy_logits(img, lg);
        fwrite(kj, sizeof kj[0], 2, fo); fwrite(lg, sizeof lg[0], FAVBOT_POLICY_N_LOGITS, fo);
        kj[0] = favbot_policy_act_q8(img, &j); kj[1] = j;
        favbot_policy_logits_q8(img, lg);
        fwrite(kj, sizeof kj[0], 2, fo); fwrite(lg, sizeof lg[0], FAVBOT_POLICY_N_LOGITS, fo);
    }
    if (favbot_policy_act(img, NULL) != favbot_policy_act(img, &j)) return 4;  /* NULL ok */
    fclose(fi); fclose(fo);
    return 0;
}
"""


@pytest.fixture(scope="module")
def frames():
    """(calibration, test, rendered) frames rendered by the shipped policies' env (one
    compile); the test set is 600 rendered frames, uniform noise, black and white frames."""
    env_cfg = load_policy(SHIPPED[1]).env_cfg
    calib = X.policy_frames(env_cfg, 1024, seed=0)         # = the exporter's default
    rendered = X.policy_frames(env_cfg, 1024, seed=1)
    extra = np.random.default_rng(0).integers(0, 256, (30, 30, 40), dtype=np.uint8)
    return calib, np.concatenate([rendered[:600], extra, np.zeros((1, 30, 40), np.uint8),
                                  np.full((1, 30, 40), 255, np.uint8)]), rendered


def jax_logits(pol, nvec, imgs):
    net = ActorCritic(action_nvec=tuple(nvec), channels=tuple(pol.cfg.channels),
                      hidden=pol.cfg.hidden)
    logits, _ = jax.jit(net.apply)(pol.params, jnp.asarray(imgs))
    return np.concatenate([np.asarray(lg) for lg in logits], axis=-1)


def actions(logits, mode, j_fixed):
    """Greedy (k, j) as policies.greedy_env_action."""
    if mode == "duration":
        return np.stack([logits[:, :100].argmax(1), logits[:, 100:].argmax(1)], 1)
    if mode == "duration_flat":
        return np.stack(np.divmod(logits.argmax(1), 50), 1)
    return np.stack([logits.argmax(1), np.full(len(logits), j_fixed)], 1)


def run_c(tmp_path, header, imgs, n_logits):
    (tmp_path / "favbot_policy.h").write_text(header)
    (tmp_path / "main.c").write_text(DRIVER)
    res = subprocess.run([CC, *FLAGS, "main.c", "-o", "driver", "-lm"], cwd=tmp_path,
                         capture_output=True, text=True)
    assert res.returncode == 0, res.stderr
    imgs.tofile(tmp_path / "in.bin")
    subprocess.run(["./driver", "in.bin", "out.bin"], cwd=tmp_path, check=True)
    raw = np.fromfile(tmp_path / "out.bin", np.float32).reshape(len(imgs), 2, 2 + n_logits)
    kj = raw[:, :, :2].copy().view(np.int32)
    return {"f32": (kj[:, 0], raw[:, 0, 2:]), "q8": (kj[:, 1], raw[:, 1, 2:])}


def random_flat_policy():
    """A random, smaller ActorCritic with a flat 5000-way head (no such policy is shipped)."""
    cfg = SimpleNamespace(channels=(4, 6), hidden=8)
    net = ActorCritic(action_nvec=(5000,), channels=cfg.channels, hidden=cfg.hidden)
    shapes = jax.eval_shape(net.init, jax.random.PRNGKey(0), jnp.zeros((1, 30, 40), jnp.uint8))
    rng = np.random.default_rng(3)                        # He-like scales, no near-ties
    params = jax.tree_util.tree_map(lambda a: (rng.normal(size=a.shape) * (2 / a.shape[0]) ** 0.5
                                               ).astype(np.float32), shapes)
    return LoadedPolicy("random-flat", params, cfg, EnvConfig(action_mode="duration_flat"), {})


@needs_cc
@pytest.mark.parametrize("name", [*SHIPPED, "random-flat"])
def test_policy_c_matches_jax(tmp_path, frames, name):
    calib, imgs, _ = frames
    pol = random_flat_policy() if name == "random-flat" else load_policy(name)
    ex = X.export_policy_header(pol, calib=calib)
    mode, n = pol.env_cfg.action_mode, sum(ex.action_nvec)
    ref = jax_logits(pol, ex.action_nvec, imgs)
    want = actions(ref, mode, ex.fixed_duration_index)
    out = run_c(tmp_path, ex.header, imgs, n)

    kj, logits = out["f32"]                                    # float32 C == the JAX network
    assert np.abs(logits - ref).max() < 1e-4
    np.testing.assert_array_equal(kj, want)
    assert ex.fixed_duration_index == (9 if mode == "frequency" else -1)

    kj_q, logits_q = out["q8"]                                 # int8 C == its numpy mirror
    mirror = E.forward(ex.net, imgs, q8=True)
    assert np.abs(logits_q - mirror).max() <= 1e-5 * max(1.0, np.abs(mirror).max())
    np.testing.assert_array_equal(kj_q, actions(mirror, mode, ex.fixed_duration_index))
    if name == "random-flat":
        return
    assert "favbot_policy_pi_w_q8" not in ex.header            # pi: float32 on the int8 path
    assert "favbot_policy_dense_f32(favbot_policy_buf2_q8, 64, favbot_policy_pi_w_f32, " \
           "favbot_policy_pi_b_q8" in ex.header
    # int8 C vs JAX on the 600 rendered frames. Measured: k 100 %, j 100 % (all-int8 pi
    # before: k 99.8 %, j 98.2 %)
    check_int8_agreement(name, ref[:600], logits_q[:600], mode, ex.fixed_duration_index)


def check_int8_agreement(name, ref, logits_q, mode, j_fixed, at_least=0.99):
    """int8 path vs JAX on rendered frames: greedy agreement per head >= ``at_least``, misses
    only near-ties (reference logits within 0.3; measured <= 0.23), logits close on average.
    Measured, all six shipped policies (4096 rendered / 2048 closed-loop frames): k >= 99.49 /
    99.76 %, j >= 99.44 / 99.90 % (all-int8 before: j 97.5-98.8 %)."""
    want, got = actions(ref, mode, j_fixed), actions(logits_q, mode, j_fixed)
    agree_k, agree_j = (got == want).mean(0)
    rows, heads = np.arange(len(ref)), [0] + ([100] if mode == "duration" else [])
    gaps = [(ref[rows, a + want[:, h]] - ref[rows, a + got[:, h]]).max()
            for h, a in enumerate(heads)]
    print(f"{name}: int8 agreement k {agree_k:.4f} j {agree_j:.4f}, largest miss gap "
          f"{max(gaps):.3f}")
    assert agree_k >= at_least and agree_j >= at_least, (agree_k, agree_j)
    assert max(gaps) < 0.3, gaps                               # misses are near-ties only
    assert np.abs(logits_q - ref).mean() < 0.05


@pytest.mark.parametrize("name", SEEDS)
def test_seed_variants_int8_agreement(frames, name):
    """The -seed1/-seed2 policies: the int8 path (its numpy mirror, == C as tested above) vs
    JAX on the 1024 rendered test frames. Measured on the policies trained on
    favbot@e910fdca60: k >= 99.51 %, j >= 98.14 % (ppo-freq-duration-seed1, its misses near-ties:
    largest logit gap 0.106); the bound is 0.975: a 1024-frame estimate of a ~2 % miss rate has
    a standard error of ~0.4 %, and the frames follow the env's renderer."""
    calib, _, rendered = frames
    pol = load_policy(name)
    ex = X.export_policy_header(pol, calib=calib)
    check_int8_agreement(name, jax_logits(pol, ex.action_nvec, rendered),
                         E.forward(ex.net, rendered, q8=True), pol.env_cfg.action_mode,
                         ex.fixed_duration_index, at_least=0.975)


def test_cli_exports_header_and_footprint(tmp_path, frames, capsys):
    out = tmp_path / "out"
    assert cli.main(["export", "--policy", "ppo-freq-duration", "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    header = (out / "favbot_policy.h").read_text()
    pol = load_policy("ppo-freq-duration")
    assert header == X.export_policy_header(pol, calib=frames[0]).header   # default calib
    for decl in ("static inline int favbot_policy_act(const uint8_t img[1200], "
                 "int *duration_index)",
                 "static inline int favbot_policy_act_q8(const uint8_t img[1200], "
                 "int *duration_index)",
                 "static inline void favbot_policy_logits(const uint8_t img[1200], "
                 "float logits[150])",
                 "#define FAVBOT_POLICY_FIXED_DURATION_INDEX -1", "value head"):
        assert decl in header
    arrays = re.findall(r"static const \w+ (\w+)\[", header)
    assert arrays and not any("value" in a for a in arrays)    # no critic weights
    fp = json.loads((out / "footprint.json").read_text())
    assert fp["policy"] == "ppo-freq-duration" and fp["action_nvec"] == [100, 50]
    assert fp["entry_points"] == {"f32": "favbot_policy_act", "q8": "favbot_policy_act_q8"}
    assert fp["params_sha256"] == X.params_sha256(pol.params)
    n_params = 16 * 8 + 8 + 72 * 16 + 16 + 864 * 64 + 64 + 64 * 150 + 150
    assert fp["f32"]["weights_bytes"] == 4 * n_params
    n_int8 = 16 * 8 + 72 * 16 + 864 * 64                      # conv1, conv2, torso: int8
    pi_f32 = 4 * (64 * 150 + 150)                              # pi: float, its own bias
    assert fp["q8"]["weights_bytes"] == n_int8 + 8 * (8 + 16 + 64) + pi_f32
    assert fp["both"]["flash_bytes"] < fp["f32"]["flash_bytes"] + fp["q8"]["flash_bytes"] \
        - 4 * 64 * 150                                         # pi's weights stored once
    assert fp["q8"]["flash_bytes"] < fp["f32"]["flash_bytes"] < 0.5 * fp["flash_limit_bytes"]
    assert fp["both"]["ram_bytes"] < 0.1 * fp["ram_limit_bytes"]
    assert "nRF52840" in printed and "favbot_policy_act_q8 (int8)" in printed
    if CC is not None:                                         # compiles alone, -lm only
        (out / "t.c").write_text('#include "favbot_policy.h"\nint main(void) {\n'
                                 "    uint8_t img[30 * 40] = {0};\n    int j;\n"
                                 "    return favbot_policy_act(img, &j)"
                                 " + favbot_policy_act_q8(img, &j);\n}\n")
        res = subprocess.run([CC, "-std=c99", "-Wall", "-Werror", "t.c", "-o", "t", "-lm"],
                             cwd=out, capture_output=True, text=True)
        assert res.returncode == 0, res.stderr


def test_bad_policy_lists_the_shipped_ones(tmp_path, capsys):
    from favbot_rl.control.learned import shipped_policies

    assert cli.main(["export", "--policy", "no-such-policy", "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert "--policy 'no-such-policy'" in err and "shipped policies" in err
    assert all(name in err for name in shipped_policies()) and "Traceback" not in err
    (tmp_path / "empty").mkdir()
    assert cli.main(["export", "--policy", str(tmp_path / "empty"), "--out",
                     str(tmp_path / "o")]) == 2
    assert "is not a policy directory" in capsys.readouterr().err
    (tmp_path / "x.npz").write_bytes(b"")
    assert cli.main(["export", "--policy", str(tmp_path / "x.npz"), "--out",
                     str(tmp_path / "o")]) == 2
    assert f"--policy '{tmp_path / 'x.npz'}'" in capsys.readouterr().err
    assert not (tmp_path / "o").exists()
    for mode, obs in (("modes", "pixels"), ("frequency", "bearing")):   # no C export for these
        with pytest.raises(ValueError, match="only pixel policies"):
            X._head(SimpleNamespace(action_mode=mode, observation=obs, duration_s=1.0))
