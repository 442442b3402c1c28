"""The no-pickle model files of an SB3 run (``sb3/``; see ``agents.sb3_train``, "No pickle").

Per save: ``model_<step>.safetensors`` (policy parameters), ``optim_<step>.safetensors`` +
``state_<step>.json`` (optimiser moments and hyper-parameters, step counts), optionally
``replay_<step>.npz`` (DQN replay buffer, plain arrays) and, last, ``manifest.json`` naming them
with their sha256 (the commit point). Loading verifies the manifest, then reads tensors and
arrays only (``safetensors``, ``np.load(allow_pickle=False)``).
"""

from __future__ import annotations

from pathlib import Path

from favbot_rl.io import atomic_write, atomic_write_json, sha256_file

MODEL_DIR = "sb3"                     #: the run's model files
MANIFEST = "manifest.json"            #: in MODEL_DIR: file names + sha256, written last
MODEL_FILE = f"{MODEL_DIR}/{MANIFEST}"  #: what marks a directory as an SB3 run of this package
#: SB3's own pickled files: never loaded; their presence without a manifest is refused
PICKLED_FILES = ("model.zip", "replay_buffer.pkl")


class UnsafeRunError(ValueError):
    """An SB3 run directory this package cannot prove it wrote (no pickle is ever loaded)."""



def _optim_split(sd: dict) -> tuple[dict, dict]:
    """A torch optimiser ``state_dict`` -> (tensors by flat name, JSON-safe rest)."""
    tensors, scalars = {}, {}
    for pid, st in sd["state"].items():
        for k, v in st.items():
            if hasattr(v, "detach"):
                tensors[f"{pid}.{k}"] = v.detach().clone().contiguous()
            else:
                scalars[f"{pid}.{k}"] = v
    groups = [{k: (list(v) if isinstance(v, tuple) else v) for k, v in g.items()} for g in sd["param_groups"]]
    return tensors, {"param_groups": groups, "scalars": scalars}


def _optim_join(tensors: dict, rest: dict) -> dict:
    state: dict = {}
    for name, v in list(tensors.items()) + list(rest["scalars"].items()):
        pid, k = name.split(".", 1)
        state.setdefault(int(pid), {})[k] = v
    groups = [{k: (tuple(v) if k == "betas" else v) for k, v in g.items()} for g in rest["param_groups"]]
    return {"state": state, "param_groups": groups}


_REPLAY_FIELDS = ("observations", "next_observations", "actions", "rewards", "dones", "timeouts")


def save_model(model, out: Path, cfg) -> Path:
    """Write the model as tensors + JSON into ``out/sb3/`` (no pickle), manifest last; returns
    the manifest. Every file is written atomically; the files of older saves are removed after
    the new manifest is in place, so a kill at any point leaves one complete, verifiable save."""
    import numpy as np
    from safetensors.torch import save_file

    d = Path(out) / MODEL_DIR
    d.mkdir(parents=True, exist_ok=True)
    step = int(model.num_timesteps)
    files: dict[str, Path] = {}
    # cloned: SB3 shares one features extractor between names, safetensors wants distinct tensors
    params = {k: v.detach().clone().contiguous() for k, v in model.policy.state_dict().items()}
    files["model"] = atomic_write(d / f"model_{step:010d}.safetensors", lambda t: save_file(params, t))
    otensors, orest = _optim_split(model.policy.optimizer.state_dict())
    files["optim"] = atomic_write(d / f"optim_{step:010d}.safetensors", lambda t: save_file(otensors, t))
    state = {"num_timesteps": step, "n_updates": int(getattr(model, "_n_updates", 0)),
             "episode_num": int(getattr(model, "_episode_num", 0)), "optim": orest}
    if cfg.algo == "dqn-sb3":
        state.update(n_calls=int(model._n_calls), exploration_rate=float(model.exploration_rate))
    files["state"] = atomic_write_json(d / f"state_{step:010d}.json", state)
    if cfg.algo == "dqn-sb3" and cfg.save_replay_buffer:
        rb = model.replay_buffer
        arrays = {k: getattr(rb, k) for k in _REPLAY_FIELDS if hasattr(rb, k)}
        arrays["pos_full"] = np.array([rb.pos, int(rb.full)], np.int64)

        def write_npz(tmp: str) -> None:
            with open(tmp, "wb") as fh:
                np.savez(fh, **arrays)
        files["replay"] = atomic_write(d / f"replay_{step:010d}.npz", write_npz)
    manifest = {"format": "favbot_rl.sb3/1", "algo": cfg.algo, "step": step,
                "files": {role: {"name": p.name, "sha256": sha256_file(p)} for role, p in files.items()}}
    path = atomic_write_json(d / MANIFEST, manifest)
    keep = {p.name for p in files.values()} | {MANIFEST}
    for old in d.iterdir():
        if old.name not in keep and not old.name.startswith("."):
            old.unlink(missing_ok=True)
    return path


