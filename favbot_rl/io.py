"""Atomic file writes: results and checkpoints are never left half-written."""

from __future__ import annotations

import hashlib
import json
import os
import tempfile
from pathlib import Path
from typing import Any, Callable


def atomic_write(path: str | Path, write: Callable[[str], None]) -> Path:
    """Call ``write(tmp_path)`` then rename the temp file onto ``path``."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    os.close(fd)
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(tmp, 0o666 & ~umask)   # mkstemp makes 0600; results are ordinary files
    try:
        write(tmp)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
    return path


def atomic_write_text(path: str | Path, text: str) -> Path:
    def _write(tmp: str) -> None:
        with open(tmp, "w", encoding="utf-8") as fh:
            fh.write(text)
    return atomic_write(path, _write)


def atomic_write_json(path: str | Path, obj: Any) -> Path:
    return atomic_write_text(path, json.dumps(obj, indent=2, sort_keys=False) + "\n")


# ----------------------------------------------------------------------------- output folders
#: the marker file each command writes into the folder it claims: ``{"kind": ..., ...}``
RUN_MARKER = ".favbot-run.json"
#: what marks a folder written before markers existed as a training run
_TRAIN_SIGNS = ("checkpoints", "sb3", "model.zip")


class OutDirError(ValueError):
    """An output folder that cannot be written or belongs to another command; one line."""


def out_dir_kind(path: str | Path) -> str | None:
    """The command that claimed ``path`` (its marker), ``"train"`` for an unmarked training run,
    else None."""
    path = Path(path)
    marker = path / RUN_MARKER
    if marker.is_file():
        try:
            kind = json.loads(marker.read_text()).get("kind")
        except (ValueError, AttributeError, UnicodeDecodeError, OSError):
            kind = None
        return str(kind) if kind else "unknown"
    if path.is_dir() and any((path / s).exists() for s in _TRAIN_SIGNS):
        return "train"
    return None


def claim_out_dir(path: str | Path, kind: str, *, flag: str = "--out", resume: bool = False,
                  fresh: bool = False, mark: bool = True) -> Path:
    """Make sure ``path`` can receive the output of command ``kind`` before any work starts,
    then mark it as ``kind``'s (``RUN_MARKER``). Refuses, with one line (``OutDirError``): a
    file; a folder (or parent) that cannot be written; a folder claimed by another command
    (or an unmarked training run, for any other command); with ``fresh`` (a new training
    run), a non-empty folder not claimed by ``kind``. ``resume``: the folder must exist.
    ``mark=False``: check only, write no marker (e.g. rebuilding a summary in place)."""
    path = Path(path)
    if path.exists() and not path.is_dir():
        raise OutDirError(f"{flag} {path} is a file, not a folder; give a folder path")
    owner = out_dir_kind(path) if path.is_dir() else None
    if owner is not None and owner != kind:
        raise OutDirError(f"{flag} {path} holds a {owner!r} run; {kind} does not write into another "
                          f"command's folder: give a new {flag} (e.g. {path / kind})")
    if fresh and owner is None and path.is_dir() and any(p.name != RUN_MARKER for p in path.iterdir()):
        raise OutDirError(f"{flag} {path} is a non-empty folder that is not a {kind} run; give a new "
                          f"or empty {flag}")
    if resume and not path.is_dir():
        raise OutDirError(f"{flag} {path}: no such folder")
    probe = path
    while not probe.exists():
        probe = probe.parent
    if not probe.is_dir():
        raise OutDirError(f"{flag} {path}: {probe} is a file, not a folder")
    try:
        path.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=".write-test.", dir=path)
        os.close(fd)
        os.unlink(tmp)
        if mark and not (path / RUN_MARKER).exists():
            atomic_write_json(path / RUN_MARKER, {"kind": kind, "written_by": f"favbot-rl {kind}"})
    except OSError as exc:
        raise OutDirError(f"{flag} {path} is not writable ({exc.strerror or exc}); give a folder you can "
                          f"write to") from None
    return path


def check_out_file(path: str | Path, flag: str = "--out") -> Path:
    """Make sure the file ``path`` can be written (its folder created) before any work starts;
    ``OutDirError`` with one line otherwise. Nothing is written but the missing folders."""
    path = Path(path)
    if path.is_dir():
        raise OutDirError(f"{flag} {path} is a folder; give a file path")
    probe = path.parent
    while not probe.exists():
        probe = probe.parent
    if not probe.is_dir():
        raise OutDirError(f"{flag} {path}: {probe} is a file, not a folder")
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=".write-test.", dir=path.parent)
        os.close(fd)
        os.unlink(tmp)
    except OSError as exc:
        raise OutDirError(f"{flag} {path}: its folder is not writable ({exc.strerror or exc})") from None
    return path


def sha256_file(path: str | Path) -> str:
    """Hex sha256 of a file's bytes, read in 1 MiB blocks (checkpoint and run manifests)."""
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()
