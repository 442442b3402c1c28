"""gymnasium adapters of ``FavbotEnv``: a single ``gymnasium.Env`` and a JAX-batched ``VectorEnv``.

Both validate actions on the host (``ValueError`` naming the value and the space) and jit
their step once per env config: the compiled functions are cached per ``EnvConfig`` (and
batch size), so ``gymnasium.make`` twice with the same config does not recompile. The
batched kernels here are shared with the Stable-Baselines3 adapter (``sb3_env``).
"""

from __future__ import annotations

import functools
import math
from typing import Any, NamedTuple

import gymnasium as gym
import jax
import jax.numpy as jnp
import numpy as np
from gymnasium.vector import AutoresetMode
from gymnasium.vector.utils import batch_space

from favbot_rl.envs.adapters.spaces import (  # noqa: F401
    BOOL_KEYS,
    INFO_KEYS,
    _typed_metrics,
    action_space,
    channel_fn,
    check_action,
    check_batch_actions,
    observation_space,
    resolve_config,
)
from favbot_rl.envs.batch import select_envs
from favbot_rl.envs.config import EnvConfig
from favbot_rl.envs.core import FavbotEnv
from favbot_rl.envs.scenario import Generator
from favbot_rl.envs.wrappers import AutoReset

#: One env step is one ~4.6-s control cycle; videos play it at this rate.
RENDER_FPS = 4


# ----------------------------------------------------------------------------- compiled kernels
class Observed(NamedTuple):
    """What a reset hands to the host (one env, or a batch)."""
    obs: Any        # the adapters' observation layout (frames with a channel axis)
    metrics: dict   # ``_typed_metrics``
    pose: Any       # (..., 3) robot pose
    target: Any     # (..., 3) the active star placement


class Stepped(NamedTuple):
    """What a step hands to the host (one env, or a batch)."""
    obs: Any
    reward: Any
    terminated: Any
    truncated: Any
    metrics: dict
    pose: Any
    target: Any


class SameStepped(NamedTuple):
    """A SAME_STEP auto-reset step (SB3): after a done step ``obs`` is the next episode's."""
    obs: Any
    reward: Any
    done: Any
    truncated: Any
    terminal_obs: Any       # the finished episode's last observation
    metrics: dict
    episode_success: Any


class SingleKernels:
    """Jitted unbatched ``reset(key)`` and ``step(sim, action)`` of one env (no auto-reset)."""

    def __init__(self, env: FavbotEnv):
        self.env = env
        chan = channel_fn(env)

        def reset(key):
            state = env.reset(key)
            sim = state.pipeline_state
            return sim, Observed(chan(state.obs), _typed_metrics(state.metrics), sim.pose, env.target(sim))

        def step(sim, action):
            tr = env.transition(sim, action)
            sim = tr.sim
            return sim, Stepped(chan(env.observe(sim)), tr.reward, tr.terminated, tr.truncated,
                                _typed_metrics(tr.metrics), sim.pose, env.target(sim))

        self.reset, self.step = jax.jit(reset), jax.jit(step)


class Carry(NamedTuple):
    """Device state of ``FavbotVectorEnv``."""
    sims: Any   # batched ``Sim`` (leading axis = env)
    hold: Any   # (num_envs,) bool: done at the previous step, so restarts at the next


class BatchKernels:
    """Jitted batched kernels of ``num_envs`` envs, shared by the gymnasium and SB3 adapters.

    ``reset(key) -> (AutoReset state, obs (n, rows, cols, 1))``: the same function for both
    adapters (one compile). ``next_step((sims, hold), actions)``: NEXT_STEP auto-reset (an
    env done at the previous call restarts now from a fresh scenario, reward 0, its action
    ignored); one camera render per step. ``same_step(state, actions)``: ``AutoReset``
    (SAME_STEP, with the terminal frame), for SB3.
    """

    def __init__(self, env: FavbotEnv, num_envs: int):
        self.env, self.num_envs = env, num_envs
        self.auto = auto = AutoReset(env, num_envs, terminal_obs=True)
        chan = channel_fn(env)

        def reset(key):
            state = auto.reset(key)
            return state, chan(state.obs)

        def next_step(carry, actions):
            sims, hold = carry
            tr = env.transition_batch(sims, actions, live=~hold)
            # an env done at the previous call restarts now, from the key its finished
            # episode hands on, through the same fresh-scenario reset as ``AutoReset``;
            # its transition above is discarded (action ignored, reward 0, not done)
            reset_keys = jax.vmap(lambda k: jax.random.split(k)[1])(sims.key)
            fresh = auto.fresh_sims(hold, reset_keys, sims)
            sims = select_envs(hold, fresh, tr.sim)
            metrics = select_envs(hold, jax.vmap(env.metrics_of)(fresh), tr.metrics)
            term, trunc = tr.terminated & ~hold, tr.truncated & ~hold
            obs = jax.vmap(env.observe)(sims)
            return Carry(sims, term | trunc), Stepped(chan(obs), jnp.where(hold, 0.0, tr.reward), term, trunc,
                                                     _typed_metrics(metrics), sims.pose,
                                                     jax.vmap(env.target)(sims))

        def same_step(state, actions):
            state = auto.step(state, actions)
            done = state.done > 0
            trunc = state.info["truncation"] > 0
            return state, SameStepped(chan(state.obs), state.reward, done, trunc,
                                      chan(state.info["terminal_obs"]), _typed_metrics(state.metrics),
                                      state.info["episode_success"] > 0)

        self.reset, self.next_step, self.same_step = jax.jit(reset), jax.jit(next_step), jax.jit(same_step)


