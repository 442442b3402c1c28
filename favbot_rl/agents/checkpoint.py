"""Checkpoints of a whole run state (any pytree): ``.npz`` arrays + ``.json`` metadata, no pickle.

Layout of a checkpoint directory::

    ckpt_00000010.npz    leaves of the pytree, named "000000", "000001", ... (np.savez)
    ckpt_00000010.json   {"leaves": [{"path", "shape", "dtype"}...], "sha256": ..., "meta": {...}}
    latest.json          {"name": "ckpt_00000010"}   (written last: the commit point)

Every file is written atomically (``favbot_rl.io.atomic_write``), ``latest.json`` after the
checkpoint it names, so a run killed at any moment leaves the previous checkpoint usable.
A checkpoint is intact when its ``.json`` parses, has every field, and its ``.npz`` matches
the recorded sha256; ``restore`` of a directory takes the newest intact one (``latest.json``'s
first, then the others newest first) and reports any it skipped; every error names the file
and what is wrong with it. Whatever must stay in step with the state (e.g. the learning
curve) goes into ``meta``: it is committed in the same step as the arrays.
Typed PRNG keys are stored as their raw ``uint32`` key data. ``restore`` needs a template of
the same structure (e.g. ``jax.eval_shape(trainer.init, key)``) and refuses, naming the leaf,
any difference in paths, shapes or dtypes.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import jax
import numpy as np

from favbot_rl.io import atomic_write, atomic_write_json, sha256_file


class CheckpointError(ValueError):
    """A checkpoint is missing, corrupt, or does not match the run it is restored into."""


def _is_key(x) -> bool:
    return hasattr(x, "dtype") and jax.dtypes.issubdtype(x.dtype, jax.dtypes.prng_key)


def _flatten(tree) -> tuple[list[str], list[Any]]:
    leaves = jax.tree_util.tree_flatten_with_path(tree)[0]
    return [jax.tree_util.keystr(p) for p, _ in leaves], [x for _, x in leaves]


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
    atomic_write_json(directory / f"{name}.json", {"leaves": records, "sha256": sha256_file(npz), "meta": meta})
    atomic_write_json(directory / "latest.json", {"name": name})
    kept = sorted(directory.glob("ckpt_*.json"))
    for old in kept[:-keep] if keep > 0 else []:
        if old.stem != name:
            old.unlink(missing_ok=True)
            old.with_suffix(".npz").unlink(missing_ok=True)
    return npz


def _read_json(path: Path, what: str = "checkpoint metadata") -> dict:
    try:
        data = json.loads(path.read_text())
    except FileNotFoundError:
        raise CheckpointError(f"{path}: missing ({what})") from None
    except (ValueError, UnicodeDecodeError) as exc:
        raise CheckpointError(f"{path}: corrupt JSON ({exc})") from None
    if not isinstance(data, dict):
        raise CheckpointError(f"{path}: corrupt {what} (expected a JSON object)")
    return data


def check(npz: str | Path) -> dict:
    """The ``.json`` record of the checkpoint ``npz`` if it is intact, else ``CheckpointError``
    naming the file and the problem."""
    npz = Path(npz)
    info = _read_json(npz.with_suffix(".json"))
    for field in ("leaves", "sha256", "meta"):
        if field not in info:
            raise CheckpointError(f"{npz.with_suffix('.json')}: no {field!r} field (not a checkpoint "
                                  f"of this package, or cut short)")
    if not npz.exists():
        raise CheckpointError(f"{npz}: missing (its .json is there)")
    if sha256_file(npz) != info["sha256"]:
        raise CheckpointError(f"{npz}: corrupt (sha256 differs from its .json)")
    return info


def candidates(directory: str | Path) -> list[Path]:
    """Checkpoint ``.npz`` paths of ``directory``: ``latest.json``'s first, then newest first."""
    directory = Path(directory)
    names = sorted({p.stem for p in directory.glob("ckpt_*.npz")} |
                   {p.stem for p in directory.glob("ckpt_*.json")}, reverse=True)
    ptr = directory / "latest.json"
    if ptr.exists():
        try:
            first = json.loads(ptr.read_text()).get("name")
        except (ValueError, AttributeError, UnicodeDecodeError):
            first = None
        if isinstance(first, str) and first in names:
            names.remove(first)
            names.insert(0, first)
    return [directory / f"{n}.npz" for n in names]


