"""SB3 policies as JAX controllers: the JAX greedy action is SB3's ``predict(deterministic=True)``."""

import numpy as np
import pytest
import torch

from favbot_rl.agents import sb3_train
from favbot_rl.analysis.evaluate import evaluate
from favbot_rl.config import save
from favbot_rl.control import sb3_policy
from favbot_rl.control.learned import load_policy, policy_controller


def _run_dir(tmp_path, algo: str, env_id: str):
    """A saved SB3 run whose policy weights are drawn at random (an untrained head has near-equal
    logits, so its argmax would not test much)."""
    kw = dict(n_steps=64, batch_size=64) if algo == "ppo-sb3" else dict(learning_starts=10, buffer_size=100)
    cfg = sb3_train.SB3Config(algo=algo, env_id=env_id, num_envs=4, seed=3, **kw)
    env_cfg = sb3_train.resolve_env_config(cfg)
    venv = sb3_train.make_venv(cfg, env_cfg)
    model = sb3_train.make_model(cfg, venv)
    gen = torch.Generator().manual_seed(0)
    with torch.no_grad():
        for p in model.policy.parameters():
            p.copy_(torch.randn(p.shape, generator=gen) * 0.3)
    out = tmp_path / algo
    out.mkdir()
    save(cfg, out / "config.yaml")
    save(env_cfg, out / "env_config.yaml")
    sb3_train.save_model(model, out, cfg)
    return out, model, venv


def _frames(venv, n_steps: int = 3) -> np.ndarray:
    """Frames of the env, some with the star in view (random actions from a fixed seed)."""
    rng = np.random.default_rng(0)
    frames = [venv.reset()]
    for _ in range(n_steps):
        act = np.stack([venv.action_space.sample() for _ in range(venv.num_envs)])
        frames.append(venv.step(act)[0])
    return np.concatenate(frames)  # (N, 30, 40, 1) uint8


@pytest.mark.parametrize("algo,env_id", [("ppo-sb3", "favbot/Bench-Static-v0"),
                                         ("dqn-sb3", "favbot/FAVbotDurationFlat-v0")])
def test_jax_greedy_action_is_sb3_predict(tmp_path, algo, env_id):
    run, model, venv = _run_dir(tmp_path, algo, env_id)
    frames = _frames(venv.venv if hasattr(venv, "venv") else venv)
    want, _ = model.predict(frames, deterministic=True)
    pol = load_policy(run)
    lg = sb3_policy.logits(pol.params, frames[..., 0], algo)
    heads = sb3_policy.split_heads(lg, pol.env_cfg.action_mode)
    got = np.stack([np.asarray(h.argmax(-1)) for h in heads], axis=-1)
    assert got.reshape(np.shape(want)).tolist() == np.asarray(want).tolist()
    # and the numbers themselves (PPO: the logits of every dimension; DQN: the Q values)
    obs_t = model.policy.obs_to_tensor(frames)[0]
    with torch.no_grad():
        if algo == "ppo-sb3":
            ref = torch.cat([d.logits for d in model.policy.get_distribution(obs_t).distribution], -1)
            lsm = np.concatenate([np.asarray(h) - np.log(np.exp(np.asarray(h)).sum(-1, keepdims=True))
                                  for h in heads], -1)
            np.testing.assert_allclose(lsm, ref.numpy(), atol=2e-4)
        else:
            np.testing.assert_allclose(np.asarray(lg), model.q_net(obs_t).numpy(), rtol=1e-4, atol=1e-4)


def test_shipped_copy_acts_the_same_and_is_checked(tmp_path, capsys):
    run, model, venv = _run_dir(tmp_path, "ppo-sb3", "favbot/Bench-Static-v0")
    ship = sb3_policy.export_sb3_policy(run, tmp_path / "shipped", {"kind": "ppo-sb3", "train_seed": 3})
    a, b = load_policy(run), load_policy(ship)
    assert b.info["kind"] == "ppo-sb3" and b.info["step"] == a.info["step"] == 0
    frames = _frames(venv.venv)[..., 0]
    np.testing.assert_array_equal(np.asarray(sb3_policy.logits(a.params, frames, "ppo-sb3")),
                                  np.asarray(sb3_policy.logits(b.params, frames, "ppo-sb3")))
    # the C export covers the JAX PPO's networks only: refused in one line, nothing written
    from favbot_rl.cli import main as cli
    assert cli(["export", "--policy", str(ship), "--out", str(tmp_path / "c")]) == 2
    assert not (tmp_path / "c").exists()
    assert "is a Stable-Baselines3 policy (ppo-sb3)" in capsys.readouterr().err
    # a changed tensor file is refused, naming it
    with np.load(ship / sb3_policy.SHIPPED_FILE) as z:
        t = {k: z[k] for k in z.files}
    t["action_net.bias"] = t["action_net.bias"] + 1.0
    np.savez(ship / sb3_policy.SHIPPED_FILE, **t)
    with pytest.raises(ValueError, match="sha256"):
        load_policy(ship)


def test_sb3_policy_drives_the_closed_loop_same_seed_same_result(tmp_path):
    run, _, _ = _run_dir(tmp_path, "ppo-sb3", "favbot/Bench-Static-v0")
    ctrl, pol = policy_controller(run)
    runs = [evaluate(ctrl, "set1", 6, 11, pol.env_cfg.scenario, pol.env_cfg, max_cycles=8) for _ in range(2)]
    assert runs[0]["cycles"] == runs[1]["cycles"] and runs[0]["success_rate"] == runs[1]["success_rate"]
    assert runs[0]["cycles"]["mean"] > 0 and runs[0]["success_rate"]["n"] == 6
