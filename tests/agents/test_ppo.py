"""The JAX PPO: pure losses and GAE against hand-computed numbers, the network, configs,
checkpoints, determinism, exact resume, learning on the easy setting, and the CLI."""

from __future__ import annotations

import json
import math
import re

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from favbot_rl.actuation import N_FREQ, encode_setting
from favbot_rl.agents import checkpoint, losses, ppo
from favbot_rl.agents.config import PPOConfig, load_ppo_config, resolve_env_config
from favbot_rl.agents.networks import ActorCritic, patches, space_to_depth
from favbot_rl.analysis.evaluate import evaluate
from favbot_rl.config import ConfigError
from favbot_rl.control.learned import greedy_env_action
from favbot_rl.control.table import Controller, oracle_classify
from favbot_rl.envs.core import FavbotEnv
from favbot_rl.physics.dynamics import model_version


def close(a, b, tol=1e-5):
    np.testing.assert_allclose(np.asarray(a), np.asarray(b), rtol=tol, atol=tol)


# ----------------------------------------------------------------------------- categorical
def test_categorical_log_prob_and_entropy_hand_values():
    logits = jnp.log(jnp.array([[0.5, 0.25, 0.25], [0.1, 0.2, 0.7]]))
    close(losses.categorical_log_prob(logits, jnp.array([1, 2])), [math.log(0.25), math.log(0.7)])
    h0 = -(0.5 * math.log(0.5) + 2 * 0.25 * math.log(0.25))
    h1 = -(0.1 * math.log(0.1) + 0.2 * math.log(0.2) + 0.7 * math.log(0.7))
    close(losses.categorical_entropy(logits), [h0, h1])
    # shift invariance of logits
    close(losses.categorical_log_prob(logits + 3.0, jnp.array([1, 2])), [math.log(0.25), math.log(0.7)])


def test_inverse_cdf_sampling_hand_values_and_frequencies():
    logits = jnp.log(jnp.array([0.2, 0.0 + 1e-30, 0.5, 0.3]))  # cdf 0.2, 0.2, 0.7, 1.0
    u = jnp.array([0.0, 0.19, 0.2, 0.21, 0.69, 0.7, 0.999999])
    got = losses.categorical_sample_icdf(jnp.broadcast_to(logits, (7, 4)), u)
    np.testing.assert_array_equal(got, [0, 0, 2, 2, 2, 3, 3])  # never the zero-probability class
    p = jnp.array([0.1, 0.6, 0.3])
    a = losses.categorical_sample_icdf(jnp.broadcast_to(jnp.log(p), (200_000, 3)),
                                       jax.random.uniform(jax.random.PRNGKey(0), (200_000,)))
    freq = np.bincount(np.asarray(a), minlength=3) / a.size
    close(freq, p, tol=0.005)


def test_factorised_distribution_sums_components():
    lf = jnp.log(jnp.array([[0.5, 0.5]]))
    ld = jnp.log(jnp.array([[0.1, 0.9, 0.0 + 1e-30]]))
    action = jnp.array([[1, 1]])
    close(losses.multi_log_prob((lf, ld), action), [math.log(0.5) + math.log(0.9)])
    close(losses.multi_entropy((lf, ld)), [math.log(2) - (0.1 * math.log(0.1) + 0.9 * math.log(0.9))], tol=1e-4)
    a = losses.multi_sample(jax.random.PRNGKey(1), (jnp.zeros((5, 100)), jnp.zeros((5, 50))))
    assert a.shape == (5, 2) and a.dtype == jnp.int32
    assert bool(jnp.all((a[:, 0] < 100) & (a[:, 1] < 50))) and bool(jnp.all(a >= 0))
    np.testing.assert_array_equal(losses.multi_mode((lf + jnp.array([0.0, 1.0]), ld)), [[1, 1]])


