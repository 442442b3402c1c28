"""``KEY=VALUE`` overrides of an evaluation's env, scenario, robot and camera, one grammar for
every command (``evaluate --set``, ``benchmark`` test sets, ``tune-table --set``).

Keys (values are YAML: ``0.95``, ``[60, 90]``, ``teflon``):

* ``env.<field>``: an ``EnvConfig`` field (``env.max_time_s=120``);
* ``env.scenario.<field>`` (or ``scenario.<field>``): a ``ScenarioConfig`` field
  (``env.scenario.distance_cm=[60,90]``);
* ``robot.<field>``: a ``RobotConfig`` field (``robot.substrate=teflon``), plus
  ``robot.f0_scale`` (every resonance x this: ``robot.f0_scale=0.95``) and
  ``robot.f0_shift`` (the same as ``1 + shift``);
* ``camera.<field>``: a ``CameraConfig`` field (not ``rows`` / ``cols``).

A changed robot or camera is written as YAML (named by its content hash) under ``derived_dir``
and the env config names it by path. A bad key raises ``ConfigError`` (a ``ValueError``)
naming it and the valid keys.

    >>> from favbot_rl.envs.config import EnvConfig
    >>> env, sc = apply_overrides(EnvConfig(), EnvConfig().scenario, ["env.scenario.distance_cm=[60, 90]"])
    >>> sc.distance_cm
    (60.0, 90.0)
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import tempfile
from pathlib import Path
from typing import Any, Iterable, Mapping

import yaml

from favbot_rl.camera import CameraConfig
from favbot_rl.config import ConfigError, deep_merge, from_dict, load, save, set_dotted, to_dict
from favbot_rl.envs.config import EnvConfig, ScenarioConfig
from favbot_rl.physics.params import RobotConfig, load_robot, shift_resonances

ROOTS = ("env", "scenario", "robot", "camera")
#: pseudo-fields of ``robot.``: resonance scale / shift (``physics.params.shift_resonances``)
ROBOT_PSEUDO = ("f0_scale", "f0_shift")
FIXED_CAMERA_FIELDS = ("rows", "cols")


def default_derived_dir() -> Path:
    return Path(tempfile.gettempdir()) / "favbot_rl_derived"


def parse_sets(items: Iterable[str] | Mapping[str, Any] | None) -> dict[str, Any]:
    """``["a.b=1", ...]`` (or a mapping) -> ``{"a.b": 1, ...}``, values parsed as YAML."""
    if items is None:
        return {}
    if isinstance(items, Mapping):
        return dict(items)
    out = {}
    for item in items:
        key, sep, raw = str(item).partition("=")
        key = key.strip()
        if not sep or not key:
            raise ConfigError(f"override {item!r} is not KEY=VALUE (e.g. robot.f0_scale=0.95, "
                              "env.scenario.distance_cm=[60,90])")
        try:
            out[key] = yaml.safe_load(raw)
        except yaml.YAMLError as exc:
            raise ConfigError(f"override {key!r}: value {raw!r} is not YAML ({exc})") from None
    return out


def _field_names(cls) -> list[str]:
    return sorted(f.name for f in dataclasses.fields(cls))


def _valid_keys() -> str:
    return ("env.<EnvConfig field>, env.scenario.<ScenarioConfig field> (or scenario.<field>), "
            "robot.<RobotConfig field>, robot.f0_scale, robot.f0_shift, camera.<CameraConfig field>")


def _hash(obj) -> str:
    return hashlib.sha256(json.dumps(obj, sort_keys=True).encode()).hexdigest()[:10]


def _check_top(key: str, cls, sub: str) -> None:
    """``key``'s first field below its root must be a field of ``cls``."""
    names = _field_names(cls) + (list(ROBOT_PSEUDO) if cls is RobotConfig else [])
    if sub.split(".")[0] not in names:
        raise ConfigError(f"unknown override key {key!r}: {sub.split('.')[0]!r} is not a "
                          f"{cls.__name__} field; valid: {names}")


