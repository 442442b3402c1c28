"""Stable-Baselines3 training for ``favbot-rl train --algo ppo-sb3|dqn-sb3``.

    favbot-rl train --algo ppo-sb3 --env favbot/FAVbot-v0 --timesteps 200000 --seed 0 --out runs/s0
    favbot-rl train --algo dqn-sb3 --env favbot/FAVbotDurationFlat-v0 --out runs/d0
    favbot-rl train --resume runs/s0 --timesteps 400000   # continue: model + optimiser state

On ``FavbotSB3VecEnv`` (the JAX batch as one SB3 ``VecEnv``) wrapped in ``VecMonitor``,
with ``SmallImageCNN`` as the features extractor. The run directory receives
``config.yaml`` (the resolved ``SB3Config``), ``env_config.yaml``, ``sb3/`` (the model,
every ``checkpoint_every`` env steps and at the end: see "No pickle" below) and ``tb/``
(SB3's TensorBoard scalars plus ``episode/success``, ``episode/time_s``).

No pickle: SB3's ``model.save`` / ``load`` and ``save_replay_buffer`` pickle parts of what
they write, so a crafted ``model.zip`` or ``replay_buffer.pkl`` runs code when loaded. This
package writes, per save, ``sb3/model_<step>.safetensors`` (policy parameters),
``sb3/optim_<step>.safetensors`` + ``sb3/state_<step>.json`` (optimiser moments and
hyper-parameters, step counts), optionally ``sb3/replay_<step>.npz`` (DQN replay buffer, plain
arrays) and, last, ``sb3/manifest.json`` naming them with their sha256 (the commit point). A
resume rebuilds the model from ``config.yaml`` and loads tensors and arrays only
(``safetensors``, ``np.load(allow_pickle=False)``), after the manifest verifies; a folder
with SB3's own ``model.zip`` / ``replay_buffer.pkl`` and no such manifest is refused
(``UnsafeRunError``). Nothing a user hands in is unpickled. The format: ``agents.sb3_checkpoint``.

Same seed -> same run (SB3's ``set_random_seed`` seeds python, numpy, torch and the env's
JAX key; torch runs with ``torch_threads`` threads). A resumed run loads the model with its
optimiser state and continues the step count (``reset_num_timesteps=False``); the RNG
streams after a resume are re-seeded from ``seed`` and the step count, so a resumed run is
reproducible but not bit-identical to an uninterrupted one.
"""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path
from typing import Literal

from favbot_rl.agents.config import env_config_for
from favbot_rl.agents.sb3_checkpoint import (  # noqa: F401 (the run format, re-exported for callers)
    MODEL_DIR, MODEL_FILE, PICKLED_FILES, UnsafeRunError, restore, save_model, verify_run)
from favbot_rl.config import ConfigError, load, save
from favbot_rl.envs.config import EnvConfig, ScenarioConfig
from favbot_rl.envs.core import robot_configs
from favbot_rl.envs.registration import BENCHMARK_TASKS, ENV_CONFIGS
from favbot_rl.io import atomic_write_json
from favbot_rl.physics.dynamics import model_version

SB3_ALGOS = ("ppo-sb3", "dqn-sb3")
#: env ids each algorithm trains on (DQN needs a single Discrete action: the flat variant;
#: PPO also the benchmark tasks, favbot/Bench-*-v0, MultiDiscrete frequency + duration)
VALID_ENVS = {"ppo-sb3": ("favbot/FAVbot-v0", "favbot/FAVbotDuration-v0", *BENCHMARK_TASKS),
              "dqn-sb3": ("favbot/FAVbotDurationFlat-v0",)}
