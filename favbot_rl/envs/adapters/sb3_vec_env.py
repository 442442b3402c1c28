"""Stable-Baselines3 adapters: a ``VecEnv`` over the JAX batch and a small-image CNN.

SB3 does not take a ``gymnasium.vector.VectorEnv`` and its ``NatureCNN`` needs frames of at
least 36x36 (FAVbot's are 30x40), hence ``FavbotSB3VecEnv`` and ``SmallImageCNN``::

    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import VecMonitor
    venv = VecMonitor(make_sb3_vec_env("favbot/FAVbot-v0", num_envs=64, seed=0))
    model = PPO("CnnPolicy", venv, policy_kwargs=dict(features_extractor_class=SmallImageCNN))
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import gymnasium as gym
import jax
import numpy as np
import torch as th
from gymnasium import spaces
from stable_baselines3.common.preprocessing import is_image_space
from stable_baselines3.common.torch_layers import BaseFeaturesExtractor
from stable_baselines3.common.vec_env import VecEnv
from stable_baselines3.common.vec_env.base_vec_env import VecEnvIndices, VecEnvStepReturn

from favbot_rl.envs.adapters.gymnasium_env import (
    BOOL_KEYS,
    INFO_KEYS,
    action_space,
    batch_kernels,
    check_batch_actions,
    observation_space,
    resolve_config,
)
from favbot_rl.envs.config import EnvConfig
from favbot_rl.envs.registration import register_envs
from favbot_rl.envs.scenario import Generator


class FavbotSB3VecEnv(VecEnv):
    """``num_envs`` FAVbots as one SB3 ``VecEnv``, stepped by one jitted JAX call per step.

    Spaces as ``FavbotGymEnv`` (observation ``uint8 (30, 40, 1)``, channel-last: SB3 adds
    ``VecTransposeImage``). Same-step auto-reset over ``AutoReset`` (a fresh scenario per
    episode): on a done step ``obs[i]`` is the next episode's first frame and
    ``infos[i]["terminal_observation"]`` the last frame of the finished one, with
    ``infos[i]["TimeLimit.truncated"]`` (mission time or battery, not success) and
    ``infos[i]["is_success"]``. Every info also holds ``info_keys`` (default ``INFO_KEYS``;
    pass ``()`` to skip building them). Episode returns/lengths: wrap with
    ``stable_baselines3.common.vec_env.VecMonitor``. Seeding: ``seed(s)`` (SB3's
    ``set_random_seed`` calls it) takes effect at the next ``reset()``; the batch draws
    from one JAX key, so the same seed gives the same rollouts. Actions outside the space
    raise ``ValueError`` naming the value, the env index and the space.
    """

    def __init__(self, num_envs: int, config: str | EnvConfig = "default", seed: int | None = None,
                 generator: Generator | None = None, info_keys: Sequence[str] = INFO_KEYS, **overrides):
        if num_envs < 1:
            raise ValueError(f"num_envs must be >= 1, got {num_envs}")
        unknown = sorted(set(info_keys) - set(INFO_KEYS))
        if unknown:
            raise ValueError(f"unknown info_keys {unknown}; valid: {list(INFO_KEYS)}")
        self.cfg = resolve_config(config, **overrides)
        self.kernels = batch_kernels(self.cfg, num_envs, generator)
        self.env = self.kernels.env  # the FavbotEnv shared by every sub-env
        self.render_mode = None
        self.info_keys = tuple(info_keys)
        super().__init__(num_envs, observation_space(self.env), action_space(self.env))
        self._state = None
        self._actions: np.ndarray | None = None
        self._key: jax.Array | None = None
        if seed is not None:
            self.seed(seed)

    # ------------------------------------------------------------------ VecEnv API
    def reset(self) -> np.ndarray:
        seed = self._seeds[0]
        if seed is not None or self._key is None:
            if seed is None:
                seed = int(np.random.randint(0, np.iinfo(np.uint32).max, dtype=np.uint32))
            self._key = jax.random.PRNGKey(seed)
        self._key, sub = jax.random.split(self._key)
        self._state, obs = self.kernels.reset(sub)
        obs, metrics = jax.device_get((obs, self._state.metrics))
        self.reset_infos = self._metric_infos(metrics)
        self._reset_seeds()
        self._reset_options()
        return np.array(obs)

    def step_async(self, actions: np.ndarray) -> None:
        actions = check_batch_actions(actions, self.action_space, self.num_envs)
        if self._state is None:
            raise RuntimeError("call reset() before step()")
        self._actions = actions

    def step_wait(self) -> VecEnvStepReturn:
        if self._actions is None:
            raise RuntimeError("step_wait() without step_async()")
        self._state, out = self.kernels.same_step(self._state, self._actions)
        self._actions = None
        out = jax.device_get(out)  # one transfer
        # device_get gives read-only views; SB3 writes into rewards and keeps observations
        obs, reward, done, terminal_obs = (np.array(x) for x in (out.obs, out.reward, out.done, out.terminal_obs))
        infos = self._metric_infos(out.metrics)
        for i in np.flatnonzero(done):
            infos[i]["terminal_observation"] = terminal_obs[i]
            infos[i]["TimeLimit.truncated"] = bool(out.truncated[i])
            infos[i]["is_success"] = bool(out.episode_success[i])
        return obs, reward, done, infos

    def _metric_infos(self, metrics: dict) -> list[dict[str, Any]]:
        if not self.info_keys:
            return [{} for _ in range(self.num_envs)]
        cols = [metrics[k].astype(bool if k in BOOL_KEYS else np.float64).tolist() for k in self.info_keys]
        return [dict(zip(self.info_keys, row)) for row in zip(*cols)]

    def close(self) -> None:
        self._state = None

    def env_is_wrapped(self, wrapper_class: type[gym.Wrapper], indices: VecEnvIndices = None) -> list[bool]:
        return [False] * len(self._get_indices(indices))

    def get_attr(self, attr_name: str, indices: VecEnvIndices = None) -> list[Any]:
        """The attribute of the shared ``FavbotEnv`` (``render_mode``: None), once per index."""
        value = self.render_mode if attr_name == "render_mode" else getattr(self.env, attr_name)
        return [value] * len(self._get_indices(indices))

    def set_attr(self, attr_name: str, value: Any, indices: VecEnvIndices = None) -> None:
        """Not supported: the sub-envs share one compiled env; build a new one with a new config."""
        raise NotImplementedError(f"set_attr({attr_name!r}): the batched FAVbot env is compiled from its "
                                  "EnvConfig; make a new FavbotSB3VecEnv with the changed config")

    def env_method(self, method_name: str, *method_args, indices: VecEnvIndices = None, **method_kwargs) -> list[Any]:
        """Calls the shared ``FavbotEnv``'s method once; its result is repeated per index."""
        result = getattr(self.env, method_name)(*method_args, **method_kwargs)
        return [result] * len(self._get_indices(indices))

    def _get_indices(self, indices: VecEnvIndices) -> Sequence[int]:
        if indices is None:
            return range(self.num_envs)
        return [indices] if isinstance(indices, int) else list(indices)


