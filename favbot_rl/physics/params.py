"""Robot configuration (YAML) and the traced parameter pytree of the bristle model.

``RobotConfig`` is what a person edits: bristle geometry, material, the list of modes
(each tied to one bristle, a beam boundary condition and mode order), friction, drive,
noise. ``RobotParams`` is what the JAX model consumes: a ``flax.struct`` pytree of arrays,
passed as a *traced* argument so ``jax.vmap`` over parameter sets (domain randomisation)
and ``jax.grad`` (calibration) work without recompiling. Resonance frequencies are never
stored: they are derived from geometry in ``favbot_rl.physics.model.mode_frequencies_khz``.
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path
from typing import Literal

import jax.numpy as jnp
import numpy as np
from flax import struct

from favbot_rl import config as cfgio

#: Clamped-root Euler-Bernoulli eigenvalues beta_n * L for the tip condition.
BEAM_EIGENVALUES = {
    "free": (1.87510, 4.69409, 7.85476),
    "guided": (2.36502, 5.49780, 8.63938),
    "pinned": (3.92660, 7.06858, 10.21018),
}
Boundary = Literal["free", "guided", "pinned"]

#: Substrate parameter sets: friction scale (threshold), stick-slip efficiency, Q scale.
#: Glass is the characterised default; PTFE has mu_s ~ mu_k (weak stick-slip, lossy);
#: "silicon" is read as a polished wafer (harder contact, higher friction).
SUBSTRATES = {
    "glass": {"mu_scale": 1.00, "efficiency": 1.00, "q_scale": 1.00},
    "teflon": {"mu_scale": 1.00, "efficiency": 0.50, "q_scale": 0.80},
    "silicon": {"mu_scale": 1.30, "efficiency": 0.80, "q_scale": 0.90},
}


def _positive(name: str, value: float) -> None:
    if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
        raise cfgio.ConfigError(f"{name} must be a positive finite number, got {value!r}")


@dataclasses.dataclass(frozen=True)
class BristleConfig:
    """One stainless-steel bristle and the contact point at its tip."""
    name: str                 # front / left / right
    diameter_mm: float        # wire diameter
    length_mm: float          # free length
    angle_deg: float          # contact position around the body axis (0 = front, CCW)

    def __post_init__(self):
        _positive(f"bristle {self.name!r} diameter_mm", self.diameter_mm)
        _positive(f"bristle {self.name!r} length_mm", self.length_mm)


@dataclasses.dataclass(frozen=True)
class ModeConfig:
    """A damped resonance of one bristle, seen through the whole robot."""
    bristle: int              # index into ``bristles`` whose geometry sets f0
    boundary: Boundary        # effective tip boundary condition in contact
    order: int                # mode order 1..3 of that boundary condition
    calib: float              # calibration factor on the beam-theory frequency
    q: float                  # quality factor
    gain: float               # modal participation gain
    phi_deg: float            # slip direction at the contacts, body frame (0 = forward)
    psi_deg: float            # rectification phase (0: one-signed, +-90: reverses across f0)
    share: tuple[float, float, float]  # signed participation at (front, left, right)

    def __post_init__(self):
        if self.order not in (1, 2, 3):
            raise cfgio.ConfigError(f"mode order must be 1, 2 or 3, got {self.order!r}")
        _positive("mode calib", self.calib)
        _positive("mode q (quality factor)", self.q)
        _positive("mode gain", self.gain)


@dataclasses.dataclass(frozen=True)
class NoiseConfig:
    """Per-episode randomisation (``dynamics.perturb``) and the processes of a drive.

    The per-episode part is the robot's manufacturing tolerance and the floor: bristles cut
    and bent by hand (length, diameter, tilt), a centre of mass known to about half a
    millimetre, the modal spread this leaves (Q, gain, resonance), friction, floor tilt.
    """
    # per episode (``perturb``): tolerances
    length_rel_sigma: float = 0.005  # bristle free length (12 mm: 60 um), relative
    diameter_rel_sigma: float = 0.005  # wire diameter, relative (commercial wire tolerance)
    bristle_tilt_sigma_deg: float = 1.0  # bristle tilt from vertical
    com_sigma_mm: float = 0.5        # centre-of-mass shift (feeds contact loads)
    f0_global_sigma: float = 0.003   # common relative resonance shift (glue, contact)
    f0_mode_sigma: float = 0.003     # per-mode relative resonance shift
    q_log_sigma: float = 0.10        # lognormal spread of Q
    gain_log_sigma: float = 0.05     # lognormal spread of modal gains
    mu_log_sigma: float = 0.10       # lognormal spread of static friction
    tilt_sigma_deg: float = 0.3      # floor tilt: gravity drift while vibrating
    # the processes of a drive (``dynamics.integrate``)
    f0_jitter_sigma: float = 0.001   # local contact-stiffness jitter of every f0, per actuation
    mu_jitter_sigma: float = 0.015   # local friction jitter, per actuation
    speed_sigma: float = 0.06        # OU speed multiplier 1 + x, stationary std of x
    speed_tau_s: float = 0.5         # OU correlation time (also of the contact jitters)
    heading_diffusion: float = 1e-4  # rad^2 per cm travelled
    kick_rate_per_cm: float = 0.01   # heading jumps per cm travelled (small obstacles)
    kick_sigma_rad: float = 0.08     # size of a heading jump
    bounce_kick_rate: float = 1.0    # heading jumps per second per unit of contact bounce
    bounce_kick_sigma_rad: float = 0.25  # size of a bounce jump (rare and large: the erratic modes)

    def __post_init__(self):
        for f in dataclasses.fields(self):
            v = getattr(self, f.name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v >= 0):
                raise cfgio.ConfigError(f"noise.{f.name} must be a finite number >= 0, got {v!r}")
        _positive("noise.speed_tau_s", self.speed_tau_s)
        if self.speed_sigma > 0.3:
            raise cfgio.ConfigError(f"noise.speed_sigma must be <= 0.3 (the multiplier 1 + x stays "
                                    f"positive), got {self.speed_sigma!r}")


@dataclasses.dataclass(frozen=True)
class ElectricalConfig:
    """The robot's electrical budget (paper Table III): what each part draws, and the battery."""
    battery_v: float = 3.7         # LiPo cell
    battery_mah: float = 40.0
    mcu_w: float = 0.660           # drawn whenever the robot is on
    driver_w: float = 0.007
    boost_w: float = 0.140
    camera_w: float = 0.375        # only while capturing (the vision pipeline)
    piezo_nf: float = 13.9         # P = f C V_eff^2 / 2 (4 mW at 1 kHz with the 24 V drive)

    def __post_init__(self):
        for f in dataclasses.fields(self):
            v = getattr(self, f.name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v >= 0):
                raise cfgio.ConfigError(f"electrical.{f.name} must be a finite number >= 0, got {v!r}")
        for name in ("battery_v", "battery_mah", "piezo_nf"):
            _positive(f"electrical.{name}", getattr(self, name))

    @property
    def battery_j(self) -> float:
        return self.battery_v * self.battery_mah * 3.6


