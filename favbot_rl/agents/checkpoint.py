"""Checkpoints of a whole run state (any pytree): ``.npz`` arrays + ``.json`` metadata, no pickle.

Layout of a checkpoint directory::

    ckpt_00000010.npz    leaves of the pytree, named "000000", "000001", ... (np.savez)
    ckpt_00000010.json   {"leaves": [{"path", "shape", "dtype"}...], "sha256": ..., "meta": {...}}
    latest.json          {"name": "ckpt_00000010"}   (written last: the commit point)

Every file is written atomically (``favbot_rl.io.atomic_write``), ``latest.json`` after the
checkpoint it names, so a run killed at any moment leaves the previous checkpoint usable.
Typed PRNG keys are stored as their raw ``uint32`` key data. ``restore`` needs a template of
the same structure (e.g. ``jax.eval_shape(trainer.init, key)``) and refuses, naming the leaf,
any difference in paths, shapes or dtypes.
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path
from typing import Any

import jax
import numpy as np

from favbot_rl.io import atomic_write, atomic_write_json


class CheckpointError(ValueError):
    """A checkpoint is missing, corrupt, or does not match the run it is restored into."""


def _is_key(x) -> bool:
    return hasattr(x, "dtype") and jax.dtypes.issubdtype(x.dtype, jax.dtypes.prng_key)


def _flatten(tree) -> tuple[list[str], list[Any]]:
    leaves = jax.tree_util.tree_flatten_with_path(tree)[0]
    return [jax.tree_util.keystr(p) for p, _ in leaves], [x for _, x in leaves]


def _sha256(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def save(directory: str | Path, tree, meta: dict, *, step: int | None = None, keep: int = 2) -> Path:
    """Write ``tree`` (+ JSON-safe ``meta``) as a new checkpoint; keep the ``keep`` newest."""
    directory = Path(directory)
    step = int(meta.get("update", 0)) if step is None else int(step)
    name = f"ckpt_{step:08d}"
    paths, leaves = _flatten(tree)
    arrays, records = {}, []
    for i, (p, x) in enumerate(zip(paths, leaves)):
        key = _is_key(x)
        a = np.asarray(jax.random.key_data(x) if key else x)
        arrays[f"{i:06d}"] = a
        records.append({"path": p, "shape": list(a.shape), "dtype": str(a.dtype), "prng_key": key})

    def write_npz(tmp: str) -> None:
        with open(tmp, "wb") as fh:
            np.savez(fh, **arrays)

    npz = atomic_write(directory / f"{name}.npz", write_npz)
    atomic_write_json(directory / f"{name}.json", {"leaves": records, "sha256": _sha256(npz), "meta": meta})
    atomic_write_json(directory / "latest.json", {"name": name})
    kept = sorted(directory.glob("ckpt_*.json"))
    for old in kept[:-keep] if keep > 0 else []:
        if old.stem != name:
            old.unlink(missing_ok=True)
            old.with_suffix(".npz").unlink(missing_ok=True)
    return npz


def latest(directory: str | Path) -> Path | None:
    """The ``.npz`` of the newest complete checkpoint in ``directory``, or None."""
    ptr = Path(directory) / "latest.json"
    if not ptr.exists():
        return None
    name = json.loads(ptr.read_text())["name"]
    return Path(directory) / f"{name}.npz"


def restore(path: str | Path, template) -> tuple[Any, dict]:
    """Load a checkpoint (a checkpoint directory's latest, or an ``.npz``) into ``template``'s
    structure; returns ``(tree, meta)``."""
    path = Path(path)
    if path.suffix != ".npz":  # a checkpoint directory
        found = latest(path)
        if found is None:
            raise CheckpointError(f"no checkpoint in {path} (no latest.json)")
        path = found
    if not path.exists() or not path.with_suffix(".json").exists():
        raise CheckpointError(f"checkpoint {path} or its .json is missing")
    info = json.loads(path.with_suffix(".json").read_text())
    if _sha256(path) != info["sha256"]:
        raise CheckpointError(f"checkpoint {path} is corrupt (sha256 differs from its .json)")
    paths, tleaves = _flatten(template)
    records = info["leaves"]
    if [r["path"] for r in records] != paths:
        missing = sorted(set(paths) - {r["path"] for r in records})
        extra = sorted({r["path"] for r in records} - set(paths))
        raise CheckpointError(f"checkpoint {path} does not match this run's state: "
                              f"missing {missing[:5]}, unexpected {extra[:5]}")
    leaves = []
    with np.load(path, allow_pickle=False) as data:
        for i, (rec, t) in enumerate(zip(records, tleaves)):
            a = data[f"{i:06d}"]
            if rec["prng_key"]:
                x = jax.random.wrap_key_data(a, impl=jax.random.key_impl(t) if hasattr(t, "dtype") else None)
                tshape = tuple(t.shape)
                if tuple(x.shape) != tshape:
                    raise CheckpointError(f"{rec['path']}: key shape {x.shape}, expected {tshape}")
            else:
                tshape, tdtype = tuple(np.shape(t)), np.dtype(t.dtype)
                if a.shape != tshape or a.dtype != tdtype:
                    raise CheckpointError(f"{rec['path']}: saved {a.shape} {a.dtype}, "
                                          f"this run expects {tshape} {tdtype}")
                x = jax.numpy.asarray(a)
            leaves.append(x)
    treedef = jax.tree_util.tree_structure(template)
    return jax.tree_util.tree_unflatten(treedef, leaves), info["meta"]
