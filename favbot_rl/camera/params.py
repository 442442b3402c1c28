"""The camera's configs: traced numbers (``CameraParams``), shape settings
(``CameraStatic``) and the YAML config that builds both (``CameraConfig``, angles in degrees)."""

from __future__ import annotations

import dataclasses
import math
from typing import Literal

import jax.numpy as jnp
from flax import struct

from favbot_rl.config import ConfigError, load

#: Inner/outer radius ratio of the regular pentagram, (3 - sqrt 5) / 2: there each
#: tip-right edge k is collinear with tip-left edge k+2.
PENTAGRAM_RATIO = (3.0 - math.sqrt(5.0)) / 2.0


@struct.dataclass
class CameraParams:
    """Traced camera and scene numbers (a pytree: vmap over it for domain randomisation);
    grey levels, brightness and noise are fractions of full scale (1.0 = 255)."""

    height_cm: float = 3.0  # camera above the floor (body 4.5 cm incl. bristles)
    pitch_rad: float = 0.0  # camera tilt, positive = looking down
    hfov_rad: float = math.radians(60.0)  # horizontal field of view (paper: 60 deg)
    cam_offset_cm: float = 1.5  # camera ahead of the body centre (= body radius)
    star_outer_cm: float = 2.5  # tip radius of the star
    star_inner_ratio: float = PENTAGRAM_RATIO  # inner/tip radius; read if CameraStatic.star="general"
    star_height_cm: float = 3.0  # upright mode: star centre above the floor
    card_half_width_cm: float = 3.0  # card half-extent along the card's horizontal
    card_half_height_cm: float = 3.0  # card half-extent along the card's vertical
    floor_level: float = 0.35  # floor (below the horizon)
    background_level: float = 0.6  # background (above the horizon)
    card_level: float = 0.9  # white card around the star (and its back)
    star_level: float = 0.1  # printed star
    brightness: float = 0.0  # added to every level
    contrast: float = 1.0  # levels scaled about mid-grey 0.5
    noise_std: float = 0.02  # sensor noise std

    def focal_px(self, cols: int = 40):
        """Focal length in pixels (square pixels, principal point at the centre)."""
        return 0.5 * cols / jnp.tan(0.5 * self.hfov_rad)


@struct.dataclass
class CameraStatic:
    """Shape settings (hashable, no pytree leaves: safe to pass through jit and vmap)."""

    rows: int = struct.field(pytree_node=False, default=30)
    cols: int = struct.field(pytree_node=False, default=40)
    supersample: int = struct.field(pytree_node=False, default=1)  # k x k samples/pixel
    mode: str = struct.field(pytree_node=False, default="upright")  # or "floor"
    #: "pentagram": regular star (ratio PENTAGRAM_RATIO, 5 lines, fastest; ignores
    #: params.star_inner_ratio) or "general" (any ratio, 10 lines).
    star: str = struct.field(pytree_node=False, default="pentagram")


_P, _S = CameraParams(), CameraStatic()  # the single source of the defaults below


@dataclasses.dataclass(frozen=True)
class CameraConfig:
    """YAML camera config (``configs/camera/``): ``CameraStatic`` + ``CameraParams`` fields
    and defaults, with angles in degrees."""

    rows: int = _S.rows  # image rows (paper: 30)
    cols: int = _S.cols  # image columns (paper: 40)
    supersample: int = _S.supersample  # k x k coverage samples per pixel (1 = analytic)
    mode: Literal["upright", "floor"] = _S.mode  # card standing up, or star on the floor
    star: Literal["pentagram", "general"] = _S.star  # regular star (fast) or any ratio
    height_cm: float = _P.height_cm
    pitch_deg: float = math.degrees(_P.pitch_rad)  # positive = looking down
    hfov_deg: float = math.degrees(_P.hfov_rad)
    cam_offset_cm: float = _P.cam_offset_cm
    star_outer_cm: float = _P.star_outer_cm
    star_inner_ratio: float = _P.star_inner_ratio
    star_height_cm: float = _P.star_height_cm
    card_half_width_cm: float = _P.card_half_width_cm
    card_half_height_cm: float = _P.card_half_height_cm
    floor_level: float = _P.floor_level
    background_level: float = _P.background_level
    card_level: float = _P.card_level
    star_level: float = _P.star_level
    brightness: float = _P.brightness
    contrast: float = _P.contrast
    noise_std: float = _P.noise_std

    def __post_init__(self) -> None:
        checks = {"rows": self.rows > 0, "cols": self.cols > 0, "supersample": self.supersample >= 1,
                  "height_cm": self.height_cm > 0, "pitch_deg": abs(self.pitch_deg) < 80,
                  "hfov_deg": 0 < self.hfov_deg < 170, "star_outer_cm": self.star_outer_cm > 0,
                  "star_inner_ratio": 0 < self.star_inner_ratio < 1,
                  "star_height_cm": self.mode == "floor" or self.star_height_cm >= self.star_outer_cm,
                  "card_half_width_cm": self.card_half_width_cm >= self.star_outer_cm,
                  "card_half_height_cm": self.card_half_height_cm >= self.star_outer_cm,
                  "noise_std": self.noise_std >= 0, "contrast": self.contrast >= 0}
        for name in (n for n, ok in checks.items() if not ok):
            raise ConfigError(f"camera config: {name}={getattr(self, name)!r} is out of range")
        if self.star == "pentagram" and abs(self.star_inner_ratio - PENTAGRAM_RATIO) > 1e-3:
            raise ConfigError(f"camera config: star_inner_ratio={self.star_inner_ratio!r} needs "
                              f"star: general (star: pentagram has ratio {PENTAGRAM_RATIO:.6f})")

    def params(self) -> CameraParams:
        kw = {f.name: float(getattr(self, f.name)) for f in dataclasses.fields(CameraParams)
              if hasattr(self, f.name)}
        return CameraParams(pitch_rad=math.radians(self.pitch_deg),
                            hfov_rad=math.radians(self.hfov_deg), **kw)

    def static(self) -> CameraStatic:
        return CameraStatic(rows=self.rows, cols=self.cols, supersample=self.supersample,
                            mode=self.mode, star=self.star)


def load_camera(name_or_path: str = "default") -> CameraConfig:
    """A ``CameraConfig`` by name (``configs/camera/<name>.yaml``) or YAML path."""
    return load(CameraConfig, name_or_path, "camera")