@dataclasses.dataclass(frozen=True)
class RobotConfig:
    """The whole robot: geometry, material, drive, contact mechanics and modes."""
    name: str
    bristles: tuple[BristleConfig, ...]
    modes: tuple[ModeConfig, ...]
    youngs_modulus_gpa: float = 193.0   # SAE 304
    density_kg_m3: float = 8000.0       # SAE 304
    tilt_deg: float = 20.0              # bristle tilt from vertical
    contact_radius_cm: float = 1.0      # contacts 120 deg apart on this radius
    mass_g: float = 21.7
    payload_g: float = 0.0
    com_offset_mm: tuple[float, float] = (0.0, 0.0)
    load_sensitivity: float = 1.0       # k_N: 0 = equal loads, 1 = exact statics
    load_f0_coupling: float = 0.02      # relative f0 shift per unit extra load on a bristle
    voltage_v: float = 24.0
    rolloff_khz: float = 23.0           # driver/piezo first-order roll-off
    mu_s: float = 1.0                   # friction threshold (drive units; gauge fixed)
    softness: float = 0.02              # smooth dead-zone width (drive units)
    bounce_threshold: float = 2.0       # a_hop: tip drive per unit load past which it hops
    speed_scale_cm_s: float = 1.0       # drift per drive unit above threshold
    tilt_drift_cm_s_per_deg: float = 0.3  # downhill drift of a vibrating robot per degree
    substrate: str = "glass"
    noise: NoiseConfig = NoiseConfig()
    electrical: ElectricalConfig = ElectricalConfig()

    def __post_init__(self):
        if len(self.bristles) != 3:
            raise cfgio.ConfigError(f"FAVbot has 3 bristles, got {len(self.bristles)}")
        if not self.modes:
            raise cfgio.ConfigError("at least one mode is needed")
        for m in self.modes:
            if not 0 <= m.bristle < len(self.bristles):
                raise cfgio.ConfigError(f"mode bristle index {m.bristle} not in 0..2")
        for name in ("youngs_modulus_gpa", "density_kg_m3", "contact_radius_cm", "mass_g",
                     "voltage_v", "rolloff_khz", "mu_s", "softness", "bounce_threshold", "speed_scale_cm_s",
                     ):
            _positive(name, getattr(self, name))
        if not 0 < self.tilt_deg < 90:
            raise cfgio.ConfigError(f"tilt_deg must be in (0, 90), got {self.tilt_deg!r}")
        if self.payload_g < 0:
            raise cfgio.ConfigError(f"payload_g must be >= 0, got {self.payload_g!r}")
        if not 0 <= self.load_sensitivity <= 1:
            raise cfgio.ConfigError(f"load_sensitivity must be in [0, 1], got {self.load_sensitivity!r}")
        if self.substrate not in SUBSTRATES:
            raise cfgio.ConfigError(f"unknown substrate {self.substrate!r}; choices: {sorted(SUBSTRATES)}")

    def replace(self, **kw) -> "RobotConfig":
        return dataclasses.replace(self, **kw)

    def params(self) -> "RobotParams":
        return RobotParams.from_config(self)


