"""Typed, frozen configs loaded from YAML.

Every config is a frozen dataclass. ``from_dict`` builds one from a plain mapping
(normally ``yaml.safe_load`` output) and refuses, with the offending key and the valid
ones, any unknown key or ill-typed value. Nested dataclasses, tuples and ``Literal`` are
supported; ints are accepted where floats are expected.
"""

from __future__ import annotations

import dataclasses
import types
import typing
from pathlib import Path
from typing import Any, Literal, Mapping, TypeVar, get_args, get_origin, get_type_hints

import yaml

from favbot_rl.io import atomic_write_text

T = TypeVar("T")

#: The installed package: its ``data/`` (shipped CNN weights, policies, sweep targets) and
#: ``configs/`` (named configs; the repository's top-level ``configs`` is a link to it).
PACKAGE_ROOT = Path(__file__).resolve().parent
DATA_ROOT = PACKAGE_ROOT / "data"
CONFIG_ROOT = PACKAGE_ROOT / "configs"


class ConfigError(ValueError):
    """A config value or key is invalid; the message names it and the valid choices."""


def _type_name(tp: Any) -> str:
    return getattr(tp, "__name__", None) or str(tp).replace("typing.", "")


def _coerce(value: Any, tp: Any, where: str) -> Any:
    origin = get_origin(tp)
    if tp is Any:
        return value
    if dataclasses.is_dataclass(tp):
        if isinstance(value, tp):
            return value
        if not isinstance(value, Mapping):
            raise ConfigError(f"{where}: expected a mapping for {tp.__name__}, got {value!r}")
        return from_dict(tp, value, _where=where)
    if origin is Literal:
        choices = get_args(tp)
        if value not in choices:
            raise ConfigError(f"{where}: {value!r} is not one of {list(choices)}")
        return value
    if origin in (typing.Union, types.UnionType):
        args = get_args(tp)
        if value is None and type(None) in args:
            return None
        errors = []
        for arg in args:
            if arg is type(None):
                continue
            try:
                return _coerce(value, arg, where)
            except ConfigError as exc:
                errors.append(str(exc))
        if len(errors) == 1:   # ``X | None``: X's own message (a Literal's lists its choices)
            raise ConfigError(f"{errors[0]} (or null)")
        raise ConfigError(f"{where}: {value!r} matches none of {[_type_name(a) for a in args]}")
    if origin is tuple:
        args = get_args(tp)
        if not isinstance(value, (list, tuple)):
            raise ConfigError(f"{where}: expected a list, got {value!r}")
        if len(args) == 2 and args[1] is Ellipsis:
            return tuple(_coerce(v, args[0], f"{where}[{i}]") for i, v in enumerate(value))
        if len(args) != len(value):
            raise ConfigError(f"{where}: expected {len(args)} items, got {len(value)}")
        return tuple(_coerce(v, a, f"{where}[{i}]") for i, (a, v) in enumerate(zip(args, value)))
    if tp is float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ConfigError(f"{where}: expected a number, got {value!r}")
        return float(value)
    if tp is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise ConfigError(f"{where}: expected an integer, got {value!r}")
        return value
    if tp is bool:
        if not isinstance(value, bool):
            raise ConfigError(f"{where}: expected true or false, got {value!r}")
        return value
    if tp is str:
        if not isinstance(value, str):
            raise ConfigError(f"{where}: expected a string, got {value!r}")
        return value
    raise ConfigError(f"{where}: unsupported field type {_type_name(tp)}")


def from_dict(cls: type[T], data: Mapping[str, Any], *, _where: str = "") -> T:
    """Build the frozen dataclass ``cls`` from ``data``, strictly."""
    if not isinstance(data, Mapping):
        raise ConfigError(f"{_where or cls.__name__}: expected a mapping, got {data!r}")
    hints = get_type_hints(cls)
    fields = {f.name: f for f in dataclasses.fields(cls) if f.init}
    unknown = sorted(set(data) - set(fields))
    if unknown:
        key = f"{_where}.{unknown[0]}" if _where else unknown[0]
        raise ConfigError(f"unknown key {key!r} for {cls.__name__}; valid keys: {sorted(fields)}")
    kwargs = {}
    for name, value in data.items():
        where = f"{_where}.{name}" if _where else name
        kwargs[name] = _coerce(value, hints[name], where)
    try:
        return cls(**kwargs)
    except TypeError as exc:  # a required key is missing
        raise ConfigError(f"{_where or cls.__name__}: {exc}") from None


def to_dict(cfg: Any) -> Any:
    """Plain-python (YAML-safe) view of a config dataclass."""
    if dataclasses.is_dataclass(cfg):
        return {f.name: to_dict(getattr(cfg, f.name)) for f in dataclasses.fields(cfg)}
    if isinstance(cfg, (tuple, list)):
        return [to_dict(v) for v in cfg]
    return cfg


def set_dotted(d: dict, dotted: str, value) -> None:
    """``d[a][b][c] = value`` for ``dotted = "a.b.c"``, creating the mappings on the way."""
    parts = dotted.split(".")
    for p in parts[:-1]:
        nxt = d.setdefault(p, {})
        if not isinstance(nxt, dict):
            raise ConfigError(f"key {dotted!r}: {p!r} is not a mapping")
        d = nxt
    d[parts[-1]] = value


def deep_merge(a: Mapping, b: Mapping) -> dict:
    """``a`` updated by ``b``, mappings merged key by key (config objects in ``b`` as dicts)."""
    out = dict(a)
    for k, v in b.items():
        v = to_dict(v)
        out[k] = deep_merge(out[k], v) if isinstance(v, Mapping) and isinstance(out.get(k), Mapping) \
            else v
    return out


def merged(cfg: T, overrides: Mapping[str, Any], *, _where: str = "") -> T:
    """``cfg`` (a config dataclass) with nested ``overrides`` applied, strictly checked."""
    if not isinstance(overrides, Mapping):
        raise ConfigError(f"{_where or type(cfg).__name__}: expected a mapping, got {overrides!r}")
    if not overrides:
        return cfg
    return from_dict(type(cfg), deep_merge(to_dict(cfg), overrides), _where=_where)


def resolve_path(name_or_path: str | Path, group: str) -> Path:
    """A config file by path, or by name under ``configs/<group>/<name>.yaml``."""
    path = Path(name_or_path)
    if path.suffix in (".yaml", ".yml") and path.exists():
        return path
    candidate = CONFIG_ROOT / group / f"{name_or_path}.yaml"
    if candidate.exists():
        return candidate
    choices = sorted(p.stem for p in (CONFIG_ROOT / group).glob("*.yaml"))
    raise ConfigError(f"no config {str(name_or_path)!r} in group {group!r}; "
                      f"give a YAML path or one of {choices}")


def load(cls: type[T], name_or_path: str | Path, group: str) -> T:
    """Load ``cls`` from a YAML file (a path, or a name under ``configs/<group>/``)."""
    path = resolve_path(name_or_path, group)
    with open(path, encoding="utf-8") as fh:
        data = yaml.safe_load(fh) or {}
    try:
        return from_dict(cls, data)
    except ConfigError as exc:
        raise ConfigError(f"{path}: {exc}") from None


def save(cfg: Any, path: str | Path) -> None:
    """Write ``cfg`` as YAML atomically (temp file + rename)."""
    atomic_write_text(path, yaml.safe_dump(to_dict(cfg), sort_keys=False))