#: default train config name per algorithm (configs/train/<name>.yaml)
DEFAULT_SB3_CONFIGS = {"ppo-sb3": "ppo_sb3", "dqn-sb3": "dqn_sb3"}
@dataclasses.dataclass(frozen=True)
class SB3Config:
    """SB3 PPO or DQN on ``FavbotSB3VecEnv`` with ``SmallImageCNN``."""
    algo: Literal["ppo-sb3", "dqn-sb3"] = "ppo-sb3"
    env_id: str = "favbot/FAVbot-v0"      # registered env id (see VALID_ENVS per algo)
    scenario: ScenarioConfig | None = None  # replaces the env config's scenario when given
    max_time_s: float | None = None       # replaces the env config's mission time limit when given
    seed: int = 0                         # same seed -> same run
    total_timesteps: int = 1_000_000      # env steps over the whole run (all envs together)
    num_envs: int = 32                    # parallel envs of the batched VecEnv
    torch_threads: int = 1                # torch intra-op threads (<= 2 on the 2-core machine)
    learning_rate: float = 3e-4
    gamma: float = 0.99
    batch_size: int = 256                 # PPO minibatch / DQN sample size
    max_grad_norm: float = 0.5
    features_dim: int = 64                # SmallImageCNN output features
    channels: tuple[int, int] = (16, 32)  # SmallImageCNN conv channels
    net_arch: tuple[int, ...] = (64,)     # MLP after the extractor (PPO: pi and vf each; DQN: q)
    # PPO
    n_steps: int = 64                     # rollout length per env and update
    n_epochs: int = 4
    gae_lambda: float = 0.95
    clip_range: float = 0.2
    ent_coef: float = 0.01
    vf_coef: float = 0.5
    # DQN
    buffer_size: int = 50_000
    learning_starts: int = 1_000
    train_freq: int = 4                   # env steps (per env) between gradient phases
    gradient_steps: int = 1
    target_update_interval: int = 1_000
    tau: float = 1.0
    exploration_fraction: float = 0.2
    exploration_initial_eps: float = 1.0
    exploration_final_eps: float = 0.05
    save_replay_buffer: bool = False      # also write the DQN replay buffer (sb3/replay_<step>.npz, large)
    # run
    checkpoint_every: int = 0             # env steps between model saves (0: only at the end)

    def __post_init__(self):
        if self.env_id not in ENV_CONFIGS:
            raise ConfigError(f"env_id {self.env_id!r} is not one of {sorted(ENV_CONFIGS)}")
        if self.algo not in VALID_ENVS:  # direct construction (YAML is checked by its Literal)
            raise ConfigError(f"sb3.algo {self.algo!r} is not one of {list(SB3_ALGOS)}")
        valid = VALID_ENVS[self.algo]
        if self.env_id not in valid:
            raise ConfigError(f"{self.algo} does not train on {self.env_id!r}; valid env ids: {list(valid)}")
        for name in ("total_timesteps", "num_envs", "torch_threads", "batch_size", "features_dim",
                     "n_steps", "n_epochs", "buffer_size", "train_freq", "gradient_steps",
                     "target_update_interval"):
            if not getattr(self, name) >= 1:
                raise ConfigError(f"sb3.{name} must be >= 1, got {getattr(self, name)!r}")
        for name in ("learning_starts", "checkpoint_every"):
            if getattr(self, name) < 0:
                raise ConfigError(f"sb3.{name} must be >= 0, got {getattr(self, name)!r}")
        if any(c < 1 for c in self.channels) or any(h < 1 for h in self.net_arch):
            raise ConfigError(f"sb3.channels / net_arch must be >= 1, got {self.channels!r} / {self.net_arch!r}")
        for name in ("learning_rate", "clip_range", "max_grad_norm"):
            if not getattr(self, name) > 0:
                raise ConfigError(f"sb3.{name} must be > 0, got {getattr(self, name)!r}")
        for name in ("gamma", "gae_lambda", "tau", "exploration_fraction", "exploration_initial_eps",
                     "exploration_final_eps"):
            if not 0.0 <= getattr(self, name) <= 1.0:
                raise ConfigError(f"sb3.{name} must be in [0, 1], got {getattr(self, name)!r}")
        for name in ("ent_coef", "vf_coef"):
            if getattr(self, name) < 0:
                raise ConfigError(f"sb3.{name} must be >= 0, got {getattr(self, name)!r}")
        if self.max_time_s is not None and not self.max_time_s > 0:
            raise ConfigError(f"sb3.max_time_s must be > 0, got {self.max_time_s!r}")
        if self.algo == "ppo-sb3" and self.batch_size > self.num_envs * self.n_steps:
            raise ConfigError(f"sb3.batch_size={self.batch_size} exceeds num_envs * n_steps = "
                              f"{self.num_envs * self.n_steps}")

    def replace(self, **kw) -> "SB3Config":
        return dataclasses.replace(self, **kw)


