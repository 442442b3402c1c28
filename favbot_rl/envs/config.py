"""Typed configs of the environment and of its scenario generator (``configs/env/*.yaml``)."""

from __future__ import annotations

import dataclasses
from typing import Literal, get_args

import numpy as np

from favbot_rl.config import ConfigError, load

ActionMode = Literal["frequency", "duration", "duration_flat", "modes"]
#: what the policy sees: the camera frame, the paper's CNN's class probabilities on it, or the
#: privileged true bearing / visibility / distance of the star (``FavbotEnv.observe``)
Observation = Literal["pixels", "class", "bearing"]
N_FREQ = 100        # actions k -> (k + 1) kHz
N_DURATION = 50     # duration index j -> (j + 1) x 100 ms (the firmware's unit)
N_MODES = 4         # modes action i -> actuation.Mode(i): STRAIGHT, LEFT, RIGHT, SEARCH
DURATION_UNIT_S = 0.1
#: choices per action component of each action mode
ACTION_NVEC = {"frequency": (N_FREQ,), "duration": (N_FREQ, N_DURATION),
               "duration_flat": (N_FREQ * N_DURATION,), "modes": (N_MODES,)}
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
        if self.robot_randomization < 0:
            raise ConfigError(f"scenario.robot_randomization must be >= 0, got {self.robot_randomization}")


@dataclasses.dataclass(frozen=True)
class EnvConfig:
    """One env step = one control cycle: actuate, then the vision pipeline runs (vibration off)."""
    robot: str = "favbot"                 # robot config name or YAML path
    camera: str = "default"               # camera config name or YAML path
    action_mode: ActionMode = "frequency"  # Discrete(100) | MultiDiscrete([100, 50]) | Discrete(5000) | Discrete(4)
    duration_s: float = 1.0               # actuation duration of the frequency-only action
    modes_table: str = "set1"             # action_mode "modes": the actuation table (configs/actuation/ or YAML)
    observation: Observation = "pixels"   # uint8 (30, 40) frame | float32 (4,) CNN probs | float32 (4,) bearing
    n_substeps: int = 1                   # pose sub-steps per actuation (noise per sub-step)
    vision_s: float = 3.59                # vision pipeline time (paper: 3.59 +- 0.12 s)
    vision_std_s: float = 0.12
    success_radius_cm: float = 4.0        # robot centre within this of the star: reached
    max_time_s: float = 300.0             # mission time limit (truncation)
    # energy (Table III): the camera draws only while capturing (the vision pipeline)
    battery_v: float = 3.7
    battery_mah: float = 40.0
    mcu_w: float = 0.660
    driver_w: float = 0.007
    boost_w: float = 0.140
    camera_w: float = 0.375
    piezo_nf: float = 13.9                # P = f C V^2 / 2 with the roll-off voltage: 4 mW @ 1 kHz
    # reward
    reward_progress: float = 1.0          # per cm of distance gained
    reward_time: float = 0.02             # cost per simulated second
    reward_success: float = 20.0          # bonus on reaching the star
    scenario: ScenarioConfig = ScenarioConfig()

    def __post_init__(self):
        for name, choices in (("action_mode", ACTION_NVEC), ("observation", OBS_CHOICES)):
            if getattr(self, name) not in choices:  # direct construction (YAML: the Literal)
                raise ConfigError(f"env.{name} {getattr(self, name)!r} is not one of {list(choices)}")
        if self.action_mode == "modes":
            self.modes_arrays()  # ConfigError naming the table and the valid ones
        positive = ("duration_s", "vision_s", "success_radius_cm", "max_time_s", "battery_v",
                    "battery_mah", "piezo_nf")
        for name in positive:
            if not getattr(self, name) > 0:
                raise ConfigError(f"env.{name} must be > 0, got {getattr(self, name)!r}")
        if self.n_substeps < 1:
            raise ConfigError(f"env.n_substeps must be >= 1, got {self.n_substeps}")
        if self.vision_std_s < 0:
            raise ConfigError(f"env.vision_std_s must be >= 0, got {self.vision_std_s}")
        units = self.duration_s / DURATION_UNIT_S
        if abs(units - round(units)) > 1e-6:
            raise ConfigError(f"env.duration_s must be a multiple of 0.1 s, got {self.duration_s}")

    def modes_arrays(self):
        """``(freq_khz float32 (4,), duration_s float32 (4,))`` of ``modes_table`` in
        ``actuation.Mode`` order (STRAIGHT, LEFT, RIGHT, SEARCH): the ``modes`` actions."""
        from favbot_rl.actuation import Mode, load_table

        if not isinstance(self.modes_table, str):
            raise ConfigError(f"env.modes_table must be a table name or YAML path, got {self.modes_table!r}")
        try:
            table = load_table(self.modes_table)
        except (ConfigError, OSError) as exc:
            raise ConfigError(f"env.modes_table {self.modes_table!r}: {exc}") from None
        settings = [table[m] for m in Mode]
        return (np.array([s.freq_khz for s in settings], np.float32),
                np.array([s.duration_s for s in settings], np.float32))

    @property
    def battery_j(self) -> float:
        return self.battery_v * self.battery_mah * 3.6

    def replace(self, **kw) -> "EnvConfig":
        return dataclasses.replace(self, **kw)


def load_env_config(name_or_path: str = "default", **overrides) -> EnvConfig:
    cfg = load(EnvConfig, name_or_path, "env")
    return dataclasses.replace(cfg, **overrides) if overrides else cfg


def piezo_power_w(freq_khz, cfg: EnvConfig, rolloff_khz: float):
    """P = f C V_eff^2 / 2 with V_eff = 24 V through the first-order roll-off (Table III)."""
    v_eff2 = 24.0 ** 2 / (1.0 + (freq_khz / rolloff_khz) ** 2)
    return freq_khz * 1e3 * 0.5 * cfg.piezo_nf * 1e-9 * v_eff2

