"""``PPOConfig``: the JAX PPO trainer's typed config (``configs/train/*.yaml``)."""

from __future__ import annotations

import dataclasses
from typing import get_args

from favbot_rl.config import ConfigError, load
from favbot_rl.envs.config import ActionMode, EnvConfig, Observation, ScenarioConfig, load_env_config
from favbot_rl.envs.overrides import apply_overrides, parse_sets, split_overrides
from favbot_rl.envs.registration import ENV_CONFIGS


@dataclasses.dataclass(frozen=True)
class PPOConfig:
    """PPO for discrete actions on the batched FAVbot env, trained inside ``jit``."""
    env_id: str = "favbot/FAVbot-v0"     # registered env id (its env config: envs.registration.ENV_CONFIGS)
    scenario: ScenarioConfig | None = None  # replaces the env config's scenario when given
    max_time_s: float | None = None      # replaces the env config's mission time limit when given
    reward_time: float | None = None     # replaces the env config's time cost per second when given (shaping)
    observation: Observation | None = None  # replaces the env config's observation (pixels | class | bearing)
    action_mode: ActionMode | None = None   # replaces the env config's action mode (e.g. modes)
    modes_table: str | None = None       # replaces the env config's modes_table (action_mode modes)
    robot_pool: tuple[str, ...] | None = None  # replaces the env config's robot_pool ("NAME", "NAME:SUBSTRATE", "ensemble")
    sets: tuple[str, ...] = ()           # KEY=VALUE overrides of the env config, applied last (envs.overrides; train --set)
    seed: int = 0                        # the run's PRNG seed (same seed -> same run)
    init_from: str | None = None         # warm start: a JAX PPO policy's params (a shipped name or a run directory) in place of the random init; same network (ppo.warm_start)
    total_timesteps: int = 1_000_000     # env steps over the whole run (all envs together)
    num_envs: int = 256                  # parallel envs of the batched env
    num_steps: int = 32                  # rollout length per env and update
    epochs: int = 2                      # passes over each rollout
    minibatches: int = 32                # minibatches per epoch (num_envs * num_steps must divide)
    lr: float = 1e-3                     # Adam learning rate
    anneal_lr: bool = False              # linear decay of lr to 0 over total_timesteps
    gamma: float = 0.99                  # discount per control cycle
    gae_lambda: float = 0.95             # GAE lambda
    clip: float = 0.2                    # PPO ratio clip epsilon
    clip_value: bool = True              # clip value updates to +-clip around the rollout's values
    ent_coef: float = 0.01               # entropy bonus weight
    vf_coef: float = 0.5                 # value loss weight
    max_grad_norm: float = 0.5           # global gradient-norm clip
    normalize_advantages: bool = True    # per minibatch
    channels: tuple[int, int] = (8, 16)  # conv features (4x4 stride 2, then 3x3 stride 2)
    hidden: int = 64                     # dense features of the torso
    recurrent: bool = False              # a GRU between torso and heads (networks.RecurrentActorCritic), truncated BPTT over each rollout
    gru_size: int = 64                   # recurrent: the GRU's state size (floats carried from cycle to cycle)
    gru_prev_action: bool = False        # recurrent: the GRU also reads the previous action (one-hot; RL^2's input)
    updates_per_chunk: int = 10          # PPO updates per jitted chunk (one host sync, log, checkpoint)
    checkpoint_every: int = 1            # chunks between checkpoints (0: only at the end)
    keep_checkpoints: int = 2            # most recent checkpoints kept on disk

    def __post_init__(self):
        if self.env_id not in ENV_CONFIGS:
            raise ConfigError(f"env_id {self.env_id!r} is not one of {sorted(ENV_CONFIGS)}")
        if self.gru_prev_action and not self.recurrent:
            raise ConfigError("ppo.gru_prev_action needs recurrent: true (it is an input of the GRU)")
        if self.sets:   # keys checked here (a ConfigError names the bad key and the valid ones)
            split_overrides(parse_sets(self.sets))
        for name, tp in (("observation", Observation), ("action_mode", ActionMode)):
            value = getattr(self, name)
            if value is not None and value not in get_args(tp):
                raise ConfigError(f"ppo.{name} {value!r} is not one of {list(get_args(tp))}")
        positive_ints = ("total_timesteps", "num_envs", "num_steps", "epochs", "minibatches",
                         "hidden", "gru_size", "updates_per_chunk", "keep_checkpoints")
        for name in positive_ints:
            if not getattr(self, name) >= 1:
                raise ConfigError(f"ppo.{name} must be >= 1, got {getattr(self, name)!r}")
        if self.checkpoint_every < 0:
            raise ConfigError(f"ppo.checkpoint_every must be >= 0, got {self.checkpoint_every!r}")
        if any(c < 1 for c in self.channels):
            raise ConfigError(f"ppo.channels must be >= 1, got {self.channels!r}")
        for name in ("lr", "clip", "max_grad_norm"):
            if not getattr(self, name) > 0:
                raise ConfigError(f"ppo.{name} must be > 0, got {getattr(self, name)!r}")
        for name in ("gamma", "gae_lambda"):
            if not 0.0 <= getattr(self, name) <= 1.0:
                raise ConfigError(f"ppo.{name} must be in [0, 1], got {getattr(self, name)!r}")
        for name in ("ent_coef", "vf_coef"):
            if getattr(self, name) < 0:
                raise ConfigError(f"ppo.{name} must be >= 0, got {getattr(self, name)!r}")
        if self.max_time_s is not None and not self.max_time_s > 0:
            raise ConfigError(f"ppo.max_time_s must be > 0, got {self.max_time_s!r}")
        if self.reward_time is not None and not self.reward_time >= 0:
            raise ConfigError(f"ppo.reward_time must be >= 0, got {self.reward_time!r}")
        if self.batch_size % self.minibatches:
            raise ConfigError(f"ppo.minibatches={self.minibatches} must divide num_envs * num_steps "
                              f"= {self.batch_size}")
        if not isinstance(self.recurrent, bool):
            raise ConfigError(f"ppo.recurrent must be true or false, got {self.recurrent!r}")
        if self.recurrent and self.num_envs % self.minibatches:
            raise ConfigError(f"ppo.minibatches={self.minibatches} must divide num_envs={self.num_envs} "
                              f"when recurrent (minibatches are whole rollouts of some envs, for the GRU)")
        if self.num_updates < 1:
            raise ConfigError(f"ppo.total_timesteps={self.total_timesteps} is less than one update "
                              f"(num_envs * num_steps = {self.batch_size})")

    @property
    def batch_size(self) -> int:
        """Env steps per PPO update."""
        return self.num_envs * self.num_steps

    @property
    def minibatch_size(self) -> int:
        return self.batch_size // self.minibatches

    @property
    def num_updates(self) -> int:
        """PPO updates of the run (``total_timesteps`` rounded down to whole updates)."""
        return self.total_timesteps // self.batch_size

    def replace(self, **kw) -> "PPOConfig":
        return dataclasses.replace(self, **kw)