# ----------------------------------------------------------------------------- GAE
def test_gae_hand_computed_with_termination_and_truncation():
    g, lam = 0.9, 0.5
    r = jnp.array([1.0, 2.0, 3.0, 4.0])
    v = jnp.array([0.5, 1.0, 1.5, 2.0])
    last = jnp.float32(10.0)
    # step 1 terminates, step 2 is truncated (its successor frame is the next episode's)
    done = jnp.array([0.0, 1.0, 1.0, 0.0])
    trunc = jnp.array([0.0, 0.0, 1.0, 0.0])
    term = done * (1 - trunc)
    nv = losses.next_values(v, last, trunc)
    close(nv, [1.0, 1.5, 1.5, 10.0])  # truncated step bootstraps from its own V(s_t)
    adv, tgt = losses.gae(r, v, nv, term, done, g, lam)
    d3 = 4.0 + g * 10.0 - 2.0          # 11.0
    d2 = 3.0 + g * 1.5 - 1.5           # truncated: bootstrap, but no flow from step 3
    d1 = 2.0 + 0.0 - 1.0               # terminated: no bootstrap
    d0 = 1.0 + g * 1.0 - 0.5
    a3, a2, a1 = d3, d2, d1
    a0 = d0 + g * lam * a1
    close(adv, [a0, a1, a2, a3])
    close(tgt, np.array([a0, a1, a2, a3]) + np.asarray(v))


def test_gae_batched_matches_per_env():
    key = jax.random.PRNGKey(3)
    r, v = jax.random.normal(key, (2, 6, 3))
    done = (jax.random.uniform(jax.random.PRNGKey(4), (6, 3)) < 0.3).astype(jnp.float32)
    nv = losses.next_values(v, jnp.ones(3), jnp.zeros((6, 3)))
    adv, _ = losses.gae(r, v, nv, done, done, 0.99, 0.95)
    for e in range(3):
        a_e, _ = losses.gae(r[:, e], v[:, e], nv[:, e], done[:, e], done[:, e], 0.99, 0.95)
        close(adv[:, e], a_e)


# ----------------------------------------------------------------------------- PPO losses
def test_policy_loss_clipping_hand_values():
    old = jnp.log(jnp.array([0.5, 0.5, 0.5, 0.5]))
    new = jnp.log(jnp.array([0.75, 0.75, 0.25, 0.25]))  # ratios 1.5, 1.5, 0.5, 0.5
    adv = jnp.array([1.0, -1.0, 1.0, -1.0])
    # min(1.5, 1.2) = 1.2 ; min(-1.5, -1.2) = -1.5 ; min(0.5, 0.8) = 0.5 ; min(-0.5, -0.8) = -0.8
    close(losses.policy_loss(new, old, adv, 0.2), -(1.2 - 1.5 + 0.5 - 0.8) / 4)
    close(losses.policy_loss(old, old, adv, 0.2), 0.0)


def test_value_loss_hand_values():
    v, old, tgt = jnp.array([2.0, 0.0]), jnp.array([1.0, 1.0]), jnp.array([3.0, 1.0])
    close(losses.value_loss(v, old, tgt, None), 0.5 * (1.0 + 1.0) / 2)
    # clipped values 1.2 and 0.8: errors max(1, 3.24) and max(1, 0.04)
    close(losses.value_loss(v, old, tgt, 0.2), 0.5 * (3.24 + 1.0) / 2)


def test_ppo_loss_composes_parts():
    logits = (jnp.log(jnp.array([[0.5, 0.5], [0.9, 0.1]])),)
    action = jnp.array([[0], [1]])
    old_lp = jnp.log(jnp.array([0.5, 0.2]))
    total, stats = losses.ppo_loss(logits, jnp.array([1.0, 2.0]), action, old_lp, jnp.array([1.0, 2.0]),
                                   jnp.array([1.0, -1.0]), jnp.array([0.0, 2.0]), clip=0.2,
                                   clip_value=False, vf_coef=0.5, ent_coef=0.01,
                                   normalize_advantages=False)
    pg = -(min(1.0, 1.0) + min(-0.5, -0.8)) / 2
    vf = 0.5 * (1.0 + 0.0) / 2
    ent = (math.log(2) - (0.9 * math.log(0.9) + 0.1 * math.log(0.1))) / 2
    close(stats["loss/policy"], pg)
    close(stats["loss/value"], vf)
    close(stats["loss/entropy"], ent)
    close(total, pg + 0.5 * vf - 0.01 * ent)


