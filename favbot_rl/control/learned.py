"""Trained policies as controllers: a run directory of ``favbot-rl train`` or a shipped policy.

A policy is the JAX PPO's ``ActorCritic`` acting greedily (the most likely action of each
head) on the env's observation (the 30x40 frame, or the ``class`` / ``bearing`` vector its
env config names). Two sources, one loader (``load_policy``):

* a **run directory** (``favbot-rl train --out DIR``): ``config.yaml`` (the ``PPOConfig``),
  ``env_config.yaml`` and ``checkpoints/`` (the latest checkpoint's params are used; or
  give one checkpoint, ``DIR/checkpoints/ckpt_00000100.npz``);
* an **SB3 run directory** (``favbot-rl train --algo ppo-sb3|dqn-sb3``) or shipped SB3 policy:
  its greedy action rebuilt in JAX (``favbot_rl.control.sb3_policy``);
* a **shipped policy** ``favbot_rl/data/policies/<name>/``: ``config.yaml``,
  ``env_config.yaml``, ``params/`` (a ``favbot_rl.agents.checkpoint`` directory holding only the
  network params), ``learning_curve.json`` and ``info.json`` (what it is, how it was trained
  and evaluated). ``export_policy`` writes one from a run directory.

Whatever head the policy has, its action becomes the ``duration``-mode env action ``(k, j)``
that ``favbot_rl.analysis.evaluate`` drives: a frequency+duration head gives ``(k, j)`` directly; a
frequency-only head gives ``k`` with ``j`` from the policy's env config ``duration_s`` (its
fixed actuation time); a flat head (``Discrete(5000)``) gives ``divmod(a, 50)``; a modes
head (``Discrete(4)``) gives the (frequency, duration) of that mode in its ``modes_table``.

A recurrent policy (``PPOConfig.recurrent``: ``agents.networks.RecurrentActorCritic``) keeps
a GRU state per episode: its controller has ``init_memory`` (zeros at the episode's start)
and an ``act`` that takes and returns that state, so the closed loop carries it across the
episode's cycles. Its ``info.json`` says ``"recurrent": true`` and its ``"gru_size"``.
"""

from __future__ import annotations

import json
import shutil
from pathlib import Path
from typing import Any, NamedTuple

import jax
import jax.numpy as jnp
import numpy as np

from favbot_rl.actuation import ACTION_NVEC, N_DURATION, encode_setting
from favbot_rl.agents import checkpoint, ppo
from favbot_rl.agents.config import load_ppo_config, resolve_env_config
from favbot_rl.agents.networks import make_network
from favbot_rl.config import DATA_ROOT, save
from favbot_rl.control.sb3_policy import greedy_sb3_action, is_sb3_policy_dir, load_sb3
from favbot_rl.control.table import Controller, mode_actions, oracle_classify
from favbot_rl.envs.config import OBS_VECTOR_SIZE, load_env_config
from favbot_rl.io import atomic_write_json

POLICY_ROOT = DATA_ROOT / "policies"


class LoadedPolicy(NamedTuple):
    name: str                 # shipped name, or the run directory's path
    params: Any               # flax params
    cfg: Any                  # PPOConfig
    env_cfg: Any              # EnvConfig it was trained on
    info: dict                # info.json of a shipped policy ({} for a run directory)


def shipped_policies() -> list[str]:
    """Names of the policies shipped under ``favbot_rl/data/policies/``."""
    if not POLICY_ROOT.exists():
        return []
    return sorted(p.name for p in POLICY_ROOT.iterdir() if (p / "config.yaml").exists())


def is_sb3(pol: LoadedPolicy) -> bool:
    """A Stable-Baselines3 policy (``favbot_rl.control.sb3_policy``), not the JAX PPO's."""
    return getattr(pol.cfg, "algo", None) in ("ppo-sb3", "dqn-sb3")


def _network(cfg, env_cfg):

    return make_network(cfg, env_cfg)


def _params_template(network, cfg, env_cfg):
    """The abstract params (shapes) of a policy's network."""
    obs = _obs_template(env_cfg)
    if getattr(cfg, "recurrent", False):
        prev = jnp.full((1, 1, len(network.action_nvec)), -1, jnp.int32) if network.prev_action else None
        return jax.eval_shape(network.init, jax.random.PRNGKey(0), obs[None],
                              jnp.zeros((1, cfg.gru_size), jnp.float32), jnp.zeros((1, 1), bool), prev)
    return jax.eval_shape(network.init, jax.random.PRNGKey(0), obs)


