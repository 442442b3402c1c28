"""Ablation grids: a YAML file of base settings, axes and seeds, expanded and run locally.

A grid file::

    name: actuation                 # optional, used in the summary title
    base:                           # settings shared by every cell (all optional)
      controller: table             # table | oracle (fixed controllers: evaluation only)
      actuation: set1               # table name (configs/actuation/) or YAML path
      table_scale: 1.0              # durations of the table x this (ActuationTable.scaled)
      scenario: static              # static | moving | a ScenarioConfig YAML
      episodes: 300                 # episodes per cell
      env:                          # EnvConfig overrides, nested (strictly checked)
        max_time_s: 300.0
    axes:                           # dotted key -> list of values; the grid is their product
      actuation: [set1, set2]
      env.vision_s: [3.59, 1.0, 0.3]
    seeds: [0, 1, 2]                # evaluation seeds; every grid point runs every seed

The axis ``cases`` is special: its values are mappings that set several keys together
(``- {actuation: set1, table_scale: 0.5}``), for comparisons that are not a full product.

Keys: ``controller``, ``actuation``, ``table_scale``, ``scenario``, ``episodes`` and any
``env.<field>`` / ``env.scenario.<field>`` of ``EnvConfig`` / ``ScenarioConfig``
(``env.scenario.*`` overrides are applied on top of the named ``scenario``). The whole grid
is validated (``load_grid``) before anything runs: unknown key, empty axis, value of the
wrong type -> ``ValueError`` naming the problem.

Out of scope here (issue 6, later parts): training-based ablations (action space,
observation) and multi-machine execution (Ray); cells run in local ``spawn`` processes.
"""

from __future__ import annotations

import concurrent.futures as cf
import dataclasses
import itertools
import multiprocessing
import numbers
import re
import time
import traceback
from pathlib import Path
from typing import Any, Mapping

import yaml

from favbot_rl.config import ConfigError, from_dict, to_dict

CONTROLLERS = ("table", "oracle")


def _is_num(v) -> bool:
    return isinstance(v, numbers.Real) and not isinstance(v, bool)


def _check_plain(key: str, value: Any, where: str) -> None:
    if key == "controller":
        if value not in CONTROLLERS:
            raise ValueError(f"{where}: controller {value!r} is not one of {list(CONTROLLERS)} "
                             "(training-based cells are not supported by this runner yet)")
    elif key in ("actuation", "scenario"):
        if not isinstance(value, str) or not value:
            raise ValueError(f"{where}: {key} must be a non-empty string (a name or YAML path), "
                             f"got {value!r}")
    elif key == "table_scale":
        if not _is_num(value) or not value > 0:
            raise ValueError(f"{where}: table_scale must be a number > 0, got {value!r}")
    elif key == "episodes":
        if isinstance(value, bool) or not isinstance(value, int) or value < 1:
            raise ValueError(f"{where}: episodes must be an integer >= 1, got {value!r}")
    else:
        raise ValueError(f"{where}: unknown key {key!r}; valid keys: {sorted(PLAIN_KEYS)} "
                         "and env.<EnvConfig field> / env.scenario.<ScenarioConfig field>")


PLAIN_KEYS = ("controller", "actuation", "table_scale", "scenario", "episodes")
DEFAULTS = {"controller": "table", "actuation": "set1", "table_scale": 1.0,
            "scenario": "static", "episodes": 300}


@dataclasses.dataclass(frozen=True)
class Cell:
    id: str
    point: dict        # axis key -> value (the grid point, no seed)
    seed: int
    settings: dict     # plain keys + "env": nested EnvConfig overrides


@dataclasses.dataclass(frozen=True)
class Grid:
    name: str
    base: dict
    axes: dict         # dotted key -> list of values (insertion order kept)
    seeds: tuple

    def cells(self) -> list[Cell]:
        return expand(self)


def _set_dotted(d: dict, dotted: str, value) -> None:
    parts = dotted.split(".")
    for p in parts[:-1]:
        nxt = d.setdefault(p, {})
        if not isinstance(nxt, dict):
            raise ValueError(f"key {dotted!r}: {p!r} is not a mapping")
        d = nxt
    d[parts[-1]] = value


def _flatten(prefix: str, value) -> dict:
    if isinstance(value, Mapping):
        out = {}
        for k, v in value.items():
            out.update(_flatten(f"{prefix}.{k}", v))
        return out
    return {prefix: value}


