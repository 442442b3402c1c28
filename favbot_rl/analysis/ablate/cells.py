"""Running one cell: (train, then) evaluate, and write its files.

``run_cell(cell, out)`` writes ``out/cells/<id>/config.json`` (settings + resolved configs)
then ``metrics.json`` (``favbot_rl.analysis.evaluate`` metrics, ``wall_s``, and for a ``ppo`` cell a
``train`` entry), or ``error.txt`` when anything fails; it never raises.

A ``ppo`` cell trains with ``favbot_rl.agents.ppo.train_loop`` (training seed = the cell seed,
progress off) into ``out/runs/<train config>_seed=<seed>_<hash>/``, the hash being that of
the resolved PPO and training-env configs: cells that train the very same thing (the same
recipe and seed, evaluated on other robots or scenarios) share one run, under a file lock,
instead of training it again. A run killed part-way continues from its last checkpoint
when a cell needing it runs again (``train_loop(resume=True)``). The run directory is a
normal ``favbot-rl train`` run (``config.yaml``, ``env_config.yaml``, ``checkpoints/``,
``metrics.json``) plus ``train_info.json`` once finished; the trained policy is then
evaluated greedily (``favbot_rl.control.learned.policy_controller``) on the cell's evaluation env
and scenario with the evaluation seed ``eval_seed + seed``.
"""

from __future__ import annotations

import contextlib
import json
import math
import time
import traceback
from pathlib import Path

from favbot_rl.agents import ppo
from favbot_rl.analysis.ablate.grid import Cell, flatten_settings
from favbot_rl.analysis.ablate.resolve import env_model, resolve
from favbot_rl.analysis.evaluate import evaluate
from favbot_rl.config import save
from favbot_rl.control.learned import policy_controller
from favbot_rl.io import atomic_write_json, atomic_write_text


@contextlib.contextmanager
def _locked(path: Path):
    """An exclusive advisory lock on ``path`` (POSIX ``flock``) for the duration."""
    import fcntl

    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "a") as fh:
        fcntl.flock(fh.fileno(), fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(fh.fileno(), fcntl.LOCK_UN)


def _tail_means(rows: list[dict], n: int = 10) -> dict:
    """Means over the last ``n`` updates (with finished episodes) of the learning curve."""
    tail = [r for r in rows if r.get("episodes", 0) > 0][-n:]
    out = {"updates": len(tail)}
    for k in ("episode/success", "episode/return", "episode/time_s"):
        v = [r[k] for r in tail if k in r and math.isfinite(r[k])]
        out[k.split("/")[1]] = sum(v) / len(v) if v else None
    return out


def train(r, out: str | Path) -> dict:
    """Train (or resume, or reuse) the run of a resolved ``ppo`` cell; its ``train`` record."""
    runs = Path(out) / "runs"
    run = runs / r.run_name
    info_path = run / "train_info.json"
    with _locked(runs / f"{r.run_name}.lock"):
        if info_path.exists():
            return {**json.loads(info_path.read_text()), "trained_here": False, "resumed": False,
                    "cell_train_s": 0.0}
        resume = (run / "checkpoints" / "latest.json").exists()
        if not resume:
            run.mkdir(parents=True, exist_ok=True)
            save(r.ppo, run / "config.yaml")
            save(r.train_env, run / "env_config.yaml")
        earlier = 0.0     # a resumed run: the training-loop time of its earlier sessions
        if resume and (run / "metrics.json").exists():
            prev = json.loads((run / "metrics.json").read_text())["rows"]
            earlier = float(prev[-1].get("perf/wall_s", 0.0)) if prev else 0.0
        t0 = time.perf_counter()
        _, rows = ppo.train_loop(r.ppo, r.train_env, run, resume=resume, progress=False)
        dt = time.perf_counter() - t0
        last = rows[-1] if rows else {}
        info = {"run_dir": str(run.resolve()), "run": r.run_name,
                "env_steps": int(last.get("env_steps", 0)), "updates": int(last.get("update", 0)),
                # training wall time, compiles included: this session's, plus for a resumed
                # run the training-loop time its earlier sessions had checkpointed
                "wall_s": dt + earlier, "final": _tail_means(rows)}
        atomic_write_json(info_path, info)
        return {**info, "trained_here": True, "resumed": resume, "cell_train_s": dt}


def run_cell(cell: Cell, out: str | Path) -> dict:
    """Run one cell; writes ``cells/<id>/config.json`` and ``metrics.json`` (or
    ``error.txt``). Never raises: returns ``{"id", "status": done|failed, ...}`` with the
    written ``config`` and ``metrics`` (the Ray driver writes them where it runs)."""

    d = Path(out) / "cells" / cell.id
    t0 = time.perf_counter()
    config = None
    try:
        r = resolve(flatten_settings(cell.settings), cell.seed, out)
        config = {"id": cell.id, "point": cell.point, "seed": cell.seed, "settings": cell.settings,
                  "resolved": r.record()}
        atomic_write_json(d / "config.json", config)
        train_info = None
        if r.controller == "ppo":
            train_info = train(r, out)
            controller = policy_controller(train_info["run_dir"])[0]
        elif r.controller == "policy":
            controller = policy_controller(r.policy)[0]
        else:
            controller = r.controller
        metrics = evaluate(controller, r.table, r.episodes, r.eval_seed, r.scenario, r.env)
        if train_info is not None:
            metrics["train"] = train_info
        metrics["wall_s"] = time.perf_counter() - t0
        atomic_write_json(d / "metrics.json", metrics)
        err = d / "error.txt"
        if err.exists():
            err.unlink()
        return {"id": cell.id, "status": "done", "wall_s": metrics["wall_s"], "config": config,
                "metrics": metrics}
    except Exception as exc:   # record, do not stop the other cells
        error = f"{type(exc).__name__}: {exc}"
        atomic_write_text(d / "error.txt", f"{error}\n\n{traceback.format_exc()}")
        return {"id": cell.id, "status": "failed", "error": error, "config": config,
                "traceback": traceback.format_exc()}


def cell_state(cell: Cell, out: str | Path) -> str:
    """``done`` (its ``metrics.json`` names the model the cell's evaluation runs on today),
    ``stale`` (it names another: a robot refitted since, or the dynamics revised) or ``todo``."""
    path = Path(out) / "cells" / cell.id / "metrics.json"
    if not path.exists():
        return "todo"
    try:
        r = resolve(flatten_settings(cell.settings), cell.seed)
        today = env_model(r.env, r.derived)
    except (ValueError, OSError):   # a cell that no longer resolves runs again (and records why)
        return "stale"
    return "done" if json.loads(path.read_text()).get("model") == today else "stale"


def training_run(cell: Cell) -> str | None:
    """The training run a cell needs (``None`` for evaluation-only cells), without writing."""
    if cell.settings.get("controller") != "ppo":
        return None
    try:
        return resolve(flatten_settings(cell.settings), cell.seed).run_name
    except ValueError:
        return None


def record_failure(out: Path, cell: Cell, error: str) -> dict:
    """A cell whose worker died: its ``error.txt`` and failed result."""
    atomic_write_text(out / "cells" / cell.id / "error.txt", error + "\n")
    return {"id": cell.id, "status": "failed", "error": error}


def log_result(log, c: Cell, r: dict) -> None:
    log(f"  {r['status']:>6} {c.id}" + (f": {r['error']}" if r["status"] == "failed" else ""))