@struct.dataclass
class NoiseParams:
    """Traced per-sub-step noise scales (see ``NoiseConfig``)."""
    f0_jitter_sigma: jnp.ndarray
    mu_jitter_sigma: jnp.ndarray
    speed_sigma: jnp.ndarray
    speed_tau_s: jnp.ndarray
    heading_diffusion: jnp.ndarray
    kick_rate_per_cm: jnp.ndarray
    kick_sigma_rad: jnp.ndarray
    bounce_kick_rate: jnp.ndarray
    bounce_kick_sigma_rad: jnp.ndarray

    @classmethod
    def from_config(cls, n: NoiseConfig) -> "NoiseParams":
        return cls(**{f.name: jnp.float32(getattr(n, f.name))
                      for f in dataclasses.fields(cls)})


@struct.dataclass
class SpreadParams:
    """Traced per-episode randomisation scales of ``dynamics.perturb`` (see ``NoiseConfig``)."""
    f0_global_sigma: jnp.ndarray
    f0_mode_sigma: jnp.ndarray
    q_log_sigma: jnp.ndarray
    gain_log_sigma: jnp.ndarray
    com_sigma_cm: jnp.ndarray
    mu_log_sigma: jnp.ndarray
    tilt_sigma_deg: jnp.ndarray
    length_rel_sigma: jnp.ndarray
    diameter_rel_sigma: jnp.ndarray
    bristle_tilt_sigma_deg: jnp.ndarray

    @classmethod
    def from_config(cls, n: NoiseConfig) -> "SpreadParams":
        f32 = jnp.float32
        return cls(f0_global_sigma=f32(n.f0_global_sigma), f0_mode_sigma=f32(n.f0_mode_sigma),
                   q_log_sigma=f32(n.q_log_sigma), gain_log_sigma=f32(n.gain_log_sigma),
                   com_sigma_cm=f32(n.com_sigma_mm / 10.0), mu_log_sigma=f32(n.mu_log_sigma),
                   tilt_sigma_deg=f32(n.tilt_sigma_deg), length_rel_sigma=f32(n.length_rel_sigma),
                   diameter_rel_sigma=f32(n.diameter_rel_sigma),
                   bristle_tilt_sigma_deg=f32(n.bristle_tilt_sigma_deg))