def verify_run(run_dir: str | Path) -> dict:
    """The manifest of an SB3 run of this package, every file checked against its sha256;
    ``UnsafeRunError`` (one line naming the file and the problem) otherwise."""
    import json

    run_dir = Path(run_dir)
    d = run_dir / MODEL_DIR
    mpath = d / MANIFEST
    if not mpath.exists():
        pickled = [n for n in PICKLED_FILES if (run_dir / n).exists()]
        if pickled:
            raise UnsafeRunError(f"--resume {run_dir}: refusing {', '.join(pickled)} (SB3 pickle files run code "
                                 f"when loaded); this package resumes only from the {MODEL_DIR}/{MANIFEST} "
                                 f"it writes with every save")
        raise UnsafeRunError(f"--resume {run_dir}: no SB3 run there (needs config.yaml and {MODEL_FILE})")
    try:
        manifest = json.loads(mpath.read_text())
        files = manifest["files"]
        entries = {role: (files[role]["name"], files[role]["sha256"]) for role in files}
        step, algo = int(manifest["step"]), manifest["algo"]
    except (ValueError, KeyError, TypeError, AttributeError) as exc:
        raise UnsafeRunError(f"{mpath}: not a valid manifest ({type(exc).__name__}: {exc})") from None
    for role in ("model", "optim", "state"):
        if role not in entries:
            raise UnsafeRunError(f"{mpath}: no {role!r} file listed")
    out = {"step": step, "algo": algo, "files": {}}
    for role, (name, digest) in entries.items():
        p = d / str(name)
        if Path(str(name)).name != name or not p.is_file():
            raise UnsafeRunError(f"{mpath}: {role} file {name!r} is missing or not a plain name in {d}")
        if sha256_file(p) != digest:
            raise UnsafeRunError(f"{p}: sha256 differs from {mpath} (modified or corrupt); refusing to load it")
        out["files"][role] = p
    return out


def restore(model, found: dict, algo: str) -> None:
    """Load a verified save (``verify_run``'s result) into ``model``, built for ``algo`` as the
    save was: policy tensors, optimiser state, step counts and, for DQN, the replay buffer."""
    import json

    import numpy as np
    from safetensors.torch import load_file

    files = found["files"]
    try:
        model.policy.load_state_dict(load_file(str(files["model"])))
        state = json.loads(files["state"].read_text())
        model.policy.optimizer.load_state_dict(_optim_join(load_file(str(files["optim"])), state["optim"]))
    except (RuntimeError, KeyError, ValueError) as exc:
        raise UnsafeRunError(f"{files['model']}: does not match this run's model "
                             f"({str(exc).splitlines()[0][:200]})") from None
    model.num_timesteps = int(state["num_timesteps"])
    model._n_updates = int(state.get("n_updates", 0))
    model._episode_num = int(state.get("episode_num", 0))
    if algo == "dqn-sb3":
        model._n_calls = int(state.get("n_calls", 0))
        model.exploration_rate = float(state.get("exploration_rate", model.exploration_rate))
        if "replay" in files:
            rb = model.replay_buffer
            with np.load(files["replay"], allow_pickle=False) as data:
                for k in _REPLAY_FIELDS:
                    if k in data.files and hasattr(rb, k):
                        if data[k].shape != getattr(rb, k).shape:
                            raise UnsafeRunError(f"{files['replay']}: {k} has shape {data[k].shape}, "
                                                 f"this run's buffer {getattr(rb, k).shape}")
                        setattr(rb, k, data[k].astype(getattr(rb, k).dtype))
                rb.pos, rb.full = int(data["pos_full"][0]), bool(data["pos_full"][1])
