"""Grid files: parsing, strict validation and expansion into cells (nothing runs here).

See ``favbot_rl.analysis.ablate`` for the format and the keys. ``parse_grid`` validates the grid
(every key, every axis value, every combination) through ``favbot_rl.analysis.ablate.resolve``, the
same code that builds a cell's configs when it runs, so a grid that loads will not fail on
a bad key or value later.
"""

from __future__ import annotations

import dataclasses
import itertools
import numbers
import re
from pathlib import Path
from typing import Any, Mapping

import yaml

from favbot_rl.analysis.ablate.resolve import DEFAULT_PPO_EVAL_SEED, INTERFACE_FIELDS, PREFIXES, resolve
from favbot_rl.config import set_dotted

#: controllers: fixed ones (evaluation only), a given policy (evaluation only), PPO (train + evaluate)
CONTROLLERS = ("table", "oracle", "policy", "ppo")
PLAIN_KEYS = ("controller", "actuation", "table_scale", "scenario", "episodes", "eval_seed", "policy")
DEFAULTS = {"controller": "table", "actuation": "set1", "table_scale": 1.0,
            "scenario": "static", "episodes": 300}
#: optional key of a ``cases`` value: its name in cell ids, tables and plots
CASE_LABEL = "label"
#: the axis whose values are mappings setting several keys together (no product between them)
CASES = "cases"
KEYS_HELP = (f"valid keys: {list(PLAIN_KEYS)}, env.<EnvConfig field>, env.scenario.<ScenarioConfig "
             "field>, robot.f0_shift, robot.<RobotConfig field>, camera.<CameraConfig field>, "
             "train.config, train.timesteps, train.scenario, train.ppo.<PPOConfig field>, "
             "train.env.<EnvConfig field>")


def _is_num(v) -> bool:
    return isinstance(v, numbers.Real) and not isinstance(v, bool)


def _is_int(v) -> bool:
    return isinstance(v, int) and not isinstance(v, bool)


@dataclasses.dataclass(frozen=True)
class Cell:
    id: str
    point: dict        # axis key -> value (the grid point, no seed)
    seed: int
    settings: dict     # plain keys (defaults filled) + nested "env" (+ "robot", "camera", "train")


@dataclasses.dataclass(frozen=True)
class Grid:
    name: str
    base: dict
    axes: dict         # dotted key -> list of values (insertion order kept)
    seeds: tuple

    def cells(self) -> list[Cell]:
        return expand(self)


# ---------------------------------------------------------------- DOTTED KEYS

def _flatten(prefix: str, value) -> dict:
    if isinstance(value, Mapping):
        out = {}
        for k, v in value.items():
            out.update(_flatten(f"{prefix}.{k}", v))
        return out
    return {prefix: value}


def flat_value(key: str, value) -> dict:
    """Flat dotted settings of one key and value: a ``cases`` value (a mapping of keys), or a
    nested mapping under ``env`` / ``robot`` / ``camera`` / ``train`` (flattened)."""
    if key == CASES:
        out = {}
        for k, v in value.items():
            if k != CASE_LABEL:
                out.update(flat_value(k, v))
        return out
    if isinstance(value, Mapping) and str(key).split(".")[0] in PREFIXES:
        return _flatten(key, value)
    return {key: value}


def flatten_settings(settings: Mapping[str, Any]) -> dict:
    """A cell's nested settings back to flat dotted keys."""
    out = {}
    for k, v in settings.items():
        out.update(flat_value(k, v))
    return out


# ---------------------------------------------------------------- CHECKS

def check_plain(key: str, value: Any, where: str) -> None:
    if key == "controller":
        if value not in CONTROLLERS:
            raise ValueError(f"{where}: controller {value!r} is not one of {list(CONTROLLERS)}")
    elif key in ("actuation", "scenario", "policy"):
        if not isinstance(value, str) or not value:
            raise ValueError(f"{where}: {key} must be a non-empty string (a name or a path), "
                             f"got {value!r}")
    elif key == "table_scale":
        if not _is_num(value) or not value > 0:
            raise ValueError(f"{where}: table_scale must be a number > 0, got {value!r}")
    elif key == "episodes":
        if not _is_int(value) or value < 1:
            raise ValueError(f"{where}: episodes must be an integer >= 1, got {value!r}")
    elif key == "eval_seed":
        if not _is_int(value) or value < 0:
            raise ValueError(f"{where}: eval_seed must be an integer >= 0, got {value!r}")
    else:
        raise ValueError(f"{where}: unknown key {key!r}; {KEYS_HELP}")


