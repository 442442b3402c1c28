"""Running a grid: the unfinished cells, in-process, in ``spawn`` workers, or as Ray tasks."""

from __future__ import annotations

import concurrent.futures as cf
import multiprocessing
from pathlib import Path

from favbot_rl.analysis.ablate.cells import cell_state, log_result, record_failure, run_cell, training_run
from favbot_rl.analysis.ablate.grid import Cell, Grid, expand
from favbot_rl.analysis.ablate.ray_backend import run_cells_ray
from favbot_rl.analysis.ablate.summary import write_summary


def order_cells(cells: list[Cell]) -> list[Cell]:
    """Cells that need distinct training runs first: round-robin over the runs (cells that
    share one run wait for it under a lock, so concurrent workers should start different
    ones); evaluation-only cells keep their order among themselves."""
    rank, seen = [], {}
    for i, c in enumerate(cells):
        run = training_run(c)
        k = seen.get(run, 0) if run is not None else 0
        if run is not None:
            seen[run] = k + 1
        rank.append((k, i))
    return [cells[i] for _, i in sorted(rank)]


def run_grid(grid: Grid, out: str | Path, jobs: int | None = 1, log=print, *,
             address: str | None = None, cpus_per_cell: float = 1.0,
             gpus_per_cell: float = 0.0) -> dict:
    """Run every unfinished cell (``metrics.json`` missing, or naming another model than the
    one the cell runs on today: ``cells.cell_state``), then ``write_summary``.

    Without ``address``: in this process (``jobs`` 1 or None) or a ``ProcessPoolExecutor``
    of ``jobs`` ``spawn`` processes. With ``address`` (``local``, ``auto``, ``HOST:PORT``,
    ``ray://HOST:10001``): one Ray task per cell (``favbot_rl.analysis.ablate.ray_backend``), at most
    ``jobs`` in flight when given. Returns the summary."""
    if jobs is not None and (isinstance(jobs, bool) or not isinstance(jobs, int) or jobs < 1):
        raise ValueError(f"jobs must be an integer >= 1, got {jobs!r}")
    out = Path(out).resolve()
    cells = expand(grid)
    states = [cell_state(c, out) for c in cells]
    todo = order_cells([c for c, st in zip(cells, states) if st != "done"])
    how = (f"Ray tasks at {address!r}" if address is not None else
           "in-process" if (jobs or 1) == 1 else f"{jobs} spawn workers")
    stale = states.count("stale")
    log(f"{len(cells)} cells, {len(cells) - len(todo)} already done"
        + (f" ({stale} more done on another model: rerun)" if stale else "")
        + f", running {len(todo)} ({how})")
    if address is not None:
        if todo:
            run_cells_ray(todo, out, address, jobs=jobs, cpus_per_cell=cpus_per_cell,
                          gpus_per_cell=gpus_per_cell, log=log)
    elif (jobs or 1) == 1:
        for c in todo:
            log_result(log, c, run_cell(c, out))
    elif todo:
        ctx = multiprocessing.get_context("spawn")
        with cf.ProcessPoolExecutor(max_workers=jobs, mp_context=ctx) as pool:
            futs = {pool.submit(run_cell, c, str(out)): c for c in todo}
            for fut in cf.as_completed(futs):
                c = futs[fut]
                try:
                    r = fut.result()
                except Exception as exc:   # the worker died (e.g. out of memory)
                    r = record_failure(out, c, f"worker: {type(exc).__name__}: {exc}")
                log_result(log, c, r)
    return write_summary(grid, out)
