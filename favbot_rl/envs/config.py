"""Typed configs of the environment and of its scenario generator (``configs/env/*.yaml``)."""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Literal, get_args

from favbot_rl.actuation import ACTION_NVEC, DURATION_ACTION_MAX_S, check_action_duration, load_table
from favbot_rl.config import CONFIG_ROOT, ConfigError, load

ActionMode = Literal["frequency", "duration", "duration_flat", "modes"]
#: what the policy sees: the camera frame, the paper's CNN's class probabilities on it, or the
#: privileged true bearing / visibility / distance of the star (``FavbotEnv.observe``)
Observation = Literal["pixels", "class", "bearing"]
#: length of the float32 vector observations (``observation`` "class" and "bearing")
OBS_VECTOR_SIZE = {"class": 4, "bearing": 4}
OBS_CHOICES = get_args(Observation)


@dataclasses.dataclass(frozen=True)
class ScenarioConfig:
    """Where the robot and the star start, and how the star moves."""
    distance_cm: tuple[float, float] = (20.0, 60.0)     # start distance robot -> star
    bearing_deg: tuple[float, float] = (-25.0, 25.0)    # star bearing from the heading at start
    facing_jitter_deg: float = 20.0     # card faces the robot's start position +- this
    moves: int = 0                      # re-placements of the star after the first (Fig. 10c: 2)
    move_every_s: float = 60.0          # simulated time between re-placements
    move_distance_cm: tuple[float, float] = (15.0, 35.0)  # new star distance from the old one
    robot_randomization: float = 1.0    # scale of the per-episode robot perturbation (0 = nominal)
    f0_scale_range: tuple[float, float] = (1.0, 1.0)  # every resonance x U(low, high) per episode (an unknown robot)
    brightness_jitter: float = 0.05     # per-episode camera brightness offset, uniform +-
    contrast_jitter: float = 0.10       # per-episode relative contrast change, uniform +-

    def __post_init__(self):
        for name in ("distance_cm", "bearing_deg", "move_distance_cm"):
            lo, hi = getattr(self, name)
            if not lo <= hi:
                raise ConfigError(f"scenario.{name}: low {lo} > high {hi}")
        if self.distance_cm[0] <= 0:
            raise ConfigError(f"scenario.distance_cm must be > 0, got {self.distance_cm}")
        if self.moves < 0:
            raise ConfigError(f"scenario.moves must be >= 0, got {self.moves}")
        if self.move_every_s <= 0:
            raise ConfigError(f"scenario.move_every_s must be > 0, got {self.move_every_s}")
        if self.brightness_jitter < 0 or self.contrast_jitter < 0:
            raise ConfigError("scenario brightness_jitter / contrast_jitter must be >= 0")
        lo, hi = self.f0_scale_range
        if not 0.5 <= lo <= hi <= 1.5:
            raise ConfigError(f"scenario.f0_scale_range must satisfy 0.5 <= low <= high <= 1.5, got {self.f0_scale_range}")
        if self.robot_randomization < 0:
            raise ConfigError(f"scenario.robot_randomization must be >= 0, got {self.robot_randomization}")