def check_settings(flat: Mapping[str, Any], where: str, seed: int = 0) -> None:
    """Check every flat (dotted) key/value (explicit ones, before defaults), then build the
    cell's configs (``resolve``) to check values and cross-field constraints."""
    for key, value in flat.items():
        root = key.split(".")[0]
        if root in PREFIXES:
            if key == root:
                raise ValueError(f"{where}: {root!r} must be a mapping of overrides")
        else:
            check_plain(key, value, where)
    controller = flat.get("controller", DEFAULTS["controller"])
    train_keys = sorted(k for k in flat if k.startswith("train."))
    if controller != "ppo" and train_keys:
        raise ValueError(f"{where}: {train_keys[0]!r} applies to controller: ppo only (this cell's "
                         f"controller is {controller!r})")
    if controller == "ppo" and "train.config" not in flat:
        raise ValueError(f"{where}: controller: ppo needs train.config (a configs/train/ name or "
                         "a YAML path)")
    if controller == "policy" and "policy" not in flat:
        raise ValueError(f"{where}: controller: policy needs policy (a shipped policy name or a "
                         "run directory)")
    if controller != "policy" and "policy" in flat:
        raise ValueError(f"{where}: policy applies to controller: policy only")
    iface = sorted(k for k in flat if k in {f"env.{f}" for f in INTERFACE_FIELDS})
    if controller != "ppo" and iface:
        raise ValueError(f"{where}: {iface[0]} is a trained policy's interface: it applies to "
                         f"controller: ppo only (table / oracle drive the table on pixels; a "
                         f"given policy keeps the one it was trained with)")
    if controller in ("ppo", "policy"):
        tab = sorted(k for k in ("actuation", "table_scale") if k in flat)
        if tab:
            raise ValueError(f"{where}: {tab[0]} applies to the table / oracle controllers only "
                             f"(a {controller} cell drives its own actions; action_mode modes "
                             "takes env.modes_table)")
    try:
        resolve({**DEFAULTS, **flat}, seed)
    except ValueError as exc:
        raise ValueError(f"{where}: {exc}") from None


# ---------------------------------------------------------------- PARSE

def parse_grid(data: Any, source: str = "grid") -> Grid:
    """Validate a grid mapping (see ``favbot_rl.analysis.ablate``) and return it; nothing runs."""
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
        base_flat.update(flat_value(k, v))
    axes = data.get("axes")
    if not isinstance(axes, Mapping) or not axes:
        raise ValueError(f"{source}: axes must be a non-empty mapping of key -> list of values")
    for key, values in axes.items():
        if key == CASES and isinstance(values, list):
            for v in values:
                if not isinstance(v, Mapping) or not v:
                    raise ValueError(f"{source}: axis 'cases': every value must be a non-empty "
                                     f"mapping of key -> value, got {v!r}")
                lab = v.get(CASE_LABEL)
                if CASE_LABEL in v and (not isinstance(lab, str) or not re.fullmatch(
                        r"[A-Za-z0-9][A-Za-z0-9._+-]*", lab)):
                    raise ValueError(f"{source}: axis 'cases': label must be a short name "
                                     f"(letters, digits, . _ + -), got {lab!r}")
                keys = set(flat_value(CASES, v))
                if not keys:
                    raise ValueError(f"{source}: axis 'cases': value {v!r} sets no key")
                clash = sorted((keys & set(base_flat)) | (keys & set(axes)) |
                               {k for k in keys for a in axes if a != CASES and
                                (k.startswith(a + ".") or a.startswith(k + "."))})
                if clash:
                    raise ValueError(f"{source}: axis 'cases' sets {clash[0]!r}, which is also "
                                     "in base or an axis")
        if not isinstance(values, list) or not values:
            raise ValueError(f"{source}: axis {key!r} is empty or not a list (got {values!r}); "
                             "an axis needs at least one value")
        if len(set(map(repr, values))) != len(values):
            raise ValueError(f"{source}: axis {key!r} repeats a value: {values!r}")
        if key == CASES:
            labels = [v[CASE_LABEL] for v in values if CASE_LABEL in v]
            if len(set(labels)) != len(labels):
                raise ValueError(f"{source}: axis 'cases' repeats a label: {labels!r}")
        if key in base_flat or any(k.startswith(key + ".") for k in base_flat):
            raise ValueError(f"{source}: key {key!r} is both in base and an axis")
    seeds = data.get("seeds", [0])
    if not isinstance(seeds, list) or not seeds or any(not _is_int(s) or s < 0 for s in seeds) \
            or len(set(seeds)) != len(seeds):
        raise ValueError(f"{source}: seeds must be a non-empty list of distinct integers >= 0, "
                         f"got {seeds!r}")
    grid = Grid(str(data.get("name", source)), dict(base_flat),
                {k: list(v) for k, v in axes.items()}, tuple(seeds))
    # the first combination, then each other axis value with the others' first values (an
    # error names the offending value), then every combination (cross-field constraints)
    first = {k: v[0] for k, v in axes.items()}
    check_settings(point_flat(grid, first), f"{source}: the first grid point "
                   f"({point_id(first)})", seeds[0])
    for key, values in axes.items():
        for v in values[1:]:
            check_settings(point_flat(grid, {**first, key: v}),
                           f"{source}: axis {key!r} value {v!r}", seeds[0])
    offsets, implicit = set(), False
    points = {}
    for cell in expand(grid):
        points.setdefault(cell.id.rsplit("_seed=", 1)[0], cell.point)
    for pid, point in points.items():    # ... and every combination (cross-field constraints)
        flat = point_flat(grid, point)
        check_settings(flat, f"{source}: cell {pid}", seeds[0])
        ppo = flat.get("controller") == "ppo"
        ev = flat.get("eval_seed", DEFAULT_PPO_EVAL_SEED if ppo else 0)
        offsets.add(ev)
        implicit |= "eval_seed" not in flat
        overlap = sorted({ev + s for s in grid.seeds} & set(grid.seeds)) if ppo else []
        if overlap:
            raise ValueError(f"{source}: cell {pid}: its evaluation seeds (eval_seed {ev} + seed) "
                             f"overlap the training seeds {list(grid.seeds)} at {overlap[0]}; "
                             "set eval_seed above the largest seed")
    if len(offsets) > 1 and implicit:
        raise ValueError(f"{source}: cells default to different eval_seed ({sorted(offsets)}: "
                         f"{DEFAULT_PPO_EVAL_SEED} for controller ppo, 0 for the others): set "
                         "eval_seed in base so that every cell is evaluated on the same episodes")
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