# ----------------------------------------------------------------------------- network
def test_patch_convolution_equals_lax_conv():
    x = jax.random.uniform(jax.random.PRNGKey(0), (3, 30, 40))
    w = jax.random.normal(jax.random.PRNGKey(1), (4, 4, 1, 5))
    ref = jax.lax.conv_general_dilated(x[..., None], w, (2, 2), "VALID",
                                       dimension_numbers=("NHWC", "HWIO", "NHWC"))
    # space-to-depth then 2x2 patches: channel order (di, dj) of the patch, then (bi, bj) in the block
    w_s2d = w[..., 0, :].reshape(2, 2, 2, 2, 5).transpose(0, 2, 1, 3, 4).reshape(16, 5)
    got = patches(space_to_depth(x), 2, 1) @ w_s2d
    close(got, ref, tol=1e-4)
    w2 = jax.random.normal(jax.random.PRNGKey(2), (3, 3, 5, 7))
    ref2 = jax.lax.conv_general_dilated(ref, w2, (2, 2), "VALID", dimension_numbers=("NHWC", "HWIO", "NHWC"))
    close(patches(ref, 3, 2) @ w2.reshape(45, 7), ref2, tol=1e-4)


@pytest.mark.parametrize("nvec", [(100,), (100, 50)])
def test_network_heads(nvec):
    net = ActorCritic(action_nvec=nvec)
    obs = jnp.zeros((7, 30, 40), jnp.uint8)
    params = jax.jit(net.init)(jax.random.PRNGKey(0), obs)
    logits, value = jax.jit(net.apply)(params, obs)
    assert [lg.shape for lg in logits] == [(7, n) for n in nvec] and value.shape == (7,)
    # near-uniform initial policy
    assert float(losses.multi_entropy(logits)[0]) > 0.99 * sum(math.log(n) for n in nvec)


# ----------------------------------------------------------------------------- config
def test_configs_load_and_bad_values_are_named():
    assert load_ppo_config("ppo_jax") == PPOConfig(total_timesteps=2_000_000)
    assert load_ppo_config("ppo_jax_duration").env_id == "favbot/FAVbotDuration-v0"
    easy = resolve_env_config(load_ppo_config("easy"))
    assert easy.scenario.distance_cm == (8.0, 16.0) and easy.max_time_s == 60.0
    with pytest.raises(ConfigError, match="favbot/Nope.*favbot/FAVbot-v0"):
        PPOConfig(env_id="favbot/Nope")
    with pytest.raises(ConfigError, match="minibatches=3 must divide"):
        PPOConfig(num_envs=16, num_steps=8, minibatches=3)
    with pytest.raises(ConfigError, match="lr must be > 0"):
        PPOConfig(lr=-1.0)
    with pytest.raises(ConfigError, match="gamma must be in"):
        load_ppo_config("easy", gamma=1.5)
    with pytest.raises(ConfigError, match="unknown key 'learning_rate'.*valid keys"):
        from favbot_rl.config import from_dict
        from_dict(PPOConfig, {"learning_rate": 1e-3})
    with pytest.raises(ConfigError, match="no config 'nope' in group 'train'"):
        load_ppo_config("nope")


# ----------------------------------------------------------------------------- checkpoints
def test_checkpoint_round_trip_and_refusals(tmp_path):
    tree = {"a": jnp.arange(6, dtype=jnp.float32).reshape(2, 3), "b": (jnp.int32(7), jnp.uint8(3)),
            "raw_key": jax.random.PRNGKey(5), "typed_key": jax.random.key(9)}
    checkpoint.save(tmp_path, tree, {"update": 3, "note": "x"}, keep=2)
    back, meta = checkpoint.restore(tmp_path, tree)
    assert meta == {"update": 3, "note": "x"}
    for x, y in zip(jax.tree_util.tree_leaves(tree), jax.tree_util.tree_leaves(back)):
        if jax.dtypes.issubdtype(x.dtype, jax.dtypes.prng_key):
            x, y = jax.random.key_data(x), jax.random.key_data(y)
        assert x.dtype == y.dtype
        np.testing.assert_array_equal(x, y)
    # rotation keeps the newest two; latest.json names the newest
    for u in (4, 5):
        checkpoint.save(tmp_path, tree, {"update": u})
    assert sorted(p.name for p in tmp_path.glob("ckpt_*.npz")) == ["ckpt_00000004.npz", "ckpt_00000005.npz"]
    assert checkpoint.latest(tmp_path).name == "ckpt_00000005.npz"
    with pytest.raises(checkpoint.CheckpointError, match=r"\['a'\].*expects \(3, 2\)"):
        checkpoint.restore(tmp_path, {**tree, "a": jnp.zeros((3, 2))})
    with pytest.raises(checkpoint.CheckpointError, match="does not match"):
        checkpoint.restore(tmp_path, {**tree, "c": jnp.zeros(1)})
    npz = checkpoint.latest(tmp_path)
    npz.write_bytes(npz.read_bytes()[:-10] + b"0123456789")
    with pytest.raises(checkpoint.CheckpointError, match="ckpt_00000005.npz: corrupt"):
        checkpoint.restore(npz, tree)
    _, meta = checkpoint.restore(tmp_path, tree)   # the directory falls back to the intact one
    assert meta["update"] == 4
    with pytest.raises(checkpoint.CheckpointError, match="no checkpoint"):
        checkpoint.restore(tmp_path / "empty", tree)
    assert not list(tmp_path.glob(".*.tmp"))  # atomic writes leave no temp files