@functools.lru_cache(maxsize=16)
def _core(cfg: EnvConfig) -> FavbotEnv:
    return FavbotEnv(cfg)


@functools.lru_cache(maxsize=16)
def _single_cached(cfg: EnvConfig) -> SingleKernels:
    return SingleKernels(_core(cfg))


@functools.lru_cache(maxsize=16)
def _batch_cached(cfg: EnvConfig, num_envs: int) -> BatchKernels:
    return BatchKernels(_core(cfg), num_envs)


def single_kernels(cfg: EnvConfig, generator: Generator | None = None) -> SingleKernels:
    """Cached per config; an injected generator gets its own (uncached) env."""
    return _single_cached(cfg) if generator is None else SingleKernels(FavbotEnv(cfg, generator))


def batch_kernels(cfg: EnvConfig, num_envs: int, generator: Generator | None = None) -> BatchKernels:
    """Cached per (config, batch size); an injected generator gets its own env."""
    if generator is None:
        return _batch_cached(cfg, num_envs)
    return BatchKernels(FavbotEnv(cfg, generator), num_envs)


def _to_host(tree):
    """numpy copies (writable, unlike ``device_get``'s views) in one transfer."""
    return jax.tree_util.tree_map(np.array, jax.device_get(tree))


def _seed_key(seed: int | None, np_random: np.random.Generator) -> jax.Array:
    if seed is None:
        seed = int(np_random.integers(0, 2**32 - 1, dtype=np.uint32))
    return jax.random.PRNGKey(seed)


# ----------------------------------------------------------------------------- rendering
class TopDown:
    """Host-side top-down frames (``favbot_rl.envs.viewer.render_topdown``) for one env config."""

    def __init__(self, env: FavbotEnv, size_px: int = 480):
        cam, sc = env.cam_cfg, env.cfg.scenario
        self.size_px = size_px
        self.frame_shape = (env.cam_static.rows, env.cam_static.cols)
        self.kw = dict(hfov_rad=math.radians(cam.hfov_deg), target_mode=cam.mode,
                       star_outer_cm=cam.star_outer_cm, card_half_width_cm=cam.card_half_width_cm)
        self.base_half_cm = sc.distance_cm[1] + sc.moves * sc.move_distance_cm[1] + 5.0

    def __call__(self, trail_xy, pose, target, frame) -> np.ndarray:
        from favbot_rl.envs.viewer import render_topdown

        trail_xy = np.asarray(trail_xy, np.float64).reshape(-1, 2)
        extent = max(self.base_half_cm, float(np.abs(trail_xy).max(initial=0.0)) + 5.0,
                     float(np.abs(np.asarray(target)[:2]).max()) + 5.0)
        half = 10.0 * math.ceil(extent / 10.0)  # grows in 10-cm steps if the robot wanders off
        frame = np.asarray(frame)
        # vector observations (class, bearing) have no frame: a blank grey inset
        frame = frame[..., 0] if frame.ndim == 3 else np.full(self.frame_shape, 128, np.uint8)
        return render_topdown(trail_xy, pose, target, frame, arena_half_cm=half,
                              size_px=self.size_px, **self.kw)