@struct.dataclass
class PowerParams:
    """Traced electrical budget (``ElectricalConfig``; the piezo's drive voltage is the robot's)."""
    base_w: jnp.ndarray      # () MCU + driver + boost converter, drawn whenever the robot is on
    camera_w: jnp.ndarray    # () while the vision pipeline runs
    piezo_nf: jnp.ndarray    # () piezo capacitance
    battery_j: jnp.ndarray   # () battery energy

    @classmethod
    def from_config(cls, e: ElectricalConfig) -> "PowerParams":
        return cls(base_w=jnp.float32(e.mcu_w + e.driver_w + e.boost_w), camera_w=jnp.float32(e.camera_w),
                   piezo_nf=jnp.float32(e.piezo_nf), battery_j=jnp.float32(e.battery_j))


@struct.dataclass
class RobotParams:
    """Traced parameters of the bristle model (all float32 arrays). K modes, 3 contacts."""
    diameter_m: jnp.ndarray      # (3,) bristle diameters
    length_m: jnp.ndarray        # (3,) bristle lengths
    wave_speed: jnp.ndarray      # () sqrt(E / rho), m/s
    contact_xy: jnp.ndarray      # (3, 2) contact points in the body frame, cm
    tilt_rad: jnp.ndarray        # () bristle tilt
    mass_g: jnp.ndarray          # () robot mass
    payload_g: jnp.ndarray       # () payload mass
    com_cm: jnp.ndarray          # (2,) centre-of-mass offset, body frame
    load_sensitivity: jnp.ndarray  # ()
    load_f0_coupling: jnp.ndarray  # ()
    rolloff_khz: jnp.ndarray     # ()
    voltage_v: jnp.ndarray       # ()
    mu_s: jnp.ndarray            # () friction threshold per unit normal load
    softness: jnp.ndarray        # () dead-zone smoothing
    bounce_threshold: jnp.ndarray  # () tip drive per unit load past which the tip hops
    speed_scale: jnp.ndarray     # () cm/s per drive unit
    efficiency: jnp.ndarray      # () substrate stick-slip efficiency
    tilt_floor_rad: jnp.ndarray  # (2,) floor slope (x, y) in the world frame
    tilt_drift: jnp.ndarray      # () cm/s of downhill drift per rad of slope
    mode_bristle: jnp.ndarray    # (K, 3) one-hot owner bristle of each mode
    mode_eig: jnp.ndarray        # (K,) beam eigenvalue beta*L
    mode_calib: jnp.ndarray      # (K,) calibration factor
    mode_q: jnp.ndarray          # (K,) quality factor
    mode_gain: jnp.ndarray       # (K,) gain
    mode_phi: jnp.ndarray        # (K,) slip direction, rad
    mode_psi: jnp.ndarray        # (K,) rectification phase, rad
    mode_share: jnp.ndarray      # (K, 3) signed participation at the contacts
    f0_scale: jnp.ndarray        # (K,) per-episode multiplicative resonance shift
    noise: "NoiseParams"         # per-sub-step noise scales
    spread: "SpreadParams"       # per-episode randomisation scales
    power: "PowerParams"         # electrical budget

    @property
    def num_modes(self) -> int:
        return self.mode_q.shape[-1]

    @classmethod
    def from_config(cls, cfg: RobotConfig) -> "RobotParams":
        sub = SUBSTRATES[cfg.substrate]
        f32 = lambda x: jnp.asarray(np.asarray(x, dtype=np.float64), dtype=jnp.float32)
        ang = np.deg2rad([b.angle_deg for b in cfg.bristles])
        contacts = cfg.contact_radius_cm * np.stack([np.cos(ang), np.sin(ang)], axis=-1)
        k = len(cfg.modes)
        owner = np.zeros((k, 3))
        owner[np.arange(k), [m.bristle for m in cfg.modes]] = 1.0
        return cls(
            diameter_m=f32([b.diameter_mm * 1e-3 for b in cfg.bristles]),
            length_m=f32([b.length_mm * 1e-3 for b in cfg.bristles]),
            wave_speed=f32(math.sqrt(cfg.youngs_modulus_gpa * 1e9 / cfg.density_kg_m3)),
            contact_xy=f32(contacts),
            tilt_rad=f32(math.radians(cfg.tilt_deg)),
            mass_g=f32(cfg.mass_g),
            payload_g=f32(cfg.payload_g),
            com_cm=f32(np.asarray(cfg.com_offset_mm) / 10.0),
            load_sensitivity=f32(cfg.load_sensitivity),
            load_f0_coupling=f32(cfg.load_f0_coupling),
            rolloff_khz=f32(cfg.rolloff_khz),
            voltage_v=f32(cfg.voltage_v),
            mu_s=f32(cfg.mu_s * sub["mu_scale"]),
            softness=f32(cfg.softness),
            bounce_threshold=f32(cfg.bounce_threshold),
            speed_scale=f32(cfg.speed_scale_cm_s),
            efficiency=f32(sub["efficiency"]),
            tilt_floor_rad=f32([0.0, 0.0]),
            tilt_drift=f32(cfg.tilt_drift_cm_s_per_deg * 180.0 / math.pi),
            mode_bristle=f32(owner),
            mode_eig=f32([BEAM_EIGENVALUES[m.boundary][m.order - 1] for m in cfg.modes]),
            mode_calib=f32([m.calib for m in cfg.modes]),
            mode_q=f32([m.q * sub["q_scale"] for m in cfg.modes]),
            mode_gain=f32([m.gain for m in cfg.modes]),
            mode_phi=f32(np.deg2rad([m.phi_deg for m in cfg.modes])),
            mode_psi=f32(np.deg2rad([m.psi_deg for m in cfg.modes])),
            mode_share=f32([m.share for m in cfg.modes]),
            f0_scale=f32(np.ones(k)),
            noise=NoiseParams.from_config(cfg.noise),
            spread=SpreadParams.from_config(cfg.noise),
            power=PowerParams.from_config(cfg.electrical),
        )


def shift_resonances(robot: RobotConfig, shift: float) -> RobotConfig:
    """``robot`` with every mode's resonance scaled by ``1 + shift`` (each ``calib``), renamed
    ``<name>_f0x<1 + shift>``: a robot whose bristles drifted (``favbot-rl compare``'s
    perturbed robot, the ablations' ``robot.f0_shift``)."""
    if isinstance(shift, bool) or not isinstance(shift, (int, float)) or not -0.5 < shift < 0.5:
        raise cfgio.ConfigError(f"f0 shift must be a number in (-0.5, 0.5), got {shift!r}")
    modes = tuple(dataclasses.replace(m, calib=m.calib * (1.0 + shift)) for m in robot.modes)
    return robot.replace(name=f"{robot.name}_f0x{1.0 + shift:.3f}", modes=modes)


def load_robot(name_or_path: str | Path = "favbot", **overrides) -> RobotConfig:
    """Load a robot config by name (``configs/robot/<name>.yaml``) or path."""
    cfg = cfgio.load(RobotConfig, name_or_path, "robot")
    return dataclasses.replace(cfg, **overrides) if overrides else cfg
