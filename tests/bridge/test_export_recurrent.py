"""Recurrent policy export: the C header's GRU state evolves over a sequence of frames as the
JAX ``RecurrentActorCritic``'s does (float32 path to 1e-4, the int8 path as its numpy mirror),
``_reset`` zeroes it, and the footprint counts the GRU against the nRF52840; with and without
the previous-action input (``gru_prev_action``: the header keeps the last greedy action)."""

import shutil
import subprocess

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from favbot_rl.agents.networks import RecurrentActorCritic
from favbot_rl.bridge import export_policy as X
from favbot_rl.bridge import export_recurrent as R
from favbot_rl.control.learned import LoadedPolicy
from favbot_rl.envs.config import EnvConfig

CC = shutil.which("cc") or shutil.which("gcc")
needs_cc = pytest.mark.skipif(CC is None, reason="no C compiler (cc/gcc) on PATH")
FLAGS = ["-std=c99", "-Wall", "-Wextra", "-pedantic", "-Werror", "-O1"]
T, RESET_AT = 40, (0, 25)

DRIVER = r"""
#include <stdio.h>
#include "favbot_policy.h"
int main(int argc, char **argv) {   /* records: reset flag + frame; out per record: k, j, logits */
    unsigned char rec[1 + 30 * 40];
    float lg[FAVBOT_POLICY_N_LOGITS];
    int32_t kj[2];
    int j, q8;
    for (q8 = 0; q8 < 2; ++q8) {      /* the sequence on the float path, then on the int8 path */
        FILE *fi = fopen(argv[1], "rb"), *fo = fopen(argv[2 + q8], "wb");
        if (argc != 4 || !fi || !fo) return 2;
        while (fread(rec, 1, sizeof rec, fi) == sizeof rec) {
            if (rec[0]) favbot_policy_reset();
            if ((q8 ? favbot_policy_logits_q8(rec + 1, lg) : favbot_policy_logits(rec + 1, lg)) != 0) return 3;
            kj[0] = favbot_policy_decode(lg, &j); kj[1] = j;
            fwrite(kj, sizeof kj[0], 2, fo); fwrite(lg, sizeof lg[0], FAVBOT_POLICY_N_LOGITS, fo);
        }
        fclose(fi); fclose(fo);
    }
    if (favbot_policy_act(NULL, &j) != FAVBOT_POLICY_ERR_NULL) return 4;
    return 0;
}
"""


@pytest.fixture(scope="module", params=[False, True], ids=["gru", "gru+prev-action"])
def policy(request):
    """A random recurrent frequency+duration policy (GRU of 12), its export (calibrated on
    rendered frames) and a test sequence of rendered frames."""
    env_cfg = EnvConfig(action_mode="duration")
    net = RecurrentActorCritic(action_nvec=(100, 50), channels=(4, 6), hidden=16, gru_size=12,
                               prev_action=request.param)
    shapes = jax.eval_shape(net.init, jax.random.PRNGKey(0), jnp.zeros((1, 1, 30, 40), jnp.uint8),
                            jnp.zeros((1, 12)), jnp.zeros((1, 1), bool),
                            jnp.full((1, 1, 2), -1, jnp.int32) if request.param else None)
    rng = np.random.default_rng(5)                        # He-like scales, no near-ties
    params = jax.tree_util.tree_map(lambda a: (rng.normal(size=a.shape) * (2 / a.shape[0]) ** 0.5
                                               ).astype(np.float32), shapes)
    cfg = type("Cfg", (), {"channels": (4, 6), "hidden": 16, "recurrent": True, "gru_size": 12})()
    pol = LoadedPolicy("random-recurrent", params, cfg, env_cfg, {})
    frames = X.policy_frames(env_cfg, 256 + T, seed=0)
    ex = X.export_policy_header(pol, calib=frames[:256])
    return net, pol, ex, frames[256:]