# ----------------------------------------------------------------------------- training
#: small and fast, on the easy setting: 1,024 env steps per update, 4 updates per chunk
EASY = dict(num_envs=64, num_steps=16, minibatches=4, updates_per_chunk=4, total_timesteps=16 * 1024)


@pytest.fixture(scope="module")
def easy():
    cfg = load_ppo_config("easy", **EASY)
    env_cfg = resolve_env_config(cfg)
    return cfg, env_cfg, ppo.make_trainer(cfg, env_cfg)


def _tree_equal(a, b) -> bool:
    la, lb = jax.tree_util.tree_leaves(a), jax.tree_util.tree_leaves(b)
    return len(la) == len(lb) and all(np.array_equal(np.asarray(x), np.asarray(y)) for x, y in zip(la, lb))


@pytest.mark.slow
def test_same_seed_same_run_and_exact_resume(easy, tmp_path, monkeypatch):
    cfg, env_cfg, trainer = easy
    kw = dict(progress=False, trainer=trainer)
    straight, rows = ppo.train_loop(cfg, env_cfg, tmp_path / "a", max_chunks=2, **kw)
    again, _ = ppo.train_loop(cfg, env_cfg, tmp_path / "b", max_chunks=2, **kw)
    assert int(straight.update) == 8 and [r["update"] for r in rows] == list(range(1, 9))
    assert _tree_equal(straight, again)  # same seed -> identical params, optimiser, env, key
    # killed after one chunk, resumed from its checkpoint for one more
    ppo.train_loop(cfg, env_cfg, tmp_path / "c", max_chunks=1, **kw)
    resumed, rows_c = ppo.train_loop(cfg, env_cfg, tmp_path / "c", resume=True, max_chunks=1, **kw)
    assert int(resumed.update) == 8
    assert _tree_equal(straight.params, resumed.params)
    assert _tree_equal(straight.opt_state, resumed.opt_state)
    assert _tree_equal(straight, resumed)
    assert [r["update"] for r in rows_c] == list(range(1, 9))
    assert json.loads((tmp_path / "c" / "metrics.json").read_text())["rows"][-1]["update"] == 8
    assert rows_c[-1]["loss/total"] == rows[-1]["loss/total"]
    # the run names the model it trained on; resuming it on another model is refused
    today = model_version(*FavbotEnv(env_cfg).robot_cfgs)
    assert json.loads((tmp_path / "c" / "metrics.json").read_text())["model"] == today
    monkeypatch.setattr(ppo, "model_version", lambda *robots: "dynamics-2/favbot@0000000000")
    with pytest.raises(checkpoint.CheckpointError, match=f"trained on the model {re.escape(today)}, today's "
                                                         "is dynamics-2/favbot@0000000000"):
        ppo.train_loop(cfg, env_cfg, tmp_path / "c", resume=True, max_chunks=1, **kw)
    # a different seed is a different run (the equality above can fail)
    other = trainer.init(jax.random.PRNGKey(cfg.seed + 1))
    assert not _tree_equal(other.params, trainer.init(jax.random.PRNGKey(cfg.seed)).params)
    other, _ = trainer.run_chunk(other, jnp.int32(8))
    assert not _tree_equal(other.params, straight.params)


