"""``favbot-rl train --algo ppo-sb3|dqn-sb3`` (favbot_rl.agents.sb3_train): config errors, seeding, resume.

Tiny budgets (4 envs for PPO, 2 for DQN, n_steps 16, a few hundred env steps). The batch
sizes and ``max_time_s=20`` match test_sb3_env so the env kernels compile once per pytest
process (alone, this file spends ~35 s of its ~44 s compiling the two envs).
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest
import torch as th

from favbot_rl.agents import sb3_train
from favbot_rl.agents.sb3_train import SB3Config, load_sb3_config
from favbot_rl.cli import main
from favbot_rl.config import ConfigError, save
from favbot_rl.envs.core import FavbotEnv
from favbot_rl.physics.dynamics import model_version

th.set_num_threads(1)

N = 4
TINY = dict(max_time_s=20.0, num_envs=N, n_steps=16, batch_size=32, n_epochs=1, total_timesteps=128,
            checkpoint_every=0)


def params(model) -> dict:
    return {k: v.detach().clone() for k, v in model.policy.state_dict().items()}


def same(a: dict, b: dict) -> bool:
    return a.keys() == b.keys() and all(th.equal(a[k], b[k]) for k in a)


def test_config_files_and_errors(tmp_path):
    ppo, dqn = load_sb3_config("ppo_sb3"), load_sb3_config("dqn_sb3")
    assert (ppo.algo, ppo.env_id) == ("ppo-sb3", "favbot/FAVbot-v0")
    assert (dqn.algo, dqn.env_id) == ("dqn-sb3", "favbot/FAVbotDurationFlat-v0")
    assert ppo.replace(env_id="favbot/FAVbotDuration-v0").env_id == "favbot/FAVbotDuration-v0"
    bad = tmp_path / "bad.yaml"
    bad.write_text("algo: ppo-sb3\nn_stepz: 16\n")
    with pytest.raises(ConfigError, match="unknown key 'n_stepz'"):
        load_sb3_config(bad)
    with pytest.raises(ValueError, match=r"valid env ids: \['favbot/FAVbotDurationFlat-v0'\]"):
        SB3Config(algo="dqn-sb3", env_id="favbot/FAVbot-v0")
    with pytest.raises(ValueError, match="sb3.n_steps must be >= 1"):
        SB3Config(n_steps=0)
    with pytest.raises(ValueError, match="is not one of"):
        SB3Config(algo="a2c-sb3")
    # through the CLI: one clear line, exit code 2, before any compile
    out = str(tmp_path / "x")
    assert main(["train", "--algo", "dqn-sb3", "--env", "favbot/FAVbot-v0", "--out", out]) == 2
    assert main(["train", "--algo", "ppo-sb3", "--env", "favbot/FAVbotDurationFlat-v0", "--out", out]) == 2
    assert main(["train", "--algo", "ppo-sb3", "--config", "dqn_sb3", "--out", out]) == 2
    assert main(["train", "--algo", "ppo-sb3", "--config", str(bad), "--out", out]) == 2


def test_cli_errors_message(tmp_path, capsys):
    assert main(["train", "--algo", "dqn-sb3", "--env", "favbot/FAVbot-v0", "--out", str(tmp_path / "x")]) == 2
    err = capsys.readouterr().err
    assert "dqn-sb3 does not train on 'favbot/FAVbot-v0'" in err and "favbot/FAVbotDurationFlat-v0" in err


@pytest.mark.slow
def test_ppo_seeded_resume_and_cli(tmp_path, capsys):
    cfg = load_sb3_config("ppo_sb3", **TINY)
    a = sb3_train.train(cfg, tmp_path / "a", tensorboard=True, progress=False)
    b = sb3_train.train(cfg, tmp_path / "b", tensorboard=False, progress=False)
    assert a.num_timesteps == b.num_timesteps == 128
    assert same(params(a), params(b)), "same seed must give the same run"
    c = sb3_train.train(cfg.replace(seed=1), tmp_path / "c", tensorboard=False, progress=False)
    assert not same(params(a), params(c))
    run = tmp_path / "a"
    assert load_sb3_config(run / "config.yaml") == cfg
    assert (run / "env_config.yaml").exists() and list((run / "tb").rglob("events.out.tfevents.*"))
    assert not list(run.glob(".*.tmp"))  # atomic save left no temp file

    # the saved model holds the optimiser state; no pickle file is written
    assert not [p for p in run.rglob("*") if p.suffix in (".zip", ".pkl")]
    loaded = sb3_train.load_model(cfg, run, sb3_train.make_venv(cfg))
    assert loaded.num_timesteps == 128 and same(params(loaded), params(a))
    saved_opt, live_opt = loaded.policy.optimizer.state_dict(), a.policy.optimizer.state_dict()
    assert saved_opt["state"] and all(
        th.equal(saved_opt["state"][k]["exp_avg"], live_opt["state"][k]["exp_avg"]) for k in live_opt["state"])

    # resume through the CLI: continues the step count from the saved model
    assert main(["train", "--resume", str(run), "--timesteps", "256", "--no-progress"]) == 0
    resumed = sb3_train.load_model(cfg, run, sb3_train.make_venv(cfg))
    assert resumed.num_timesteps == 256 and not same(params(resumed), params(a))
    assert load_sb3_config(run / "config.yaml").total_timesteps == 256
    # a resumed run is reproducible
    assert main(["train", "--resume", str(tmp_path / "b"), "--timesteps", "256", "--no-progress",
                 "--no-tensorboard"]) == 0
    assert same(params(resumed), params(sb3_train.load_model(cfg, tmp_path / "b", sb3_train.make_venv(cfg))))
    # the run names the model it trained on; a resume on another model is refused, one line
    assert json.loads((run / "model.json").read_text())["model"] == model_version(
        *FavbotEnv(sb3_train.resolve_env_config(cfg)).robot_cfgs)
    (tmp_path / "b" / "model.json").write_text(json.dumps({"model": "dynamics-2/favbot@0000000000"}))
    capsys.readouterr()
    assert main(["train", "--resume", str(tmp_path / "b"), "--timesteps", "384", "--no-progress",
                 "--no-tensorboard"]) == 2
    assert "trained on the model dynamics-2/favbot@0000000000, today's is" in capsys.readouterr().err
    # resume / out mistakes
    assert main(["train", "--resume", str(run), "--seed", "5"]) == 2
    assert main(["train", "--resume", str(run), "--algo", "dqn-sb3"]) == 2
    assert main(["train", "--algo", "ppo-sb3", "--out", str(run)]) == 2  # already holds a run

    # a fresh run from the CLI with a config file
    yaml_path = tmp_path / "tiny.yaml"
    save(cfg, yaml_path)
    assert main(["train", "--algo", "ppo-sb3", "--config", str(yaml_path), "--timesteps", "64",
                 "--seed", "2", "--out", str(tmp_path / "d"), "--no-progress", "--no-tensorboard"]) == 0
    d = load_sb3_config(tmp_path / "d" / "config.yaml")
    assert (d.total_timesteps, d.seed) == (64, 2)


@pytest.mark.slow
def test_dqn_flat(tmp_path):
    # 2 envs, as test_sb3_env's DQN test: the flat env compiles once per process
    cfg = load_sb3_config("dqn_sb3", max_time_s=20.0, num_envs=2, total_timesteps=128, buffer_size=256,
                          learning_starts=32, batch_size=16, train_freq=2, gradient_steps=1,
                          target_update_interval=32, checkpoint_every=64, save_replay_buffer=True)
    model = sb3_train.train(cfg, tmp_path / "q", tensorboard=False, progress=False)
    assert model.num_timesteps == 128
    found = sb3_train.verify_run(tmp_path / "q")
    assert found["step"] == 128 and found["files"]["replay"].suffix == ".npz"
    assert not list(Path(tmp_path / "q").rglob("*.pkl"))
    pos = model.replay_buffer.pos
    loaded = sb3_train.load_model(cfg, tmp_path / "q", sb3_train.make_venv(cfg))
    assert loaded.replay_buffer.pos == pos and (loaded.replay_buffer.rewards == model.replay_buffer.rewards).all()
    assert loaded._n_calls == model._n_calls and loaded.exploration_rate == model.exploration_rate
    resumed = sb3_train.train(cfg.replace(total_timesteps=192), tmp_path / "q", resume=True,
                              tensorboard=False, progress=False)
    assert resumed.num_timesteps == 192 and resumed.replay_buffer.size() > 0
