"""Aggregating a grid's cells: ``summary.json``, ``summary.md`` and ``summary.png``.

Read from the cells' files only (``DIR/cells/<id>/metrics.json`` / ``error.txt``), so
``favbot-rl ablate GRID --out DIR --summarize-only`` rebuilds all three from finished cells
without running anything.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Mapping

from favbot_rl.analysis.ablate.grid import CASE_LABEL, CASES, Grid, expand, flat_value
from favbot_rl.analysis.plots.ablation import plot
from favbot_rl.analysis.stats import format_ci, mean_ci, rate_ci
from favbot_rl.io import atomic_write_json, atomic_write_text


def summarize(grid: Grid, out: str | Path) -> dict:
    """Per grid point: mean over seeds of success rate and mission time, Student-t 95 % CI
    across seeds (null CI with fewer than 2 seeds done); for training cells also the
    training wall time and env steps of their runs."""

    out = Path(out)
    points: dict[str, dict] = {}
    for c in expand(grid):
        pid = c.id.rsplit("_seed=", 1)[0]
        p = points.setdefault(pid, {"point": c.point, "seeds": [], "done": [], "failed": [],
                                    "missing": [], "_sr": [], "_t": [], "_e": [], "_tw": [],
                                    "_ts": []})
        p["seeds"].append(c.seed)
        d = out / "cells" / c.id
        if (d / "metrics.json").exists():
            m = json.loads((d / "metrics.json").read_text())
            p["done"].append(c.seed)
            p["_sr"].append(m["success_rate"]["mean"])
            if m["mission_time_s"]["mean"] is not None:
                p["_t"].append(m["mission_time_s"]["mean"])
            p["_e"].append(m["energy_j"]["mean"])
            if "train" in m:
                p["_tw"].append(m["train"]["wall_s"])
                p["_ts"].append(m["train"]["env_steps"])
        elif (d / "error.txt").exists():
            p["failed"].append(c.seed)
        else:
            p["missing"].append(c.seed)
    rows = []
    for pid, p in points.items():
        row = {"id": pid, "point": p["point"], "seeds": p["seeds"], "done": p["done"],
               "failed": p["failed"], "missing": p["missing"],
               "success_rate": rate_ci(p["_sr"]), "mission_time_s": mean_ci(p["_t"], positive=True),
               "energy_j": mean_ci(p["_e"], positive=True)}
        if p["_tw"]:
            row["train_wall_s"] = mean_ci(p["_tw"], positive=True)
            row["train_env_steps"] = mean_ci(p["_ts"], positive=True)
        rows.append(row)
    return {"name": grid.name, "axes": grid.axes, "base": grid.base, "seeds": list(grid.seeds),
            "ci_method": "mean over seeds of each seed's metric; Student-t 95 % CI across seeds "
                         "(null with < 2 seeds; success rate's clipped to [0, 1]; times, energies and "
                         "step counts on the log scale, never negative); mission time over "
                         "successful episodes",
            "rows": rows}


def _fmt(stat: dict, digits: int) -> str:
    return format_ci(stat, digits)


def label(value) -> str:
    if isinstance(value, Mapping) and CASE_LABEL in value:
        return str(value[CASE_LABEL])
    if isinstance(value, Mapping):
        return ", ".join(f"{k}={v}" for k, v in flat_value(CASES, value).items())
    return str(value)


def markdown(summary: dict) -> str:
    keys = list(summary["axes"])
    train = any("train_wall_s" in r for r in summary["rows"])
    extra = " train wall (s) | train env steps |" if train else ""
    lines = [f"# Ablation `{summary['name']}`", "",
             f"Seeds {summary['seeds']}. {summary['ci_method']}.", "",
             "| " + " | ".join(keys) + " | seeds done | success rate | mission time (s) | "
             "energy (J) |" + extra,
             "|" + "---|" * (len(keys) + 4 + 2 * train)]
    for r in summary["rows"]:
        n = f"{len(r['done'])}/{len(r['seeds'])}" + (f" ({len(r['failed'])} failed)" if r["failed"] else "")
        line = ("| " + " | ".join(label(r["point"][k]) for k in keys) + f" | {n} | "
                f"{_fmt(r['success_rate'], 3)} | {_fmt(r['mission_time_s'], 1)} | "
                f"{_fmt(r['energy_j'], 1)} |")
        if train:
            line += (f" {_fmt(r['train_wall_s'], 0)} | {r['train_env_steps']['mean']:,.0f} |"
                     if "train_wall_s" in r else " - | - |")
        lines.append(line)
    return "\n".join(lines + [""])


def write_summary(grid: Grid, out: str | Path) -> dict:
    """``summary.json``, ``summary.md`` and ``summary.png`` under ``out``; the summary."""
    out = Path(out)
    s = summarize(grid, out)
    out.mkdir(parents=True, exist_ok=True)
    atomic_write_json(out / "summary.json", s)
    atomic_write_text(out / "summary.md", markdown(s))
    plot(s, out / "summary.png")
    return s