def check_env(algo: str, env_id: str) -> None:
    """ValueError unless ``algo`` trains on ``env_id`` (DQN only on the flat variant)."""
    if algo not in VALID_ENVS:
        raise ValueError(f"algo {algo!r} is not one of {list(SB3_ALGOS)}")
    if env_id not in VALID_ENVS[algo]:
        raise ValueError(f"--algo {algo} does not train on {env_id!r}; valid env ids: {list(VALID_ENVS[algo])}"
                         + (" (DQN needs one Discrete action: the flat frequency x duration variant)"
                            if algo == "dqn-sb3" else ""))


def load_sb3_config(name_or_path: str | Path, **overrides) -> SB3Config:
    """An ``SB3Config`` from ``configs/train/<name>.yaml`` or a YAML path, then ``overrides``."""
    cfg = load(SB3Config, name_or_path, "train")
    return dataclasses.replace(cfg, **overrides) if overrides else cfg


def resolve_env_config(cfg: SB3Config) -> EnvConfig:
    """The env config the run trains on: the env id's, with the config's overrides."""
    return env_config_for(cfg.env_id, scenario=cfg.scenario, max_time_s=cfg.max_time_s)


def progress_bar_available() -> bool:
    """SB3's ``progress_bar=True`` needs tqdm and rich."""
    try:
        import rich  # noqa: F401
        import tqdm  # noqa: F401
    except ImportError:
        return False
    return True


def make_venv(cfg: SB3Config, env_cfg: EnvConfig | None = None):
    from stable_baselines3.common.vec_env import VecMonitor

    from favbot_rl.envs.adapters.sb3_vec_env import FavbotSB3VecEnv

    env_cfg = env_cfg if env_cfg is not None else resolve_env_config(cfg)
    return VecMonitor(FavbotSB3VecEnv(cfg.num_envs, config=env_cfg, seed=cfg.seed))


def policy_kwargs(cfg: SB3Config) -> dict:
    from favbot_rl.envs.adapters.sb3_vec_env import SmallImageCNN

    kw = dict(features_extractor_class=SmallImageCNN,
              features_extractor_kwargs=dict(features_dim=cfg.features_dim, channels=tuple(cfg.channels)))
    arch = list(cfg.net_arch)
    kw["net_arch"] = dict(pi=arch, vf=arch) if cfg.algo == "ppo-sb3" else arch
    return kw


def make_model(cfg: SB3Config, venv, tensorboard_log: str | None = None):
    """A fresh SB3 PPO or DQN for ``cfg`` on ``venv`` (seeded with ``cfg.seed``)."""
    if cfg.algo == "ppo-sb3":
        from stable_baselines3 import PPO
        return PPO("CnnPolicy", venv, learning_rate=cfg.learning_rate, n_steps=cfg.n_steps,
                   batch_size=cfg.batch_size, n_epochs=cfg.n_epochs, gamma=cfg.gamma,
                   gae_lambda=cfg.gae_lambda, clip_range=cfg.clip_range, ent_coef=cfg.ent_coef,
                   vf_coef=cfg.vf_coef, max_grad_norm=cfg.max_grad_norm, policy_kwargs=policy_kwargs(cfg),
                   tensorboard_log=tensorboard_log, seed=cfg.seed, device="cpu", verbose=0)
    from stable_baselines3 import DQN
    return DQN("CnnPolicy", venv, learning_rate=cfg.learning_rate, buffer_size=cfg.buffer_size,
               learning_starts=cfg.learning_starts, batch_size=cfg.batch_size, tau=cfg.tau, gamma=cfg.gamma,
               train_freq=cfg.train_freq, gradient_steps=cfg.gradient_steps,
               target_update_interval=cfg.target_update_interval,
               exploration_fraction=cfg.exploration_fraction,
               exploration_initial_eps=cfg.exploration_initial_eps,
               exploration_final_eps=cfg.exploration_final_eps, max_grad_norm=cfg.max_grad_norm,
               policy_kwargs=policy_kwargs(cfg), tensorboard_log=tensorboard_log, seed=cfg.seed,
               device="cpu", verbose=0)


def algo_class(algo: str):
    from stable_baselines3 import DQN, PPO
    return PPO if algo == "ppo-sb3" else DQN


