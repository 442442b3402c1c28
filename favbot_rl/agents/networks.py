"""The actor-critic: a small strided CNN on the 30x40 frame (or a 2-layer MLP on a vector
observation), one categorical head per action component (frequency; frequency x duration,
factorised; or the table's 4 modes), and a value head. ``RecurrentActorCritic`` puts a GRU
between the torso and the heads (``PPOConfig.recurrent``: a policy with memory; why a GRU: its
docstring).

The convolutions are written as patch extraction + one matmul (``patches`` + ``nn.Dense``):
on CPU, XLA's native convolution with a single input channel is slower in training
(``benchmarks/train_throughput.py`` measures it). The first layer, 4x4 stride 2, is computed as a
space-to-depth by 2 followed by a 2x2 stride-1 patch: the same linear map, with 4 slices
instead of 16.
"""

from __future__ import annotations

import flax.linen as nn
import jax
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
        x = _features(obs, self.channels, self.hidden, self.torso)
        return _heads(x, self.action_nvec)


def _features(obs, channels: tuple[int, int], hidden: int, torso: str) -> jnp.ndarray:
    """The torso (its layers named ``conv1``, ``conv2``, ``torso`` or ``mlp1``, ``mlp2`` in the
    calling module): ``obs (..., *obs_shape) -> (..., hidden)``."""
    if torso == "mlp":
        x = obs.astype(jnp.float32)
        x = nn.tanh(nn.Dense(hidden, kernel_init=nn.initializers.orthogonal(2 ** 0.5), name="mlp1")(x))
        x = nn.tanh(nn.Dense(hidden, kernel_init=nn.initializers.orthogonal(2 ** 0.5), name="mlp2")(x))
    elif torso == "cnn":
        if obs.shape[-2] % 2 or obs.shape[-1] % 2:
            raise ValueError(f"ActorCritic needs an even frame size, got {obs.shape[-2:]}")
        x = obs.astype(jnp.float32) * (1.0 / 255.0)
        x = nn.relu(nn.Dense(channels[0], name="conv1")(patches(space_to_depth(x), 2, 1)))
        x = nn.relu(nn.Dense(channels[1], name="conv2")(patches(x, 3, 2)))
        x = x.reshape(x.shape[:-3] + (-1,))
        x = nn.relu(nn.Dense(hidden, name="torso")(x))
    else:
        raise ValueError(f"ActorCritic torso {torso!r} is not one of ['cnn', 'mlp']")
    return x


def _heads(x, action_nvec: tuple[int, ...]):
    """``(logits per component, value)`` of features ``x (..., d)`` (layers ``pi<i>``, ``value``)."""
    logits = tuple(nn.Dense(n, kernel_init=nn.initializers.orthogonal(0.01), name=f"pi{i}")(x)
                   for i, n in enumerate(action_nvec))
    value = nn.Dense(1, kernel_init=nn.initializers.orthogonal(1.0), name="value")(x)[..., 0]
    return logits, value


def gru_step(xg: jnp.ndarray, h: jnp.ndarray, kernel_h: jnp.ndarray, bias_h: jnp.ndarray) -> jnp.ndarray:
    """One GRU update, the equations of ``torch.nn.GRU`` (gates in the order r, z, n).

    ``xg (..., 3H)`` is the input's projection ``W_x x + b_x`` (computed for a whole sequence
    at once, outside the time loop); ``h (..., H)``; ``kernel_h (H, 3H)``, ``bias_h (3H,)``::

        r = sigmoid(xg_r + h W_hr + b_hr)       z = sigmoid(xg_z + h W_hz + b_hz)
        n = tanh(xg_n + r * (h W_hn + b_hn))    h' = (1 - z) * n + z * h
    """
    hg = h @ kernel_h + bias_h
    size = h.shape[-1]
    r = nn.sigmoid(xg[..., :size] + hg[..., :size])
    z = nn.sigmoid(xg[..., size:2 * size] + hg[..., size:2 * size])
    n = jnp.tanh(xg[..., 2 * size:] + r * hg[..., 2 * size:])
    return (1.0 - z) * n + z * h


class _GRUHidden(nn.Module):
    """The GRU's recurrent weights ``kernel (H, 3H)`` (orthogonal per gate) and ``bias (3H,)``."""
    size: int

    @nn.compact
    def __call__(self):
        ortho = nn.initializers.orthogonal()

        def init(key, shape, dtype=jnp.float32):
            return jnp.concatenate([ortho(k, (self.size, self.size), dtype)
                                    for k in jax.random.split(key, 3)], axis=-1)
        return self.param("kernel", init, (self.size, 3 * self.size)), \
            self.param("bias", nn.initializers.zeros, (3 * self.size,))