def load_ppo_config(name_or_path: str = "ppo_jax", **overrides) -> PPOConfig:
    """A ``PPOConfig`` from ``configs/train/<name>.yaml`` or a YAML path, then ``overrides``."""
    cfg = load(PPOConfig, name_or_path, "train")
    return dataclasses.replace(cfg, **overrides) if overrides else cfg


def env_config_for(env_id: str, **overrides) -> EnvConfig:
    """The env config of a registered ``env_id`` with the non-None ``overrides`` applied
    (the training configs' ``scenario``, ``max_time_s``, ``reward_time``, ``observation``,
    ``action_mode``, ``modes_table``, ``robot_pool``)."""
    env_cfg = load_env_config(ENV_CONFIGS[env_id])
    given = {k: v for k, v in overrides.items() if v is not None}
    return env_cfg.replace(**given) if given else env_cfg


def resolve_env_config(cfg: PPOConfig, derived_dir=None) -> EnvConfig:
    """The env config the run trains on: the env id's, with the config's overrides, then its
    ``sets`` (``envs.overrides``; a changed robot or camera is written as YAML under
    ``derived_dir``, by default a temp folder)."""
    env_cfg = env_config_for(cfg.env_id, scenario=cfg.scenario, max_time_s=cfg.max_time_s,
                             reward_time=cfg.reward_time, observation=cfg.observation,
                             action_mode=cfg.action_mode, modes_table=cfg.modes_table,
                             robot_pool=cfg.robot_pool)
    if cfg.sets:
        env_cfg, _ = apply_overrides(env_cfg, None, cfg.sets, derived_dir)
    return env_cfg