@dataclasses.dataclass(frozen=True)
class EnvConfig:
    """One env step = one control cycle: actuate, then the vision pipeline runs (vibration off).

    Shape settings (``action_mode``, ``observation``, ``substep_s``, ``kick_slots``,
    ``exact_hit``, ``scenario.moves``) are static: they set the compiled functions. Every number (and the robot and camera they
    name) becomes the traced ``EnvParams`` (``favbot_rl.envs.params``): changing one does not
    recompile. The electrical budget is the robot's (``RobotConfig.electrical``).
    """
    robot: str = "favbot"                 # robot config name or YAML path
    robot_pool: tuple[str, ...] = ()      # more robots; each episode draws one of robot + these ("ensemble": every configs/robot/ensemble/ robot; "NAME:SUBSTRATE": on another floor)
    camera: str = "default"               # camera config name or YAML path
    action_mode: ActionMode = "frequency"  # Discrete(100) | MultiDiscrete([100, 50]) | Discrete(5000) | Discrete(4)
    duration_s: float = 1.0               # actuation duration of the frequency-only action
    modes_table: str = "set1"             # action_mode "modes": the actuation table (configs/actuation/ or YAML)
    observation: Observation = "pixels"   # uint8 (30, 40) frame | float32 (4,) CNN probs | float32 (4,) bearing
    substep_s: float = 5.0                # longest integration piece of a drive (results do not depend on it)
    kick_slots: int = 16                  # heading kicks drawn per piece at most (tail mass: tests/physics)
    vision_s: float = 3.59                # vision pipeline time (paper: 3.59 +- 0.12 s)
    vision_std_s: float = 0.12
    success_radius_cm: float = 4.0        # robot centre within this of the star: reached
    exact_hit: bool = False               # the swept-path test solves nearly straight arcs as arcs, not tangent lines (passage.first_hit)
    max_time_s: float = 300.0             # mission time limit (truncation)
    # reward
    reward_progress: float = 1.0          # per cm of distance gained
    reward_time: float = 0.02             # cost per simulated second
    reward_success: float = 20.0          # bonus on reaching the star
    scenario: ScenarioConfig = ScenarioConfig()

    def __post_init__(self):
        for name, choices in (("action_mode", ACTION_NVEC), ("observation", OBS_CHOICES)):
            if getattr(self, name) not in choices:  # direct construction (YAML: the Literal)
                raise ConfigError(f"env.{name} {getattr(self, name)!r} is not one of {list(choices)}")
        self.modes_arrays()  # ConfigError naming the table and the valid ones
        for name in ("vision_s", "success_radius_cm", "max_time_s"):
            if not getattr(self, name) > 0:
                raise ConfigError(f"env.{name} must be > 0, got {getattr(self, name)!r}")
        if not 0.01 <= self.substep_s <= 60.0:
            raise ConfigError(f"env.substep_s must be in [0.01, 60] s, got {self.substep_s!r}")
        if not isinstance(self.exact_hit, bool):
            raise ConfigError(f"env.exact_hit must be true or false, got {self.exact_hit!r}")
        if not 1 <= self.kick_slots <= 256:
            raise ConfigError(f"env.kick_slots must be an integer in 1..256, got {self.kick_slots!r}")
        if self.vision_std_s < 0:
            raise ConfigError(f"env.vision_std_s must be >= 0, got {self.vision_std_s}")
        check_action_duration(self.duration_s, "env.duration_s")

    def modes_arrays(self):
        """``(freq_khz float32 (4,), duration_s float32 (4,))`` of ``modes_table`` in
        ``actuation.Mode`` order (STRAIGHT, LEFT, RIGHT, SEARCH): the ``modes`` actions."""
        if not isinstance(self.modes_table, str):
            raise ConfigError(f"env.modes_table must be a table name or YAML path, got {self.modes_table!r}")
        try:
            table = load_table(self.modes_table)
        except (ConfigError, OSError) as exc:
            raise ConfigError(f"env.modes_table {self.modes_table!r}: {exc}") from None
        freq, dur = table.mode_arrays()
        for d in dur.tolist():
            check_action_duration(round(d, 1), f"env.modes_table {self.modes_table!r} duration")
        return freq, dur

    def pool_robots(self) -> tuple[str, ...]:
        """``robot_pool`` with ``ensemble`` expanded to every ``configs/robot/ensemble/`` robot."""
        out = []
        for name in self.robot_pool:
            if name == "ensemble":
                found = sorted(f"ensemble/{p.stem}" for p in (CONFIG_ROOT / "robot" / "ensemble").glob("*.yaml"))
                if not found:
                    raise ConfigError("env.robot_pool 'ensemble': no robots in configs/robot/ensemble/")
                out += found
            else:
                out.append(name)
        return tuple(out)

    def longest_drive_s(self) -> float:
        """The longest actuation this env's actions can command."""
        if self.action_mode == "frequency":
            return self.duration_s
        if self.action_mode == "modes":
            return float(max(self.modes_arrays()[1]))
        return DURATION_ACTION_MAX_S

    def replace(self, **kw) -> "EnvConfig":
        return dataclasses.replace(self, **kw)


def load_env_config(name_or_path: str | Path = "default", **overrides) -> EnvConfig:
    cfg = _relocated(load(EnvConfig, name_or_path, "env"), name_or_path)
    return dataclasses.replace(cfg, **overrides) if overrides else cfg


def _relocated(cfg: EnvConfig, name_or_path: str | Path) -> EnvConfig:
    """``cfg`` loaded from a run's ``env_config.yaml`` after the run was moved or copied.

    The YAML names its derived robot and camera (``envs.overrides``: content-hashed files in the
    run's ``derived/``) by the absolute path they had when it was written. Where that path is gone
    and a ``derived/`` beside the YAML holds a file of that name, that file is used. The hash in
    the name is of the content, so the file is the same config."""
    path = Path(name_or_path)
    if path.suffix not in (".yaml", ".yml") or not path.is_file():
        return cfg
    here = path.parent / "derived"
    moved = {}
    for field in ("robot", "camera"):
        named = Path(getattr(cfg, field))
        if named.suffix == ".yaml" and not named.exists() and (here / named.name).is_file():
            moved[field] = str((here / named.name).resolve())
    return cfg.replace(**moved) if moved else cfg