def resolve(settings: dict) -> dict:
    """Plain settings + validated configs: ``{"env_cfg": EnvConfig, "scenario_cfg": ...}``.

    Raises ``ValueError`` (``ConfigError``) naming a bad key or value."""
    from favbot_rl.envs.config import EnvConfig, ScenarioConfig
    from favbot_rl.evaluate import load_scenario

    env = dict(settings.get("env") or {})
    sc_over = env.pop("scenario", None) or {}
    try:
        env_cfg = from_dict(EnvConfig, env, _where="env")
        sc = load_scenario(settings.get("scenario", DEFAULTS["scenario"]))
        if not isinstance(sc_over, Mapping):
            raise ConfigError(f"env.scenario: expected a mapping, got {sc_over!r}")
        sc = from_dict(ScenarioConfig, {**to_dict(sc), **sc_over}, _where="env.scenario")
    except ConfigError:
        raise
    except (OSError, FileNotFoundError) as exc:
        raise ValueError(f"scenario {settings.get('scenario')!r}: {exc}") from None
    return {"env_cfg": env_cfg, "scenario_cfg": sc}


def _check_settings(flat: Mapping[str, Any], where: str) -> None:
    """Check every flat (dotted) key/value; env keys through the strict loader."""
    env = {}
    for key, value in flat.items():
        if key == "env" or key.startswith("env."):
            if key == "env":
                raise ValueError(f"{where}: 'env' must be a mapping of EnvConfig overrides")
            _set_dotted(env, key[4:], value)
        else:
            _check_plain(key, value, where)
    try:
        resolve({"env": env, "scenario": flat.get("scenario", DEFAULTS["scenario"])})
        _table(flat.get("actuation", DEFAULTS["actuation"]),
               flat.get("table_scale", DEFAULTS["table_scale"]))
    except ValueError as exc:
        raise ValueError(f"{where}: {exc}") from None


def _table(actuation: str, scale: float):
    """The cell's actuation table (``load_table`` then ``scaled``); ValueError if bad."""
    from favbot_rl.actuation import load_table

    try:
        table = load_table(actuation)
    except OSError as exc:
        raise ValueError(f"actuation {actuation!r}: {exc}") from None
    table = table if scale == 1.0 else table.scaled(float(scale))
    from favbot_rl.controllers import table_actions

    table_actions(table)     # every duration must be drivable by the env (0.1..5 s)
    return table


def parse_grid(data: Any, source: str = "grid") -> Grid:
    """Validate a grid mapping (see the module docstring) and return it; nothing runs."""
    if not isinstance(data, Mapping):
        raise ValueError(f"{source}: expected a mapping with base / axes / seeds, got {data!r}")
    unknown = sorted(set(data) - {"name", "base", "axes", "seeds", "description"})
    if unknown:
        raise ValueError(f"{source}: unknown key {unknown[0]!r}; valid keys: "
                         "['axes', 'base', 'description', 'name', 'seeds']")
    base = data.get("base") or {}
    if not isinstance(base, Mapping):
        raise ValueError(f"{source}: base must be a mapping, got {base!r}")
    base_flat = {}
    for k, v in base.items():
        base_flat.update(_flatten(k, v) if k == "env" else {k: v})
    axes = data.get("axes")
    if not isinstance(axes, Mapping) or not axes:
        raise ValueError(f"{source}: axes must be a non-empty mapping of key -> list of values")
    for key, values in axes.items():
        if key == CASES and isinstance(values, list):
            for v in values:
                if not isinstance(v, Mapping) or not v:
                    raise ValueError(f"{source}: axis 'cases': every value must be a non-empty "
                                     f"mapping of key -> value, got {v!r}")
                clash = sorted((set(_flat_value(CASES, v)) & set(base_flat)) |
                               (set(_flat_value(CASES, v)) & set(axes)))
                if clash:
                    raise ValueError(f"{source}: axis 'cases' sets {clash[0]!r}, which is also "
                                     "in base or an axis")
        if not isinstance(values, list) or not values:
            raise ValueError(f"{source}: axis {key!r} is empty or not a list (got {values!r}); "
                             "an axis needs at least one value")
        if len(set(map(repr, values))) != len(values):
            raise ValueError(f"{source}: axis {key!r} repeats a value: {values!r}")
        if key in base_flat:
            raise ValueError(f"{source}: key {key!r} is both in base and an axis")
    seeds = data.get("seeds", [0])
    if not isinstance(seeds, list) or not seeds or any(
            isinstance(s, bool) or not isinstance(s, int) or s < 0 for s in seeds) \
            or len(set(seeds)) != len(seeds):
        raise ValueError(f"{source}: seeds must be a non-empty list of distinct integers >= 0, "
                         f"got {seeds!r}")
    _check_settings(base_flat, f"{source}: base")
    for key, values in axes.items():   # each value on its own (names the offending one) ...
        for v in values:
            _check_settings({**base_flat, **_flat_value(key, v)},
                            f"{source}: axis {key!r} value {v!r}")
    grid = Grid(str(data.get("name", source)), dict(base_flat), {k: list(v) for k, v in axes.items()},
                tuple(seeds))
    for cell in expand(grid):          # ... and every combination (cross-field constraints)
        flat = dict(base_flat)
        for k, v in cell.point.items():
            flat.update(_flat_value(k, v))
        _check_settings(flat, f"{source}: cell {cell.id}")
    return grid


