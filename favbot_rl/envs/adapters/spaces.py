"""Config resolution, spaces and host-side action checks of the FAVbot adapters
(``gym_env``, ``sb3_env``; re-exported by ``favbot_rl.envs.adapters.gymnasium_env``)."""

from __future__ import annotations

import math
from typing import Any

import jax
import numpy as np
from gymnasium import spaces

from favbot_rl.config import merged
from favbot_rl.envs.config import EnvConfig, load_env_config
from favbot_rl.envs.core import FavbotEnv

#: Per-step info keys (``FavbotEnv`` metrics); the two flags are booleans, the rest floats.
INFO_KEYS = ("distance_cm", "bearing_rad", "time_s", "energy_j", "success", "freq_khz",
             "duration_s", "invalid_action", "reward/progress", "reward/time", "reward/success")
BOOL_KEYS = ("success", "invalid_action")


def resolve_config(config: str | EnvConfig = "default", **overrides) -> EnvConfig:
    """An ``EnvConfig`` from a name/path under ``configs/env/`` (or a config) plus overrides.

    Overrides are ``EnvConfig`` fields; ``scenario`` may be a ``ScenarioConfig`` or a
    partial mapping (``scenario={"moves": 2}``). Unknown keys and ill-typed values raise
    ``ConfigError`` (a ``ValueError``) naming the key and the valid ones.
    """
    cfg = config if isinstance(config, EnvConfig) else load_env_config(config)
    if not overrides:
        return cfg

    return merged(cfg, overrides)


def observation_space(env: FavbotEnv) -> spaces.Box:
    """``observation: pixels``: ``Box(0, 255, (rows, cols, 1), uint8)``, channel-last, so SB3
    treats it as an image. ``class``: ``Box(0, 1, (4,), float32)`` (CNN probabilities).
    ``bearing``: ``Box([-1, -1, 0, 0], [1, 1, 1, inf], (4,), float32)``."""
    if env.cfg.observation == "pixels":
        rows, cols = env.observation_size
        return spaces.Box(0, 255, (rows, cols, 1), np.uint8)
    if env.cfg.observation == "class":
        return spaces.Box(0.0, 1.0, env.observation_size, np.float32)
    return spaces.Box(np.array([-1, -1, 0, 0], np.float32), np.array([1, 1, 1, np.inf], np.float32),
                      dtype=np.float32)


def channel_fn(env: FavbotEnv):
    """The env's observation -> the adapters' layout: a trailing channel axis on frames."""
    if env.cfg.observation == "pixels":
        return lambda obs: obs[..., None]
    return lambda obs: obs


def action_space(env: FavbotEnv) -> spaces.Discrete | spaces.MultiDiscrete:
    nvec = env.action_nvec
    return spaces.Discrete(nvec[0]) if len(nvec) == 1 and env.action_size == 1 else spaces.MultiDiscrete(nvec)


def _value(action) -> Any:
    try:
        return np.asarray(action).tolist()
    except Exception:  # noqa: BLE001 - only used to format a message
        return action


def check_action(action, space: spaces.Space):
    """``action`` (numpy) if it is in ``space``, else ``ValueError`` naming both."""
    if isinstance(action, jax.Array):
        action = np.asarray(action)
    if not space.contains(action):
        raise ValueError(f"action {_value(action)!r} is outside the action space {space}")
    return action


def check_batch_actions(actions, space: spaces.Discrete | spaces.MultiDiscrete, num_envs: int) -> np.ndarray:
    """``int32 (num_envs, *space.shape)`` from a batch of actions of ``space``, or ``ValueError``."""
    a = np.asarray(actions)
    shape = (num_envs, *space.shape)
    if a.shape != shape:
        if a.size != math.prod(shape):
            raise ValueError(f"actions of shape {a.shape} do not fit {num_envs} envs of {space} "
                             f"(expected shape {shape})")
        a = a.reshape(shape)  # e.g. (n, 1) for Discrete
    if not np.issubdtype(a.dtype, np.integer):
        raise ValueError(f"actions must be integers of {space}, got dtype {a.dtype}: "
                         f"{a.reshape(num_envs, -1)[0].tolist()!r} (env 0) ...")
    lo, hi = ((space.start, space.start + space.n) if isinstance(space, spaces.Discrete)
              else (space.start, space.start + space.nvec))
    bad = ((a < lo) | (a >= hi)).reshape(num_envs, -1).any(axis=1)
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise ValueError(f"action {a[i].tolist()!r} of env {i} is outside the action space {space} "
                         f"({int(bad.sum())} of {num_envs} envs invalid)")
    return a.astype(np.int32)


def _typed_metrics(metrics: dict) -> dict:
    return {k: (v.astype(bool) if k in BOOL_KEYS else v) for k, v in metrics.items()}


