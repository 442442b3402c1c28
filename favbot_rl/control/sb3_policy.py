"""Stable-Baselines3 policies as JAX controllers (``evaluate``, ``compare``, ``benchmark``).

An SB3 policy of this package (``favbot-rl train --algo ppo-sb3|dqn-sb3``: ``CnnPolicy`` with
``favbot_rl.envs.adapters.sb3_vec_env.SmallImageCNN``) is a fixed, small network, so its greedy
action is rebuilt here in JAX from its weights and runs inside the same jitted closed loop as
every other controller (same episodes, physics, vision pause and success test; no host round
trip per cycle):

* the frame, ``uint8 (30, 40)``, as SB3 sees it: channel first (``VecTransposeImage``), scaled
  to [0, 1] (``normalize_images``);
* ``SmallImageCNN``: Conv(3x3, stride 2) -> ReLU -> Conv(3x3, stride 2) -> ReLU -> flatten in
  (C, H, W) order -> Linear -> ReLU;
* PPO: the policy MLP (``mlp_extractor.policy_net``, SB3's default Tanh after every layer),
  then ``action_net``: the logits of every action dimension side by side; the greedy action is
  the argmax of each dimension's slice (``predict(deterministic=True)``);
* DQN: ``q_net.q_net`` (ReLU between layers, none after the last): Q values; greedy = argmax.

Only the policy's tensors are read (the value net, the DQN target net and the optimiser are
not needed to act). Two sources:

* an **SB3 run directory**: ``config.yaml`` (``SB3Config``), ``env_config.yaml`` and
  ``sb3/manifest.json``; the model's safetensors are loaded only after the manifest's sha256
  check (``sb3_train.verify_run``), with ``safetensors.numpy`` (no torch, no pickle);
* a **shipped SB3 policy** ``favbot_rl/data/policies/<name>/``: ``config.yaml``,
  ``env_config.yaml``, ``sb3_policy.npz`` (the policy tensors under their SB3 names, read with
  ``allow_pickle=False``) and ``info.json`` (with the file's ``sha256``, checked on load).
  ``export_sb3_policy`` writes one from a run directory.

``tests/control/test_sb3_policy.py`` checks the JAX greedy action against SB3's own
``predict(deterministic=True)`` on frames from the env.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import jax
import jax.numpy as jnp
import numpy as np
from safetensors.numpy import load_file

from favbot_rl.actuation import ACTION_NVEC
from favbot_rl.agents.sb3_train import MODEL_FILE, load_sb3_config, verify_run
from favbot_rl.config import save
from favbot_rl.envs.config import load_env_config
from favbot_rl.io import atomic_write, atomic_write_json, sha256_file

SHIPPED_FILE = "sb3_policy.npz"       #: a shipped SB3 policy's tensors
_PPO_PREFIXES = ("pi_features_extractor.", "mlp_extractor.policy_net.", "action_net.")
_DQN_PREFIXES = ("q_net.features_extractor.", "q_net.q_net.")


def is_sb3_policy_dir(directory: str | Path) -> bool:
    """An SB3 run directory of this package, or a shipped SB3 policy."""
    d = Path(directory)
    return (d / MODEL_FILE).exists() or (d / SHIPPED_FILE).exists()


def _policy_tensors(state: dict[str, np.ndarray], algo: str) -> dict[str, np.ndarray]:
    prefixes = _PPO_PREFIXES if algo == "ppo-sb3" else _DQN_PREFIXES
    out = {k: np.asarray(v, np.float32) for k, v in state.items() if k.startswith(prefixes)}
    if not out:
        raise ValueError(f"no {algo} policy tensors (names starting {list(prefixes)}) among "
                         f"{sorted(state)[:6]}...")
    return out


def _sequential(tensors: dict[str, np.ndarray], prefix: str) -> list[tuple[np.ndarray, np.ndarray]]:
    """The (weight, bias) pairs of a torch ``Sequential``'s Linear/Conv layers, in order."""
    idx = sorted({int(k[len(prefix):].split(".")[0]) for k in tensors if k.startswith(prefix)})
    return [(tensors[f"{prefix}{i}.weight"], tensors[f"{prefix}{i}.bias"]) for i in idx]


def structure(tensors: dict[str, np.ndarray], algo: str) -> dict[str, Any]:
    """SB3 policy tensors by name -> the pytree ``greedy_logits`` takes (jnp arrays)."""
    fe = "pi_features_extractor." if algo == "ppo-sb3" else "q_net.features_extractor."
    conv = _sequential(tensors, fe + "cnn.")
    linear = _sequential(tensors, fe + "linear.")
    if algo == "ppo-sb3":
        mlp = _sequential(tensors, "mlp_extractor.policy_net.")
        head = (tensors["action_net.weight"], tensors["action_net.bias"])
    else:
        layers = _sequential(tensors, "q_net.q_net.")
        mlp, head = layers[:-1], layers[-1]
    if len(conv) != 2 or len(linear) != 1:
        raise ValueError(f"not a SmallImageCNN policy: {len(conv)} conv and {len(linear)} linear layers")
    to = lambda pairs: [(jnp.asarray(w), jnp.asarray(b)) for w, b in pairs]
    return {"conv": to(conv), "linear": to(linear)[0], "mlp": to(mlp), "head": to([head])[0]}