def load_grid(path: str | Path) -> Grid:
    path = Path(path)
    try:
        with open(path, encoding="utf-8") as fh:
            data = yaml.safe_load(fh)
    except OSError as exc:
        raise ValueError(f"cannot read grid {path}: {exc}") from None
    except yaml.YAMLError as exc:
        raise ValueError(f"{path}: not valid YAML: {exc}") from None
    return parse_grid(data, str(path))


#: the axis whose values are mappings setting several keys together (no product between them)
CASES = "cases"


def _flat_value(key: str, value) -> dict:
    """Flat dotted settings of one axis value (``cases``: its mapping, env nested allowed)."""
    if key != CASES:
        return {key: value}
    out = {}
    for k, v in value.items():
        out.update(_flatten(k, v) if k == "env" else {k: v})
    return out


def _slug(value) -> str:
    if isinstance(value, Mapping):
        return point_id(value, sep="+")
    s = f"{value:g}" if _is_num(value) else str(value)
    s = Path(s).stem if ("/" in s or s.endswith((".yaml", ".yml"))) else s
    return re.sub(r"[^A-Za-z0-9.+-]", "_", s)


def point_id(point: Mapping[str, Any], sep: str = ",") -> str:
    return sep.join(point_id(_flat_value(k, v), sep="+") if k == CASES
                    else f"{k.split('.')[-1]}={_slug(v)}"
                    for k, v in point.items())


def expand(grid: Grid) -> list[Cell]:
    """Every grid point x every seed, in axis order (seed fastest)."""
    keys = list(grid.axes)
    cells, seen = [], set()
    for i, combo in enumerate(itertools.product(*(grid.axes[k] for k in keys))):
        point = dict(zip(keys, combo))
        pid = f"{i:03d}_{point_id(point)}"
        for seed in grid.seeds:
            flat = {**DEFAULTS, **grid.base}
            for k, v in point.items():
                flat.update(_flat_value(k, v))
            settings = {k: v for k, v in flat.items() if not k.startswith("env.")}
            env: dict = {}
            for k, v in flat.items():
                if k.startswith("env."):
                    _set_dotted(env, k[4:], v)
            settings["env"] = env
            cid = f"{pid}_seed={seed}"
            assert cid not in seen
            seen.add(cid)
            cells.append(Cell(cid, point, seed, settings))
    return cells


# ---------------------------------------------------------------- RUNNING

def run_cell(cell: Cell, out: str | Path) -> dict:
    """Evaluate one cell; writes ``cells/<id>/config.json`` and ``metrics.json`` (or
    ``error.txt``). Never raises: returns ``{"id", "status": done|failed, ...}``."""
    from favbot_rl.evaluate import evaluate
    from favbot_rl.io import atomic_write_json, atomic_write_text

    d = Path(out) / "cells" / cell.id
    t0 = time.perf_counter()
    try:
        s = cell.settings
        cfgs = resolve(s)
        table = _table(s["actuation"], s["table_scale"])
        config = {"id": cell.id, "point": cell.point, "seed": cell.seed, "settings": s,
                  "resolved": {"controller": s["controller"], "actuation": table.to_dict(),
                               "episodes": s["episodes"], "env": to_dict(cfgs["env_cfg"]),
                               "scenario": to_dict(cfgs["scenario_cfg"])}}
        atomic_write_json(d / "config.json", config)
        metrics = evaluate(s["controller"], table, s["episodes"], cell.seed, cfgs["scenario_cfg"],
                           cfgs["env_cfg"])
        metrics["wall_s"] = time.perf_counter() - t0
        atomic_write_json(d / "metrics.json", metrics)
        err = d / "error.txt"
        if err.exists():
            err.unlink()
        return {"id": cell.id, "status": "done", "wall_s": metrics["wall_s"]}
    except Exception as exc:   # record, do not stop the other cells
        atomic_write_text(d / "error.txt", f"{type(exc).__name__}: {exc}\n\n{traceback.format_exc()}")
        return {"id": cell.id, "status": "failed", "error": f"{type(exc).__name__}: {exc}"}