def make_sb3_vec_env(env_id: str, num_envs: int, seed: int | None = None, **kwargs) -> FavbotSB3VecEnv:
    """``FavbotSB3VecEnv`` for a registered id (its config), with ``kwargs`` as overrides."""
    register_envs()
    spec_kwargs = {**gym.spec(env_id).kwargs, **kwargs}
    return FavbotSB3VecEnv(num_envs, seed=seed, **spec_kwargs)


class SmallImageCNN(BaseFeaturesExtractor):
    """CNN for small frames (NatureCNN needs >= 36x36; FAVbot's are 30x40).

    Conv(C -> c1, 3x3, stride 2) -> ReLU -> Conv(c1 -> c2, 3x3, stride 2) -> ReLU ->
    Flatten -> Linear -> ReLU, ``features_dim`` outputs. Channel-first input (SB3's
    ``VecTransposeImage`` does that), scaled to [0, 1] by SB3's preprocessing. For a
    (1, 30, 40) frame: 16 x 14 x 19, then 32 x 6 x 9 = 1728 inputs to the linear layer.
    """

    def __init__(self, observation_space: spaces.Box, features_dim: int = 64,
                 channels: tuple[int, int] = (16, 32), normalized_image: bool = False):
        if not isinstance(observation_space, spaces.Box) or len(observation_space.shape) != 3:
            raise ValueError(f"SmallImageCNN needs a 3-D Box image space, got {observation_space}")
        if not is_image_space(observation_space, check_channels=False, normalized_image=normalized_image):
            raise ValueError(f"SmallImageCNN needs uint8 images in [0, 255] (or normalized_image=True), "
                             f"got {observation_space}")
        super().__init__(observation_space, features_dim)
        c1, c2 = channels
        self.cnn = th.nn.Sequential(
            th.nn.Conv2d(observation_space.shape[0], c1, kernel_size=3, stride=2), th.nn.ReLU(),
            th.nn.Conv2d(c1, c2, kernel_size=3, stride=2), th.nn.ReLU(), th.nn.Flatten())
        with th.no_grad():
            n_flatten = self.cnn(th.zeros((1, *observation_space.shape))).shape[1]
        self.linear = th.nn.Sequential(th.nn.Linear(n_flatten, features_dim), th.nn.ReLU())

    def forward(self, observations: th.Tensor) -> th.Tensor:
        return self.linear(self.cnn(observations))