# ----------------------------------------------------------------------------- single env
class FavbotGymEnv(gym.Env):
    """FAVbot as a ``gymnasium.Env`` (ids ``favbot/FAVbot-v0``, ``favbot/FAVbotDuration-v0``,
    ``favbot/FAVbotDurationFlat-v0``, ``favbot/FAVbotModes-v0``).

    Observation: ``uint8 (30, 40, 1)``, the camera frame after the action (vibration off);
    with ``observation="class"`` / ``"bearing"`` a ``float32 (4,)`` vector (``FavbotEnv``,
    ``observation_space``).
    Action: ``Discrete(100)`` (``action_mode="frequency"``, (k + 1) kHz for ``duration_s``),
    ``MultiDiscrete([100, 50])`` (``"duration"``, (k + 1) kHz for (j + 1) x 100 ms),
    ``Discrete(5000)`` (``"duration_flat"``, (k, j) = divmod(a, 50)) or ``Discrete(4)``
    (``"modes"``, the ``modes_table``'s STRAIGHT, LEFT, RIGHT, SEARCH settings). Outside the space:
    ``ValueError``. Reward, termination (star reached) and truncation (mission time or
    battery) as ``FavbotEnv``; ``info`` holds ``INFO_KEYS`` (Python floats and bools) after
    ``reset`` and each ``step``. The JAX key lives in the env: ``reset(seed=s)`` restarts it
    from ``s``, later ``reset()`` calls continue it. Returns numpy, not JAX, arrays.
    ``render_mode="rgb_array"``: top-down view (480 x 480 x 3) with the trail and the
    camera frame inset.

    >>> import gymnasium
    >>> from favbot_rl.envs.registration import register_envs
    >>> ids = register_envs()  # `import favbot_rl` does this
    >>> env = gymnasium.make("favbot/FAVbot-v0", max_time_s=60.0)
    >>> obs, info = env.reset(seed=0)
    >>> obs, reward, terminated, truncated, info = env.step(4)   # 5 kHz for 1 s, then look
    >>> obs.shape, obs.dtype, info["time_s"] > 4.5
    ((30, 40, 1), dtype('uint8'), True)
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": RENDER_FPS}

    def __init__(self, config: str | EnvConfig = "default", render_mode: str | None = None,
                 generator: Generator | None = None, **overrides):
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode {render_mode!r} is not one of {self.metadata['render_modes']}")
        self.cfg = resolve_config(config, **overrides)
        self.kernels = single_kernels(self.cfg, generator)
        self.core = self.kernels.env
        self.observation_space = observation_space(self.core)
        self.action_space = action_space(self.core)
        self.render_mode = render_mode
        self._topdown = TopDown(self.core) if render_mode == "rgb_array" else None
        self._key: jax.Array | None = None
        self._sim = None
        self._last = None   # (obs, pose, target) on the host, for render()
        self._trail: list[np.ndarray] = []

    def _info(self, metrics: dict) -> dict:
        return {k: (bool(metrics[k]) if k in BOOL_KEYS else float(metrics[k])) for k in INFO_KEYS}

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        if seed is not None or self._key is None:
            self._key = _seed_key(seed, self.np_random)
        self._key, sub = jax.random.split(self._key)
        self._sim, out = self.kernels.reset(sub)
        out = jax.device_get(out)
        obs = np.array(out.obs)
        self._last, self._trail = (obs, out.pose, out.target), [out.pose[:2]]
        return obs, self._info(out.metrics)

    def step(self, action):
        action = check_action(action, self.action_space)
        if self._sim is None:
            raise gym.error.ResetNeeded("call reset() before step()")
        self._sim, out = self.kernels.step(self._sim, np.asarray(action, np.int32))
        out = jax.device_get(out)
        obs = np.array(out.obs)
        self._last = (obs, out.pose, out.target)
        if self._topdown is not None:
            self._trail.append(out.pose[:2])
        return obs, float(out.reward), bool(out.terminated), bool(out.truncated), self._info(out.metrics)

    def render(self):
        if self.render_mode is None:
            gym.logger.warn("render() called without render_mode; make the env with render_mode='rgb_array'")
            return None
        if self._last is None:
            raise gym.error.ResetNeeded("call reset() before render()")
        obs, pose, target = self._last
        return self._topdown(np.stack(self._trail), pose, target, obs)

    def close(self):
        self._sim = None


# ----------------------------------------------------------------------------- vector env
class FavbotVectorEnv(gym.vector.VectorEnv):
    """``num_envs`` FAVbots batched in one jitted JAX step (``gymnasium.make_vec(...,
    vectorization_mode="vector_entry_point")``).

    Spaces: ``single_observation_space`` / ``single_action_space`` as ``FavbotGymEnv``,
    batched along a leading axis. Auto-reset: NEXT_STEP (gymnasium's default), with a fresh
    scenario per episode: the step after a terminated/truncated one returns the new
    episode's first frame, reward 0, ``terminated = truncated = False``, and ignores that
    env's action. Returns JAX arrays (``metadata["jax"] = True``, like gymnasium's phys2d
    envs; ``gymnasium.wrappers.vector.JaxToNumpy`` / ``JaxToTorch`` convert them and need
    ``array-api-compat``, i.e. ``gymnasium[jax]``), or numpy arrays with ``to_numpy=True``
    (one host transfer per step; ``metadata["jax"]`` is then False). ``infos``:
    ``INFO_KEYS`` as arrays of shape ``(num_envs,)``, each with its ``_key`` mask (all
    True; on a reset step the values describe the new episode's start). Episode
    statistics: ``gymnasium.wrappers.vector.RecordEpisodeStatistics`` over numpy
    outputs. ``render_mode="rgb_array"``: one top-down frame per env, with its trail.
    Out-of-space actions raise ``ValueError`` naming the value, the env and the space.
    """

    metadata = {"autoreset_mode": AutoresetMode.NEXT_STEP, "jax": True,
                "render_modes": ["rgb_array"], "render_fps": RENDER_FPS}

    def __init__(self, num_envs: int = 1, config: str | EnvConfig = "default", render_mode: str | None = None,
                 generator: Generator | None = None, to_numpy: bool = False, **overrides):
        if num_envs < 1:
            raise ValueError(f"num_envs must be >= 1, got {num_envs}")
        self.to_numpy = to_numpy
        if to_numpy:
            self.metadata = {**type(self).metadata, "jax": False}
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode {render_mode!r} is not one of {self.metadata['render_modes']}")
        self.cfg = resolve_config(config, **overrides)
        self.num_envs = num_envs
        self.kernels = batch_kernels(self.cfg, num_envs, generator)
        self.core = self.kernels.env
        self.single_observation_space = observation_space(self.core)
        self.single_action_space = action_space(self.core)
        self.observation_space = batch_space(self.single_observation_space, num_envs)
        self.action_space = batch_space(self.single_action_space, num_envs)
        self.render_mode = render_mode
        self._topdown = TopDown(self.core) if render_mode == "rgb_array" else None
        self._key: jax.Array | None = None
        self._carry: Carry | None = None
        self._last = None
        self._trails: list[list[np.ndarray]] = []

    def _infos(self, metrics: dict) -> dict:
        infos = {}
        for k in INFO_KEYS:
            infos[k], infos[f"_{k}"] = metrics[k], np.ones(self.num_envs, np.bool_)
        return infos

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        if seed is not None or self._key is None:
            self._key = _seed_key(seed, self.np_random)
        self._key, sub = jax.random.split(self._key)
        state, obs = self.kernels.reset(sub)
        self._carry = Carry(state.pipeline_state, jnp.zeros((self.num_envs,), jnp.bool_))
        metrics = _typed_metrics(state.metrics)
        if self.to_numpy:
            obs, metrics = _to_host((obs, metrics))
        if self._topdown is not None:
            pose, target = jax.device_get((state.pipeline_state.pose, jax.vmap(self.core.target)(state.pipeline_state)))
            self._trails = [[p[:2]] for p in pose]
            self._last = (obs, pose, target)
        return obs, self._infos(metrics)

    def step(self, actions):
        if self._carry is None:
            raise gym.error.ResetNeeded("call reset() before step()")
        a = check_batch_actions(actions, self.single_action_space, self.num_envs)
        hold = self._carry.hold
        self._carry, out = self.kernels.next_step(self._carry, a)
        if self._topdown is not None:
            hold, pose, target = jax.device_get((hold, out.pose, out.target))
            for i, trail in enumerate(self._trails):
                if hold[i]:
                    trail.clear()
                trail.append(pose[i, :2])
            self._last = (out.obs, pose, target)
        obs, reward, term, trunc, metrics = out.obs, out.reward, out.terminated, out.truncated, out.metrics
        if self.to_numpy:
            obs, reward, term, trunc, metrics = _to_host((obs, reward, term, trunc, metrics))
        return obs, reward, term, trunc, self._infos(metrics)

    def render(self):
        if self.render_mode is None:
            gym.logger.warn("render() called without render_mode; use render_mode='rgb_array'")
            return None
        if self._last is None:
            raise gym.error.ResetNeeded("call reset() before render()")
        obs, pose, target = self._last
        obs = np.asarray(obs)
        return tuple(self._topdown(np.stack(self._trails[i]), pose[i], target[i], obs[i])
                     for i in range(self.num_envs))

    def close_extras(self, **kwargs):
        self._carry = None
