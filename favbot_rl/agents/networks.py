"""The actor-critic: a small strided CNN on the 30x40 frame (or a 2-layer MLP on a vector
observation), one categorical head per action component (frequency; frequency x duration,
factorised; or the table's 4 modes), and a value head.

The convolutions are written as patch extraction + one matmul (``patches`` + ``nn.Dense``):
on CPU, XLA's native convolution with a single input channel is slower in training
(``benchmarks/train_throughput.py`` measures it). The first layer, 4x4 stride 2, is computed as a
space-to-depth by 2 followed by a 2x2 stride-1 patch: the same linear map, with 4 slices
instead of 16.
"""

from __future__ import annotations

import flax.linen as nn
import jax.numpy as jnp

from favbot_rl.actuation import ACTION_NVEC


def patches(x: jnp.ndarray, k: int, s: int) -> jnp.ndarray:
    """``(..., H, W, C) -> (..., Ho, Wo, k*k*C)``: the k x k patches at stride s (VALID)."""
    h, w = x.shape[-3], x.shape[-2]
    ho, wo = (h - k) // s + 1, (w - k) // s + 1
    cols = [x[..., i:i + s * (ho - 1) + 1:s, j:j + s * (wo - 1) + 1:s, :]
            for i in range(k) for j in range(k)]
    return jnp.concatenate(cols, axis=-1)


def space_to_depth(x: jnp.ndarray) -> jnp.ndarray:
    """``(..., H, W) -> (..., H/2, W/2, 4)``: each 2x2 block becomes 4 channels."""
    *batch, h, w = x.shape
    x = x.reshape(*batch, h // 2, 2, w // 2, 2)
    return jnp.swapaxes(x, -3, -2).reshape(*batch, h // 2, w // 2, 4)


class ActorCritic(nn.Module):
    """``obs -> (logits, value)``.

    ``torso="cnn"`` (default): ``obs uint8 (..., 30, 40)``, the strided CNN above, then one
    dense layer of ``hidden``. ``torso="mlp"``: a float vector ``obs (..., d)`` (the env's
    ``class`` / ``bearing`` observations), two tanh dense layers of ``hidden``.
    ``logits`` is a tuple with one ``(..., n)`` array per entry of ``action_nvec``
    (``(100,)``: frequency; ``(100, 50)``: frequency and duration, independent given the
    frame; ``(4,)``: the table's modes); ``value`` is ``(...)``.
    """
    action_nvec: tuple[int, ...]
    channels: tuple[int, int] = (8, 16)
    hidden: int = 64
    torso: str = "cnn"

    @nn.compact
    def __call__(self, obs):
        if self.torso == "mlp":
            x = obs.astype(jnp.float32)
            x = nn.tanh(nn.Dense(self.hidden, kernel_init=nn.initializers.orthogonal(2 ** 0.5),
                                 name="mlp1")(x))
            x = nn.tanh(nn.Dense(self.hidden, kernel_init=nn.initializers.orthogonal(2 ** 0.5),
                                 name="mlp2")(x))
        elif self.torso == "cnn":
            if obs.shape[-2] % 2 or obs.shape[-1] % 2:
                raise ValueError(f"ActorCritic needs an even frame size, got {obs.shape[-2:]}")
            x = obs.astype(jnp.float32) * (1.0 / 255.0)
            x = nn.relu(nn.Dense(self.channels[0], name="conv1")(patches(space_to_depth(x), 2, 1)))
            x = nn.relu(nn.Dense(self.channels[1], name="conv2")(patches(x, 3, 2)))
            x = x.reshape(x.shape[:-3] + (-1,))
            x = nn.relu(nn.Dense(self.hidden, name="torso")(x))
        else:
            raise ValueError(f"ActorCritic torso {self.torso!r} is not one of ['cnn', 'mlp']")
        logits = tuple(nn.Dense(n, kernel_init=nn.initializers.orthogonal(0.01), name=f"pi{i}")(x)
                       for i, n in enumerate(self.action_nvec))
        value = nn.Dense(1, kernel_init=nn.initializers.orthogonal(1.0), name="value")(x)[..., 0]
        return logits, value


def torso_for(observation: str) -> str:
    """The torso of an env ``observation``: the CNN on pixels, the MLP on vectors."""
    return "cnn" if observation == "pixels" else "mlp"


def make_network(cfg, env_cfg) -> ActorCritic:
    """The ``ActorCritic`` of a ``PPOConfig`` on an ``EnvConfig`` (heads, torso, sizes)."""
    return ActorCritic(action_nvec=ACTION_NVEC[env_cfg.action_mode], channels=tuple(cfg.channels),
                       hidden=cfg.hidden, torso=torso_for(env_cfg.observation))