class RecurrentActorCritic(nn.Module):
    """``(obs (T, N, *obs_shape), h (N, H), reset (T, N)) -> (logits, value, h_T)``: the
    ``ActorCritic`` torso, then a GRU of ``gru_size`` over time, then the same heads on the
    GRU's output (``logits`` ``(T, N, n)`` per component, ``value (T, N)``).

    Why a GRU and not a history of frames: the observation is a 30x40 frame, so a history of
    k frames multiplies the CNN's cost (the bulk of the step) by k, and adapting to an
    unknown robot (which frequency turns it which way, how far a drive goes) needs a memory
    of many control cycles, more than a short frame stack holds. The GRU reads each frame
    once and carries a ``gru_size``-float summary from cycle to cycle.

    ``reset[t]`` true zeroes the state before step t (an episode starts there).

    With ``prev_action`` the GRU also reads the previous step's action (``prev_action (T, N,
    n_components)`` int32, one-hot per head, -1 (all zeros) at an episode's first step), added
    to the input projection through ``gru_a`` (no bias): the input of RL^2-style adaptive agents.
    Without it a sampled action is unknown to the memory, so a probe whose effect appears
    cycles later (the star entering the view) cannot be credited to the frequency that made it. The GRU is
    written out (``gru_step``: torch's equations, fused gate matrices ``gru_x`` ``(hidden, 3H)``
    and ``gru_h`` ``(H, 3H)``) so that the input projection runs on the whole sequence in
    one matmul and only ``h @ gru_h`` is left inside the time loop; the C export
    (``bridge.export_policy``) writes the same equations.
    """
    action_nvec: tuple[int, ...]
    channels: tuple[int, int] = (8, 16)
    hidden: int = 64
    torso: str = "cnn"
    gru_size: int = 64
    prev_action: bool = False

    @nn.compact
    def __call__(self, obs, h, reset, prev_action=None):
        x = _features(obs, self.channels, self.hidden, self.torso)
        xg = nn.Dense(3 * self.gru_size, name="gru_x")(x)
        if self.prev_action:
            if prev_action is None:
                raise ValueError("RecurrentActorCritic(prev_action=True) needs prev_action (T, N, n_components)")
            xg = xg + nn.Dense(3 * self.gru_size, use_bias=False, name="gru_a")(
                prev_action_one_hot(prev_action, self.action_nvec))
        kernel_h, bias_h = _GRUHidden(self.gru_size, name="gru_h")()

        def step(h, inp):
            xg_t, reset_t = inp
            h = gru_step(xg_t, jnp.where(reset_t[..., None], 0.0, h), kernel_h, bias_h)
            return h, h

        h_last, hs = jax.lax.scan(step, h, (xg, reset.astype(bool)))
        logits, value = _heads(hs, self.action_nvec)
        return logits, value, h_last


def prev_action_one_hot(prev_action, action_nvec: tuple[int, ...]) -> jnp.ndarray:
    """``(..., n_components)`` int32 -> ``(..., sum(action_nvec))`` float32: one-hot per head,
    all zeros for -1 (no previous action: an episode's first step)."""
    return jnp.concatenate([jax.nn.one_hot(prev_action[..., i], n, dtype=jnp.float32)
                            for i, n in enumerate(action_nvec)], axis=-1)


def torso_for(observation: str) -> str:
    """The torso of an env ``observation``: the CNN on pixels, the MLP on vectors."""
    return "cnn" if observation == "pixels" else "mlp"


def make_network(cfg, env_cfg) -> ActorCritic | RecurrentActorCritic:
    """The network of a ``PPOConfig`` on an ``EnvConfig`` (heads, torso, sizes): a
    ``RecurrentActorCritic`` when ``cfg.recurrent``, else the memoryless ``ActorCritic``."""
    kw = dict(action_nvec=ACTION_NVEC[env_cfg.action_mode], channels=tuple(cfg.channels),
              hidden=cfg.hidden, torso=torso_for(env_cfg.observation))
    if getattr(cfg, "recurrent", False):
        return RecurrentActorCritic(**kw, gru_size=cfg.gru_size,
                                    prev_action=bool(getattr(cfg, "gru_prev_action", False)))
    return ActorCritic(**kw)