def run_grid(grid: Grid, out: str | Path, jobs: int = 1, log=print) -> dict:
    """Run every unfinished cell (``metrics.json`` missing), then ``summarize``.

    ``jobs > 1``: a ``ProcessPoolExecutor`` of ``spawn`` processes. Returns the summary."""
    from favbot_rl.io import atomic_write_text

    if isinstance(jobs, bool) or not isinstance(jobs, int) or jobs < 1:
        raise ValueError(f"jobs must be an integer >= 1, got {jobs!r}")
    out = Path(out)
    cells = expand(grid)
    todo = [c for c in cells if not (out / "cells" / c.id / "metrics.json").exists()]
    log(f"{len(cells)} cells, {len(cells) - len(todo)} already done, running {len(todo)} "
        f"({'in-process' if jobs == 1 else f'{jobs} spawn workers'})")
    results = []
    if jobs == 1:
        for c in todo:
            r = run_cell(c, out)
            results.append(r)
            log(f"  {r['status']:>6} {c.id}" + (f": {r['error']}" if r["status"] == "failed" else ""))
    elif todo:
        ctx = multiprocessing.get_context("spawn")
        with cf.ProcessPoolExecutor(max_workers=jobs, mp_context=ctx) as pool:
            futs = {pool.submit(run_cell, c, str(out)): c for c in todo}
            for fut in cf.as_completed(futs):
                c = futs[fut]
                try:
                    r = fut.result()
                except Exception as exc:   # the worker died (e.g. out of memory)
                    r = {"id": c.id, "status": "failed", "error": f"worker: {type(exc).__name__}: {exc}"}
                    atomic_write_text(out / "cells" / c.id / "error.txt", r["error"] + "\n")
                results.append(r)
                log(f"  {r['status']:>6} {c.id}" + (f": {r['error']}" if r["status"] == "failed" else ""))
    return write_summary(grid, out)


def summarize(grid: Grid, out: str | Path) -> dict:
    """Per grid point: mean over seeds of success rate and mission time, Student-t 95 % CI
    across seeds (null CI with fewer than 2 seeds done)."""
    from favbot_rl.evaluate import mean_ci
    import json

    out = Path(out)
    points: dict[str, dict] = {}
    for c in expand(grid):
        pid = c.id.rsplit("_seed=", 1)[0]
        p = points.setdefault(pid, {"point": c.point, "seeds": [], "done": [], "failed": [],
                                    "missing": [], "_sr": [], "_t": [], "_e": []})
        p["seeds"].append(c.seed)
        d = out / "cells" / c.id
        if (d / "metrics.json").exists():
            m = json.loads((d / "metrics.json").read_text())
            p["done"].append(c.seed)
            p["_sr"].append(m["success_rate"]["mean"])
            if m["mission_time_s"]["mean"] is not None:
                p["_t"].append(m["mission_time_s"]["mean"])
            p["_e"].append(m["energy_j"]["mean"])
        elif (d / "error.txt").exists():
            p["failed"].append(c.seed)
        else:
            p["missing"].append(c.seed)
    rows = []
    for pid, p in points.items():
        rows.append({"id": pid, "point": p["point"], "seeds": p["seeds"], "done": p["done"],
                     "failed": p["failed"], "missing": p["missing"],
                     "success_rate": mean_ci(p["_sr"]), "mission_time_s": mean_ci(p["_t"]),
                     "energy_j": mean_ci(p["_e"])})
    return {"name": grid.name, "axes": grid.axes, "base": grid.base, "seeds": list(grid.seeds),
            "ci_method": "mean over seeds of each seed's metric; Student-t 95 % CI across seeds "
                         "(null with < 2 seeds); mission time over successful episodes",
            "rows": rows}


def _fmt(stat: dict, digits: int) -> str:
    from favbot_rl.evaluate import format_ci
    return format_ci(stat, digits)


def _label(value) -> str:
    if isinstance(value, Mapping):
        return ", ".join(f"{k}={v}" for k, v in _flat_value(CASES, value).items())
    return str(value)


def markdown(summary: dict) -> str:
    keys = list(summary["axes"])
    lines = [f"# Ablation `{summary['name']}`", "",
             f"Seeds {summary['seeds']}. {summary['ci_method']}.", "",
             "| " + " | ".join(keys) + " | seeds done | success rate | mission time (s) | energy (J) |",
             "|" + "---|" * (len(keys) + 4)]
    for r in summary["rows"]:
        n = f"{len(r['done'])}/{len(r['seeds'])}" + (f" ({len(r['failed'])} failed)" if r["failed"] else "")
        lines.append("| " + " | ".join(_label(r["point"][k]) for k in keys) + f" | {n} | "
                     f"{_fmt(r['success_rate'], 3)} | {_fmt(r['mission_time_s'], 1)} | "
                     f"{_fmt(r['energy_j'], 1)} |")
    return "\n".join(lines + [""])


def write_summary(grid: Grid, out: str | Path) -> dict:
    from favbot_rl.io import atomic_write_json, atomic_write_text

    s = summarize(grid, out)
    atomic_write_json(Path(out) / "summary.json", s)
    atomic_write_text(Path(out) / "summary.md", markdown(s))
    return s