def split_overrides(sets: Mapping[str, Any]) -> dict[str, dict]:
    """Nested ``{"env": {...}, "scenario": {...}, "robot": {...}, "camera": {...}}``, keys checked."""
    nested: dict[str, dict] = {r: {} for r in ROOTS}
    for key, value in sets.items():
        root, _, sub = key.partition(".")
        if root == "env" and sub.startswith("scenario."):
            root, sub = "scenario", sub[len("scenario."):]
        if root not in ROOTS or not sub:
            raise ConfigError(f"unknown override key {key!r}; valid keys: {_valid_keys()}")
        cls = {"env": EnvConfig, "scenario": ScenarioConfig, "robot": RobotConfig,
               "camera": CameraConfig}[root]
        if root == "env" and sub == "scenario":
            raise ConfigError(f"override {key!r}: set the scenario's fields, env.scenario.<field>")
        _check_top(key, cls, sub)
        if root == "camera" and sub in FIXED_CAMERA_FIELDS:
            raise ConfigError(f"override {key!r}: the CNN and the policy networks take 30 x 40 frames")
        set_dotted(nested[root], sub, value)
    return nested


def derived_robot(base: str, over: Mapping[str, Any]) -> RobotConfig:
    """The robot ``base`` with ``over`` (``RobotConfig`` fields, ``f0_scale`` / ``f0_shift``)."""
    over = dict(over)
    scale, shift = over.pop("f0_scale", None), over.pop("f0_shift", None)
    if scale is not None and shift is not None:
        raise ConfigError("give robot.f0_scale or robot.f0_shift, not both")
    if scale is not None:
        if isinstance(scale, bool) or not isinstance(scale, (int, float)):
            raise ConfigError(f"robot.f0_scale must be a number (e.g. 0.95), got {scale!r}")
        shift = float(scale) - 1.0
    robot = load_robot(base)
    if over:
        robot = from_dict(RobotConfig, deep_merge(to_dict(robot), over), _where="robot")
    if shift is not None and shift != 0.0:
        try:
            robot = shift_resonances(robot, shift)
        except ConfigError as exc:
            raise ConfigError(f"robot.f0_scale / f0_shift: {exc}") from None
    return robot


def _write(cfg, kind: str, derived_dir: Path) -> str:
    path = Path(derived_dir).resolve() / f"{kind}-{_hash(to_dict(cfg))}.yaml"
    if not path.exists():
        save(cfg, path)
    return str(path)


def apply_overrides(env_cfg: EnvConfig, scenario: ScenarioConfig | None = None,
                    sets: Iterable[str] | Mapping[str, Any] | None = None,
                    derived_dir: str | Path | None = None) -> tuple[EnvConfig, ScenarioConfig]:
    """``(env_cfg, scenario)`` with the overrides applied (``scenario`` defaults to
    ``env_cfg.scenario``; the returned env config carries the returned scenario)."""
    scenario = env_cfg.scenario if scenario is None else scenario
    nested = split_overrides(parse_sets(sets))
    if nested["env"]:
        env_cfg = from_dict(EnvConfig, deep_merge(to_dict(env_cfg), nested["env"]), _where="env")
    if nested["scenario"]:
        scenario = from_dict(ScenarioConfig, deep_merge(to_dict(scenario), nested["scenario"]),
                             _where="env.scenario")
    derived_dir = default_derived_dir() if derived_dir is None else Path(derived_dir)
    if nested["robot"]:
        env_cfg = env_cfg.replace(robot=_write(derived_robot(env_cfg.robot, nested["robot"]), "robot",
                                               derived_dir))
    if nested["camera"]:
        cam = load(CameraConfig, env_cfg.camera, "camera")
        cam = from_dict(CameraConfig, deep_merge(to_dict(cam), nested["camera"]), _where="camera")
        env_cfg = env_cfg.replace(camera=_write(cam, "camera", derived_dir))
    return env_cfg.replace(scenario=scenario), scenario
