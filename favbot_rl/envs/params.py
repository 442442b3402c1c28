"""The env's traced numbers: ``EnvParams``, beside the robot's ``RobotParams``.

Everything numeric about an episode's world lives here and is carried in the env state
(``Sim.params``), so a batch may mix values (``jax.vmap`` over params: domain
randomisation over vision latency, reward weights or robots) and an ablation over any
numeric env field compiles once. Shape settings stay static on ``FavbotEnv``
(``EnvStatic``).
"""

from __future__ import annotations

import dataclasses
import math

import jax
import jax.numpy as jnp
from flax import struct

from favbot_rl.camera import CameraConfig, CameraParams, CameraStatic
from favbot_rl.envs.config import EnvConfig, ScenarioConfig
from favbot_rl.physics.params import RobotConfig, RobotParams


@struct.dataclass
class ScenarioParams:
    """Traced numbers of the default scenario generator (``ScenarioConfig``, angles in rad)."""
    distance_cm: jnp.ndarray         # (2,) start distance robot -> star, low / high
    bearing_rad: jnp.ndarray         # (2,) star bearing from the start heading, low / high
    facing_jitter_rad: jnp.ndarray   # () card faces the robot's start +- this
    move_every_s: jnp.ndarray        # () simulated time between re-placements
    move_distance_cm: jnp.ndarray    # (2,) new star distance from the old one, low / high
    robot_randomization: jnp.ndarray  # () scale of the per-episode robot perturbation
    f0_scale_range: jnp.ndarray      # (2,) every resonance x U(low, high) per episode
    brightness_jitter: jnp.ndarray   # () per-episode camera brightness offset, uniform +-
    contrast_jitter: jnp.ndarray     # () per-episode relative contrast change, uniform +-

    @classmethod
    def from_config(cls, cfg: ScenarioConfig) -> "ScenarioParams":
        f32 = lambda x: jnp.asarray(x, jnp.float32)
        # degrees -> radians as float32 (the values the generator has always used)
        rad = lambda d: float(jnp.deg2rad(d))
        return cls(distance_cm=f32(cfg.distance_cm), bearing_rad=f32([rad(b) for b in cfg.bearing_deg]),
                   facing_jitter_rad=f32(rad(cfg.facing_jitter_deg)), move_every_s=f32(cfg.move_every_s),
                   move_distance_cm=f32(cfg.move_distance_cm),
                   robot_randomization=f32(cfg.robot_randomization), f0_scale_range=f32(cfg.f0_scale_range),
                   brightness_jitter=f32(cfg.brightness_jitter), contrast_jitter=f32(cfg.contrast_jitter))


@struct.dataclass
class EnvParams:
    """Traced numbers of one env (all float32; a pytree, vmappable)."""
    robots: RobotParams              # (R, ...) the nominal robots; each episode draws one, then perturbs it
    camera: CameraParams             # the nominal camera, brightness / contrast jittered per episode
    scenario: ScenarioParams
    duration_s: jnp.ndarray          # () the frequency-only action's actuation time
    vision_s: jnp.ndarray            # () vision pipeline time, mean
    vision_std_s: jnp.ndarray        # () and std
    success_radius_cm: jnp.ndarray   # () robot centre within this of the star: reached
    max_time_s: jnp.ndarray          # () mission time limit
    reward_progress: jnp.ndarray     # () per cm gained
    reward_time: jnp.ndarray         # () cost per simulated second
    reward_success: jnp.ndarray      # () bonus on arrival
    modes_freq_khz: jnp.ndarray      # (4,) the modes action's frequencies (``modes_table``), ``Mode`` order
    modes_duration_s: jnp.ndarray    # (4,) and durations

    @property
    def robot(self) -> RobotParams:
        """The first nominal robot (the env's ``robot``)."""
        return jax.tree_util.tree_map(lambda x: x[0], self.robots)

    @classmethod
    def from_config(cls, cfg: EnvConfig, robots: tuple[RobotConfig, ...], camera: CameraConfig) -> "EnvParams":
        f32 = jnp.float32
        freq, dur = cfg.modes_arrays()
        cam = jax.tree_util.tree_map(f32, camera.params())
        stacked = jax.tree_util.tree_map(lambda *x: jnp.stack(x), *(r.params() for r in robots))
        return cls(robots=stacked, camera=cam, scenario=ScenarioParams.from_config(cfg.scenario),
                   duration_s=f32(cfg.duration_s), vision_s=f32(cfg.vision_s),
                   vision_std_s=f32(cfg.vision_std_s), success_radius_cm=f32(cfg.success_radius_cm),
                   max_time_s=f32(cfg.max_time_s), reward_progress=f32(cfg.reward_progress),
                   reward_time=f32(cfg.reward_time), reward_success=f32(cfg.reward_success),
                   modes_freq_khz=jnp.asarray(freq, f32), modes_duration_s=jnp.asarray(dur, f32))


@dataclasses.dataclass(frozen=True)
class EnvStatic:
    """Shape settings of an env (hashable): what its compiled functions depend on."""
    action_mode: str
    observation: str
    substep_s: float     # longest piece of a drive
    pieces: int          # pieces of the longest drive the actions command
    kick_slots: int      # kicks drawn per piece at most
    moves: int
    camera: CameraStatic
    num_modes: int
    num_robots: int      # nominal robots an episode draws from
    exact_hit: bool = False   # passage.first_hit's exact (not tangent-line) nearly straight arcs

    @property
    def card(self) -> bool:
        """An upright card stops the robot that reaches it; a floor star is driven over."""
        return self.camera.mode == "upright"

    @classmethod
    def from_config(cls, cfg: EnvConfig, robots: tuple[RobotConfig, ...], camera: CameraConfig) -> "EnvStatic":
        pieces = max(1, math.ceil(cfg.longest_drive_s() / cfg.substep_s - 1e-6))
        return cls(action_mode=cfg.action_mode, observation=cfg.observation, substep_s=cfg.substep_s,
                   pieces=pieces, kick_slots=cfg.kick_slots, moves=cfg.scenario.moves,
                   camera=camera.static(), num_modes=len(robots[0].modes), num_robots=len(robots),
                   exact_hit=cfg.exact_hit)