def logits(params: dict[str, Any], frames: jnp.ndarray, algo: str) -> jnp.ndarray:
    """``(N, n_logits)`` of SB3's network on ``uint8 (N, 30, 40)`` frames (PPO: action logits of
    every dimension side by side; DQN: Q values)."""
    x = frames.astype(jnp.float32)[:, None] / 255.0            # (N, 1, H, W), as VecTransposeImage + /255
    for w, b in params["conv"]:
        x = jax.lax.conv_general_dilated(x, w, window_strides=(2, 2), padding="VALID",
                                         dimension_numbers=("NCHW", "OIHW", "NCHW"))
        x = jax.nn.relu(x + b[None, :, None, None])
    x = x.reshape(x.shape[0], -1)                              # torch Flatten: (C, H, W) order
    w, b = params["linear"]
    x = jax.nn.relu(x @ w.T + b)
    act = jnp.tanh if algo == "ppo-sb3" else jax.nn.relu
    for w, b in params["mlp"]:
        x = act(x @ w.T + b)
    w, b = params["head"]
    return x @ w.T + b


def split_heads(lg: jnp.ndarray, action_mode: str) -> tuple[jnp.ndarray, ...]:
    """The logits of each action dimension (``ACTION_NVEC[action_mode]``)."""
    nvec = ACTION_NVEC[action_mode]
    if lg.shape[-1] != sum(nvec):
        raise ValueError(f"the policy has {lg.shape[-1]} outputs; action mode {action_mode!r} needs "
                         f"{sum(nvec)} ({list(nvec)})")
    cuts = np.cumsum(nvec)[:-1].tolist()
    return tuple(jnp.split(lg, cuts, axis=-1))


def _read(d: Path) -> tuple[dict[str, np.ndarray], Any, Any, dict]:
    """``(tensors, SB3Config, EnvConfig, info)`` of an SB3 run directory (its files checked
    against the manifest's sha256 before anything is read; ``info["step"]`` its saved step) or
    a shipped SB3 policy (its tensors against ``info.json``'s sha256)."""
    cfg = load_sb3_config(d / "config.yaml")
    env_cfg = load_env_config(d / "env_config.yaml")
    info_path = d / "info.json"
    info = json.loads(info_path.read_text()) if info_path.exists() else {}
    if (d / SHIPPED_FILE).exists():
        digest = sha256_file(d / SHIPPED_FILE)
        if info.get("sha256") != digest:
            raise ValueError(f"{d / SHIPPED_FILE}: sha256 {digest} does not match info.json's "
                             f"{info.get('sha256')!r}")
        with np.load(d / SHIPPED_FILE, allow_pickle=False) as z:
            tensors = {k: z[k] for k in z.files}
    else:
        manifest = verify_run(d)                      # sha256 of every file, before anything is read
        tensors = load_file(str(manifest["files"]["model"]))
        info = {**info, "step": int(manifest["step"])}
    if env_cfg.observation != "pixels":
        raise ValueError(f"SB3 policy {d}: observation {env_cfg.observation!r}; only 'pixels' is supported")
    return _policy_tensors(tensors, cfg.algo), cfg, env_cfg, info


def load_sb3(directory: str | Path) -> tuple[dict[str, Any], Any, Any, dict]:
    """``(params, SB3Config, EnvConfig, info)`` of an SB3 run directory or shipped SB3 policy
    (see the module doc); ``control.learned.load_policy`` wraps them as a ``LoadedPolicy``."""
    tensors, cfg, env_cfg, info = _read(Path(directory))
    return structure(tensors, cfg.algo), cfg, env_cfg, info


def greedy_sb3_action(algo: str, action_mode: str, decode):
    """``act(params, obs uint8 (..., 30, 40)) -> int32 (..., 2)``: the greedy action of each
    dimension, as ``decode`` (``control.learned``'s, per action mode) makes it an env action."""
    def act(params, obs):
        flat = obs.reshape((-1,) + obs.shape[-2:])
        a = decode(split_heads(logits(params, flat, algo), action_mode))
        return a.reshape(obs.shape[:-2] + (2,))
    return act


def export_sb3_policy(run_dir: str | Path, out: str | Path, info: dict | None = None) -> Path:
    """Write a shipped SB3 policy directory ``out`` from an SB3 run directory (its saved model):
    the configs, the policy tensors (``sb3_policy.npz``) and ``info.json`` with their sha256."""
    run_dir, out = Path(run_dir), Path(out)
    if (run_dir / SHIPPED_FILE).exists():
        raise ValueError(f"{run_dir} is a shipped SB3 policy, not an SB3 run directory")
    tensors, cfg, env_cfg, run_info = _read(run_dir)
    out.mkdir(parents=True, exist_ok=True)
    save(cfg, out / "config.yaml")
    save(env_cfg, out / "env_config.yaml")

    def write(tmp: str) -> None:
        with open(tmp, "wb") as fh:
            np.savez(fh, **tensors)
    path = atomic_write(out / SHIPPED_FILE, write)
    info = {**(info or {}), "algo": cfg.algo, "step": run_info["step"], "from": str(run_dir),
            "sha256": sha256_file(path)}
    atomic_write_json(out / "info.json", info)
    return out