def load_model(cfg: SB3Config, run_dir: str | Path, venv, tensorboard_log: str | None = None):
    """A model for ``cfg`` on ``venv`` with the verified saved tensors of ``run_dir`` (no pickle)."""
    found = verify_run(run_dir)
    if found["algo"] != cfg.algo:
        raise UnsafeRunError(f"{run_dir}: saved by {found['algo']}, the config says {cfg.algo}")
    model = make_model(cfg, venv, tensorboard_log=tensorboard_log)
    restore(model, found, cfg.algo)
    return model


def _callbacks(cfg: SB3Config, out: Path):
    import numpy as np
    from stable_baselines3.common.callbacks import BaseCallback

    class EpisodeStats(BaseCallback):
        """Logs mission time and success of finished episodes; saves the model periodically."""

        def _on_training_start(self) -> None:
            self._times, self._succ = [], []
            self._last_save = self.model.num_timesteps

        def _on_step(self) -> bool:
            for done, info in zip(self.locals["dones"], self.locals["infos"]):
                if done:
                    self._times.append(float(info.get("time_s", np.nan)))
                    self._succ.append(float(info.get("is_success", False)))
            if self._times and len(self._times) >= cfg.num_envs:
                self.logger.record("episode/time_s", float(np.nanmean(self._times)))
                self.logger.record("episode/success", float(np.mean(self._succ)))
                self._times, self._succ = [], []
            if cfg.checkpoint_every and self.num_timesteps - self._last_save >= cfg.checkpoint_every:
                save_model(self.model, out, cfg)
                self._last_save = self.num_timesteps
            return True

    return EpisodeStats()


def train(cfg: SB3Config, out: str | Path, resume: bool = False, tensorboard: bool = True,
          progress: bool = True):
    """Train (or continue) an SB3 run in ``out``; returns the model. Writes config + model."""
    import torch


    out = Path(out)
    torch.set_num_threads(min(cfg.torch_threads, 2))
    env_cfg = resolve_env_config(cfg)
    model_name = model_version(*robot_configs(env_cfg))
    if resume:
        verify_run(out)           # a pickle folder or a tampered file: refused first, saying so
    trained_on = run_model(out) if resume else None
    if resume and trained_on != model_name:
        raise UnsafeRunError(f"{out}: trained on the model {trained_on or '(none recorded)'}, today's is "
                             f"{model_name} (a robot refitted or the dynamics revised since): resuming "
                             f"would train one policy on two robots; train afresh into another --out")
    out.mkdir(parents=True, exist_ok=True)
    save(cfg, out / "config.yaml")
    save(env_cfg, out / "env_config.yaml")
    atomic_write_json(out / "model.json", {"model": model_name})
    venv = make_venv(cfg, env_cfg)
    tb = str(out / "tb") if tensorboard else None
    if resume:
        model = load_model(cfg, out, venv, tensorboard_log=tb)
        # reproducible continuation: re-seed python/numpy/torch and the env from seed + step count
        model.set_random_seed(cfg.seed + model.num_timesteps)
        remaining = cfg.total_timesteps - model.num_timesteps
    else:
        model = make_model(cfg, venv, tensorboard_log=tb)
        remaining = cfg.total_timesteps
    if remaining > 0:
        model.learn(total_timesteps=remaining, callback=_callbacks(cfg, out), tb_log_name="sb3",
                    reset_num_timesteps=not resume, progress_bar=progress and progress_bar_available())
    save_model(model, out, cfg)
    venv.close()
    return model


def run_model(run_dir: str | Path) -> str | None:
    """The model an SB3 run trained on (its ``model.json``; ``None`` for a run from before
    runs recorded it)."""
    path = Path(run_dir) / "model.json"
    return json.loads(path.read_text())["model"] if path.exists() else None


def saved_config(run_dir: str | Path) -> SB3Config | None:
    """The ``SB3Config`` of an SB3 run directory, or None if ``run_dir`` is not an SB3 run;
    ``UnsafeRunError`` where it holds SB3's pickle files without this package's manifest."""
    run_dir = Path(run_dir)
    if not (run_dir / "config.yaml").exists():
        return None
    if not (run_dir / MODEL_FILE).exists():
        if any((run_dir / n).exists() for n in PICKLED_FILES):
            verify_run(run_dir)   # raises: names the pickle files and why they are refused
        return None
    return load_sb3_config(run_dir / "config.yaml")