def _obs_template(env_cfg) -> jnp.ndarray:
    """A batch of one zero observation of the env config's kind (for param shapes)."""
    if env_cfg.observation == "pixels":
        return jnp.zeros((1, 30, 40), jnp.uint8)

    return jnp.zeros((1, OBS_VECTOR_SIZE[env_cfg.observation]), jnp.float32)


def _load_configs(directory: Path):

    cfg = load_ppo_config(directory / "config.yaml")
    env_path = directory / "env_config.yaml"
    if env_path.exists():
        env_cfg = load_env_config(env_path)
    else:
        env_cfg = resolve_env_config(cfg)
    return cfg, env_cfg


def load_policy(name_or_path: str | Path) -> LoadedPolicy:
    """A shipped policy by name, or a run / policy directory by path; ``ValueError`` (listing
    the shipped policies) when neither exists."""

    text = str(name_or_path)
    path = Path(text)
    ckpt = None
    if path.suffix == ".npz" and path.parent.name == "checkpoints" and path.exists():
        ckpt, path = path, path.parent.parent      # one checkpoint of a run directory
    if text in shipped_policies():
        directory, shipped = POLICY_ROOT / text, True
    elif path.is_dir() and (path / "config.yaml").exists():
        directory, shipped = path, (path / "params").is_dir() or (path / "sb3_policy.npz").is_file()
    else:
        raise ValueError(f"no policy {text!r}: not a shipped policy nor a run directory "
                         f"(config.yaml + checkpoints/); shipped policies: {shipped_policies()}")
    if is_sb3_policy_dir(directory):          # an SB3 run or shipped SB3 policy (cfg: SB3Config)
        params, cfg, env_cfg, info = load_sb3(directory)
        name = text if shipped and text in shipped_policies() else str(directory)
        return LoadedPolicy(name=name, params=params, cfg=cfg, env_cfg=env_cfg, info=info)
    cfg, env_cfg = _load_configs(directory)
    network = _network(cfg, env_cfg)
    params_t = _params_template(network, cfg, env_cfg)
    if shipped:
        params, _ = checkpoint.restore(directory / "params", params_t)
        info_path = directory / "info.json"
        info = json.loads(info_path.read_text()) if info_path.exists() else {}
    else:

        if checkpoint.latest(directory / "checkpoints") is None:
            raise ValueError(f"policy run directory {directory} has no checkpoint "
                             "(checkpoints/latest.json)")
        trainer = ppo.make_trainer(cfg, env_cfg)
        # the run state's structure (params, optimiser state, env state, key, update), abstract
        template = jax.eval_shape(trainer.init, jax.random.PRNGKey(cfg.seed))
        runner, _ = checkpoint.restore(ckpt or directory / "checkpoints", template)
        params, info = runner.params, {}
    name = text if shipped and text in shipped_policies() else str(ckpt or directory)
    return LoadedPolicy(name=name, params=params, cfg=cfg, env_cfg=env_cfg, info=info)


def greedy_env_action(network, env_cfg):
    """``act(params, obs (..., *obs_shape)) -> int32 (..., 2)``: the greedy duration-mode
    action ``(k, j)`` of ``network``, whatever its head (a ``modes`` head: the setting of
    that mode in the policy's ``modes_table``)."""
    decode = _greedy_decoder(env_cfg)

    def act(params, obs):
        return decode(network.apply(params, obs)[0])
    return act


def greedy_recurrent_env_action(network, env_cfg):
    """``act(params, obs (N, *obs_shape), hidden) -> (int32 (N, 2), hidden')``: one greedy step
    of a ``RecurrentActorCritic``; ``hidden`` is its GRU state ``(N, H)`` (zeros at an episode's
    start) or, for a network that reads the previous action, ``(GRU state, previous action
    (N, n_components) int32, -1 at an episode's start)``. The action as ``greedy_env_action``'s."""
    decode = _greedy_decoder(env_cfg, raw=True)

    def act(params, obs, hidden):
        reset = jnp.zeros((1, obs.shape[0]), bool)
        if network.prev_action:
            h, prev = hidden
            logits, _, h = network.apply(params, obs[None], h, reset, prev[None])
            env_action, raw = decode(tuple(lg[0] for lg in logits))
            return env_action, (h, raw)
        logits, _, hidden = network.apply(params, obs[None], hidden, reset)
        return decode(tuple(lg[0] for lg in logits))[0], hidden
    return act