def find_intact(directory: str | Path) -> tuple[Path, dict, list[str]]:
    """``(npz, info, skipped)``: the newest intact checkpoint of ``directory`` and one line per
    newer one that was not (file and problem); ``CheckpointError`` if there is none."""
    directory = Path(directory)
    skipped = []
    for npz in candidates(directory):
        try:
            return npz, check(npz), skipped
        except CheckpointError as exc:
            skipped.append(str(exc))
    if not skipped:
        raise CheckpointError(f"no checkpoint in {directory} (no latest.json and no ckpt_*.npz)")
    raise CheckpointError(f"no intact checkpoint in {directory}: " + "; ".join(skipped))


def latest(directory: str | Path) -> Path | None:
    """The ``.npz`` of the newest intact checkpoint in ``directory``, or None."""
    try:
        return find_intact(directory)[0]
    except CheckpointError:
        return None


def restore(path: str | Path, template, *, report=None) -> tuple[Any, dict]:
    """Load a checkpoint (a checkpoint directory's newest intact one, or an ``.npz``) into
    ``template``'s structure; returns ``(tree, meta)``. ``report(line)`` is told which
    checkpoint a directory fell back to and why (default: nothing)."""
    path = Path(path)
    if path.suffix != ".npz":  # a checkpoint directory
        npz, info, skipped = find_intact(path)
        if skipped and report is not None:
            report(f"skipped {len(skipped)} damaged checkpoint(s) ({'; '.join(skipped)}); "
                   f"resuming from {npz.name}")
        path = npz
    else:
        info = check(path)
    paths, tleaves = _flatten(template)
    records = info["leaves"]
    try:
        saved_paths = [r["path"] for r in records]
    except (TypeError, KeyError):
        raise CheckpointError(f"{path.with_suffix('.json')}: corrupt 'leaves' field") from None
    if saved_paths != paths:
        missing = sorted(set(paths) - set(saved_paths))
        extra = sorted(set(saved_paths) - set(paths))
        saved_cfg = info["meta"].get("config", {}) if isinstance(info["meta"], dict) else {}
        hint = (f" (saved by a run of {saved_cfg.get('env_id')!r})" if saved_cfg.get("env_id") else "")
        raise CheckpointError(f"checkpoint {path} does not match this run's state{hint}: "
                              f"missing {missing[:5]}, unexpected {extra[:5]}")
    leaves = []
    with np.load(path, allow_pickle=False) as data:
        for i, (rec, t) in enumerate(zip(records, tleaves)):
            a = data[f"{i:06d}"]
            if rec["prng_key"]:
                x = jax.random.wrap_key_data(a, impl=jax.random.key_impl(t) if hasattr(t, "dtype") else None)
                tshape = tuple(t.shape)
                if tuple(x.shape) != tshape:
                    raise CheckpointError(f"{path}: {rec['path']}: key shape {x.shape}, expected {tshape}")
            else:
                tshape, tdtype = tuple(np.shape(t)), np.dtype(t.dtype)
                if a.shape != tshape or a.dtype != tdtype:
                    raise CheckpointError(f"{path}: {rec['path']}: saved {a.shape} {a.dtype}, "
                                          f"this run expects {tshape} {tdtype}")
                x = jax.numpy.asarray(a)
            leaves.append(x)
    treedef = jax.tree_util.tree_structure(template)
    return jax.tree_util.tree_unflatten(treedef, leaves), info["meta"]
