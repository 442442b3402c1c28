"""Ray backend of ``favbot-rl ablate --address ADDR``: one Ray task per cell.

Why Ray rather than Hydra's launchers (submitit / joblib / Ray launcher): a cell is a plain
Python function call (``run_cell(cell, out)``) whose result the driver needs back (to log,
record failures and aggregate); Ray's task API gives exactly that (``ray.remote`` ->
``ObjectRef`` -> ``ray.wait`` / ``ray.get``), with per-task resources (``num_cpus``,
``num_gpus``), and the same code path on this machine (``ray.init(address="local")`` starts
a private instance) and on a cluster (``ray.init(address="auto" | "HOST:PORT" |
"ray://HOST:10001")``). Hydra launchers would take over the command line and config
composition (we already have strict typed configs and a grid format), run each job as a
separate Hydra app writing its own output tree, and return little to the caller; and a
cluster still needs a scheduler behind them (Slurm via submitit, or Ray anyway).

Same files, same semantics as the local runner: each task runs ``run_cell`` on the worker
(``DIR/cells/<id>/config.json``, ``metrics.json`` or ``error.txt``; training runs under
``DIR/runs/``); the driver also writes the returned ``config.json`` / ``metrics.json`` /
``error.txt`` under its own ``DIR`` when missing there, so without a shared filesystem the
driver still holds every cell's results (resume and the summary need only those), while
training checkpoints stay on the worker that trained. A task that dies (worker crash, node
lost) is recorded as a failed cell; tasks are not retried (``max_retries=0``): run the
command again to retry failed cells. The summary is written at the end.

On a cluster every node needs this package installed (same version) and the config files a
grid names (``configs/`` is inside the repository; give YAML paths that exist on the
nodes). Relative paths are resolved in the driver's working directory, which each task
enters when it exists on the node.
"""

from __future__ import annotations

import os
import warnings
from pathlib import Path

from favbot_rl.analysis.ablate.cells import log_result, record_failure, run_cell
from favbot_rl.analysis.ablate.grid import Cell
from favbot_rl.io import atomic_write_json, atomic_write_text

#: object store of a ``local`` instance: results are small dicts
LOCAL_OBJECT_STORE_BYTES = 256 * 1024 * 1024


def _task(cell: Cell, out: str, cwd: str) -> dict:
    """The Ray task: run one cell on the worker (in the driver's working directory)."""
    if cwd and os.path.isdir(cwd):
        os.chdir(cwd)

    r = run_cell(cell, out)
    r["node"] = os.uname().nodename
    return r


def _record(out: Path, cell: Cell, r: dict) -> None:
    """Write a returned result under the driver's ``out`` where it is missing."""
    d = out / "cells" / cell.id
    if r.get("config") is not None and not (d / "config.json").exists():
        atomic_write_json(d / "config.json", r["config"])
    if r["status"] == "done":
        if not (d / "metrics.json").exists():
            atomic_write_json(d / "metrics.json", r["metrics"])
        if (d / "error.txt").exists():
            (d / "error.txt").unlink()
    elif not (d / "error.txt").exists():
        atomic_write_text(d / "error.txt", f"{r['error']}\n\n{r.get('traceback', '')}")


def connect(address: str, num_cpus: int | None = None) -> bool:
    """``ray.init`` for ``address`` unless Ray is already initialised in this process;
    whether this call started the connection (and so should shut it down)."""
    import logging

    import ray

    if ray.is_initialized():
        return False
    with warnings.catch_warnings():
        # ray.init starts its daemons with fork + exec (subprocess), which Python flags once
        # JAX's threads exist; nothing runs between the fork and the exec, so it is harmless
        warnings.filterwarnings("ignore", message=r"os\.fork\(\) was called", category=RuntimeWarning)
        if address == "local":
            ray.init(address="local", num_cpus=num_cpus, include_dashboard=False,
                     object_store_memory=LOCAL_OBJECT_STORE_BYTES, logging_level=logging.WARNING)
        else:
            ray.init(address=address, logging_level=logging.WARNING)
    return True


def run_cells_ray(cells: list[Cell], out: str | Path, address: str, *, jobs: int | None = None,
                  cpus_per_cell: float = 1.0, gpus_per_cell: float = 0.0, log=print) -> list[dict]:
    """Run ``cells`` as Ray tasks (at most ``jobs`` in flight when given); their results."""
    import ray


    out = Path(out).resolve()
    num_cpus = None if jobs is None else max(1, int(round(jobs * cpus_per_cell)))
    started = connect(address, num_cpus=num_cpus)
    try:
        task = ray.remote(num_cpus=cpus_per_cell, num_gpus=gpus_per_cell, max_retries=0)(_task)
        queue, pending, results = list(cells), {}, []
        cwd = os.getcwd()
        while queue or pending:
            while queue and (jobs is None or len(pending) < jobs):
                c = queue.pop(0)
                pending[task.remote(c, str(out), cwd)] = c
            done, _ = ray.wait(list(pending), num_returns=1)
            for ref in done:
                c = pending.pop(ref)
                try:
                    r = ray.get(ref)
                    _record(out, c, r)
                except Exception as exc:   # the task or its worker died
                    r = record_failure(out, c, f"ray task: {type(exc).__name__}: {exc}")
                results.append(r)
                log_result(log, c, r)
        return results
    finally:
        if started:
            ray.shutdown()