def _greedy_decoder(env_cfg, raw: bool = False):
    """``decode(logits per head) -> int32 (..., 2)``: the greedy duration-mode action (``raw``:
    ``(that, the per-head argmax (..., n_components))``, the network's own action)."""
    mode = env_cfg.action_mode
    if mode == "modes":
        settings = jnp.asarray(mode_actions(env_cfg.modes_table))        # (4, 2), Mode order
    elif mode == "frequency":   # the fixed duration as its duration index (validated)
        j_fixed = int(encode_setting(1, env_cfg.duration_s)[1])

    def env_action(a):
        if mode == "modes":
            return settings[a[0]]
        if mode == "duration":
            k, j = a
        elif mode == "duration_flat":
            k, j = a[0] // N_DURATION, a[0] % N_DURATION
        else:
            k, j = a[0], jnp.full_like(a[0], j_fixed)
        return jnp.stack([k, j], axis=-1)

    def decode(logits):
        a = [jnp.argmax(lg, axis=-1).astype(jnp.int32) for lg in logits]
        return (env_action(a), jnp.stack(a, axis=-1)) if raw else env_action(a)
    return decode


def policy_controller(name_or_path: str | Path):
    """(``Controller`` with an ``act``, ``LoadedPolicy``) for ``favbot_rl.analysis.evaluate``;
    a recurrent policy's controller has ``init_memory`` (its GRU state, zeros per episode)."""
    pol = load_policy(name_or_path)
    if is_sb3(pol):                           # its network in JAX: greedy on the frame
        act_sb3 = greedy_sb3_action(pol.cfg.algo, pol.env_cfg.action_mode, _greedy_decoder(pol.env_cfg))

        def sb3_act(env, state, params, key):
            return act_sb3(params, state.obs)
        return Controller(name=f"policy:{pol.name}", classify=oracle_classify, params=pol.params,
                          act=sb3_act), pol
    network = _network(pol.cfg, pol.env_cfg)
    init_memory = None
    if getattr(pol.cfg, "recurrent", False):
        step = greedy_recurrent_env_action(network, pol.env_cfg)
        size = pol.cfg.gru_size

        def controller_act(env, state, params, key, memory):
            return step(params, state.obs, memory)

        n_heads = len(ACTION_NVEC[pol.env_cfg.action_mode])

        def init_memory(n):
            h = jnp.zeros((n, size), jnp.float32)
            return (h, jnp.full((n, n_heads), -1, jnp.int32)) if network.prev_action else h
    else:
        act = greedy_env_action(network, pol.env_cfg)

        def controller_act(env, state, params, key):
            return act(params, state.obs)
    # classify: the true class, recorded only (search cycles = cycles with the star out of view)
    ctrl = Controller(name=f"policy:{pol.name}", classify=oracle_classify, params=pol.params,
                      act=controller_act, init_memory=init_memory)
    return ctrl, pol


def export_policy(run_dir: str | Path, out: str | Path, info: dict | None = None) -> Path:
    """Write a shipped-policy directory ``out`` from a run directory (latest checkpoint) or
    one of its checkpoints (``.npz``); the learning curve up to that checkpoint."""

    run_dir, out = Path(run_dir), Path(out)
    pol = load_policy(run_dir)
    if run_dir.suffix == ".npz":
        ckpt_name, run_dir = run_dir.stem, run_dir.parent.parent
    else:
        ckpt_name = checkpoint.find_intact(run_dir / "checkpoints")[0].stem
    upto = int(ckpt_name.split("_")[1])
    out.mkdir(parents=True, exist_ok=True)
    save(pol.cfg, out / "config.yaml")
    save(pol.env_cfg, out / "env_config.yaml")
    if (out / "params").exists():
        shutil.rmtree(out / "params")
    params = jax.tree_util.tree_map(lambda x: np.asarray(x, np.float32), pol.params)
    checkpoint.save(out / "params", params, {"from": str(run_dir), "checkpoint": ckpt_name},
                    step=0, keep=1)
    keys = ("update", "env_steps", "episodes", "episode/return", "episode/success",
            "episode/time_s", "episode/energy_j", "episode/length", "perf/steps_per_s")
    rows = json.loads((run_dir / "metrics.json").read_text())["rows"] \
        if (run_dir / "metrics.json").exists() else []
    curve = [{k: r[k] for k in keys if k in r} for r in rows if r["update"] <= upto]
    atomic_write_json(out / "learning_curve.json", {"rows": curve})
    info = dict(info or {})
    if getattr(pol.cfg, "recurrent", False):   # say what a loader / the C export must carry
        info.update(recurrent=True, gru_size=int(pol.cfg.gru_size))
    atomic_write_json(out / "info.json", info)
    return out