# ---------------------------------------------------------------- EXPAND

def _slug(value) -> str:
    if isinstance(value, Mapping):
        return point_id(value, sep="+")
    s = f"{value:g}" if _is_num(value) else str(value)
    s = Path(s).stem if ("/" in s or s.endswith((".yaml", ".yml"))) else s
    return re.sub(r"[^A-Za-z0-9.+-]", "_", s)


def point_id(point: Mapping[str, Any], sep: str = ",") -> str:
    parts = []
    for k, v in point.items():
        fv = flat_value(k, v)
        if k == CASES and CASE_LABEL in v:
            parts.append(_slug(v[CASE_LABEL]))
        elif k == CASES or len(fv) != 1 or k not in fv:
            parts.append(point_id(fv, sep="+") if fv else f"{k.split('.')[-1]}=default")
        else:
            parts.append(f"{k.split('.')[-1]}={_slug(v)}")
    return sep.join(parts)


def point_flat(grid: Grid, point: Mapping[str, Any]) -> dict:
    """Explicit flat settings of a grid point (base + axis values; no defaults)."""
    flat = dict(grid.base)
    for k, v in point.items():
        flat.update(flat_value(k, v))
    return flat


def nest(flat: Mapping[str, Any]) -> dict:
    """Flat settings -> plain keys + nested ``env`` (always) / ``robot`` / ``camera`` / ``train``."""
    settings = {k: v for k, v in flat.items() if k.split(".")[0] not in PREFIXES}
    settings["env"] = {}
    for k, v in flat.items():
        root = k.split(".")[0]
        if root in PREFIXES:
            set_dotted(settings, k, v)
    return settings


def expand(grid: Grid) -> list[Cell]:
    """Every grid point x every seed, in axis order (seed fastest)."""
    keys = list(grid.axes)
    cells, seen = [], set()
    for i, combo in enumerate(itertools.product(*(grid.axes[k] for k in keys))):
        point = dict(zip(keys, combo))
        pid = f"{i:03d}_{point_id(point)}"
        for seed in grid.seeds:
            settings = nest({**DEFAULTS, **point_flat(grid, point)})
            cid = f"{pid}_seed={seed}"
            assert cid not in seen
            seen.add(cid)
            cells.append(Cell(cid, point, seed, settings))
    return cells