def jax_logits(net, params, frames, resets):
    if not net.prev_action:
        logits, _, _ = net.apply(params, jnp.asarray(frames)[:, None], jnp.zeros((1, net.gru_size)),
                                 jnp.asarray(resets)[:, None])
        return np.concatenate([np.asarray(lg[:, 0]) for lg in logits], axis=-1)
    apply = jax.jit(net.apply)
    h, prev, out = jnp.zeros((1, net.gru_size)), np.full(2, -1), []   # step by step: greedy feedback
    for frame, reset in zip(frames, resets):
        prev = np.full(2, -1) if reset else prev
        logits, _, h = apply(params, jnp.asarray(frame)[None, None], h, jnp.asarray([[reset]]),
                             jnp.asarray(prev, jnp.int32)[None, None])
        out.append(np.concatenate([np.asarray(lg[0, 0]) for lg in logits]))
        prev = greedy(out[-1][None])[0]
    return np.asarray(out)


def greedy(logits):
    return np.stack([logits[:, :100].argmax(1), logits[:, 100:].argmax(1)], 1)


@needs_cc
def test_recurrent_c_matches_jax_over_a_sequence(tmp_path, policy):
    net, pol, ex, frames = policy
    resets = np.isin(np.arange(T), RESET_AT)
    ref = jax_logits(net, pol.params, frames, resets)
    # the state matters: each frame from a zero state is another answer (the checks can fail)
    assert np.abs(jax_logits(net, pol.params, frames, np.ones(T, bool)) - ref).max() > 1e-2
    assert "favbot_policy_state[12]" in ex.header and "favbot_policy_reset(void)" in ex.header
    assert ("favbot_policy_prev[2]" in ex.header) == net.prev_action

    (tmp_path / "favbot_policy.h").write_text(ex.header)
    (tmp_path / "main.c").write_text(DRIVER)
    res = subprocess.run([CC, *FLAGS, "main.c", "-o", "driver", "-lm"], cwd=tmp_path,
                         capture_output=True, text=True)
    assert res.returncode == 0, res.stderr
    np.concatenate([resets[:, None].astype(np.uint8), frames.reshape(T, -1)], 1).tofile(tmp_path / "in.bin")
    subprocess.run(["./driver", "in.bin", "f32.bin", "q8.bin"], cwd=tmp_path, check=True)
    out = {}
    for path in ("f32", "q8"):
        raw = np.fromfile(tmp_path / f"{path}.bin", np.float32).reshape(T, 152)
        out[path] = raw[:, :2].copy().view(np.int32), raw[:, 2:]

    kj, logits = out["f32"]                                    # float32 C == the JAX network
    assert np.abs(logits - ref).max() < 1e-4
    np.testing.assert_array_equal(kj, greedy(ref))
    np.testing.assert_allclose(R.recurrent_logits(ex, frames, resets), ref, atol=1e-4)
    kj_q, logits_q = out["q8"]                                 # int8 torso C == its numpy mirror
    mirror = R.recurrent_logits(ex, frames, resets, q8=True)
    assert np.abs(logits_q - mirror).max() <= 1e-4 * max(1.0, np.abs(mirror).max())
    np.testing.assert_array_equal(kj_q, greedy(mirror))
    assert (greedy(mirror) == greedy(ref)).mean() > 0.8        # int8 near the float network


def test_recurrent_footprint_counts_the_gru(policy):
    _, _, ex, _ = policy
    fp = X.footprint(ex.header, 150)
    gru_weights = 4 * (36 * 12 + 36 + 150 * 12 + 150)          # gru_h and the heads, float32
    if "gru_a.weight" in ex.gru:
        gru_weights += 4 * 36 * 150                             # the previous-action columns
    assert fp["gru_size"] == 12
    for path in ("f32", "q8"):
        assert fp[path]["weights_bytes"] >= gru_weights
        assert fp[path]["ram_bytes"] >= 4 * 12
        assert fp[path]["flash_fraction"] < 1 and fp[path]["ram_fraction"] < 1
    with pytest.raises(ValueError, match="not recurrent"):
        R.recurrent_logits(ex._replace(gru=None), np.zeros((1, 30, 40), np.uint8), [True])