@pytest.mark.slow
def test_short_training_on_easy_beats_random(easy, tmp_path):
    cfg, env_cfg, trainer = easy
    runner, rows = ppo.train_loop(cfg, env_cfg, tmp_path, progress=False, trainer=trainer)
    assert int(runner.update) == cfg.num_updates == 16 and len(rows) == 16
    assert all(np.isfinite(r["loss/total"]) for r in rows)
    # the package's one evaluation loop, 128 held-out episodes, the same for both policies
    act = greedy_env_action(trainer.network, env_cfg)
    j_fixed = int(encode_setting(1, env_cfg.duration_s)[1])

    def greedy(env, state, params, key):
        return act(params, state.obs)

    def uniform(env, state, params, key):   # the random baseline: uniform frequencies
        k = jax.random.randint(key, state.obs.shape[:1], 0, N_FREQ)
        return jnp.stack([k, jnp.full_like(k, j_fixed)], axis=-1)

    def run(name, fn):
        ctrl = Controller(name, oracle_classify, runner.params, act=fn)
        return evaluate(ctrl, "set1", 128, seed=12345, scenario=env_cfg.scenario, env_cfg=env_cfg)
    trained, rand = run("greedy", greedy), run("uniform", uniform)
    # the paper's table on the same episodes: about 10 % of these episodes fail for every
    # fixed controller on the refitted robot (Set 1 0.898, the tuned table 0.938)
    set1 = evaluate("table", "set1", 128, seed=12345, scenario=env_cfg.scenario, env_cfg=env_cfg)
    succ = lambda m: m["success_rate"]["mean"]
    print("trained", succ(trained), trained["mission_time_s"]["mean"], "random", succ(rand), "set1", succ(set1))
    assert succ(trained) > succ(rand) + 0.3
    assert succ(trained) >= succ(set1) - 0.05
    assert trained["mission_time_s"]["mean"] < 0.5 * cfg.max_time_s


@pytest.mark.slow
def test_cli_trains_duration_env_and_resolves_resume(tmp_path, capsys):
    import argparse

    from favbot_rl.cli import build_parser, main
    from favbot_rl.cli.train import resolve
    cfg_path = tmp_path / "tiny.yaml"
    cfg_path.write_text("num_envs: 8\nnum_steps: 4\nminibatches: 2\nepochs: 1\nupdates_per_chunk: 2\n"
                        "max_time_s: 30.0\n")
    out = tmp_path / "run"
    base = ["train", "--algo", "ppo-jax", "--env", "favbot/FAVbotDuration-v0", "--no-progress"]
    assert main(base + ["--timesteps", "96", "--seed", "3", "--out", str(out), "--config", str(cfg_path)]) == 0
    saved = load_ppo_config(out / "config.yaml")
    assert saved.env_id == "favbot/FAVbotDuration-v0" and saved.seed == 3 and saved.num_updates == 3
    assert resolve_env_config(saved).action_mode == "duration"
    assert (out / "env_config.yaml").exists() and list((out / "tb").glob("events.out.tfevents.*"))
    rows = json.loads((out / "metrics.json").read_text())["rows"]
    assert [r["update"] for r in rows] == [1, 2, 3]  # 2 chunks, the second cut at the total
    assert all(np.isfinite(r["loss/total"]) for r in rows) and 1.0 <= rows[-1]["rollout/action0"] <= 99.0
    assert checkpoint.latest(out / "checkpoints").name == "ckpt_00000003.npz"
    assert "done: 96 env steps" in capsys.readouterr().out
    # --resume takes the run's saved config (the resumed training itself: test above)
    parse = lambda *a: build_parser().parse_args(["train", *a])
    cfg, where, resume = resolve(parse("--resume", str(out), "--timesteps", "128"))
    assert resume and where == out and cfg == saved.replace(total_timesteps=128)
    with pytest.raises(ValueError, match="differs from the resumed run's 3"):
        resolve(parse("--resume", str(out), "--seed", "4"))
    with pytest.raises(ValueError, match="keeps its saved config"):
        resolve(parse("--resume", str(out), "--config", "easy"))
    assert isinstance(parse("--out", "x"), argparse.Namespace)
    # bad input: one clear line, exit code 2, before any compile
    assert main(["train", "--algo", "a2c", "--out", str(tmp_path / "x")]) == 2
    assert main(["train", "--env", "favbot/Nope-v0", "--out", str(tmp_path / "x")]) == 2
    assert main(base + ["--out", str(out)]) == 2  # already holds a run
    assert main(["train", "--resume", str(tmp_path / "none")]) == 2
    assert main(["train", "--config", "easy", "--timesteps", "10", "--out", str(tmp_path / "x")]) == 2
    err = capsys.readouterr().err
    assert "'a2c' is not one of ['ppo-jax', 'ppo-sb3', 'dqn-sb3']" in err
    assert "'favbot/Nope-v0' is not one of" in err and "already holds a run" in err
    assert "no run there" in err and "less than one update" in err
