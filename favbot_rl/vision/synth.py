"""Seeded synthetic training set for the star classifier (paper Sec. IV).

Each image is a 30x40 uint8 grayscale frame. A scene is drawn with opencv at
``SUPERSAMPLE`` times the resolution (120x160) and down-sampled with ``INTER_AREA``,
as the robot's JPEG frames are down-sampled: a wall and a floor separated by a horizon
line, a light card standing in the scene, and a dark five-point star printed on it. The
star is randomly placed, scaled, rotated and skewed (an affine map followed by a small
projective term, the "3D scenes as perceived by the camera" of the paper); lighting varies
through wall/floor/card/ink levels, gradients, vignetting, contrast, gamma, blur and noise.

Labels (paper): 0/1/2 when the star's *centre* lies in the left/middle/right third of the
frame columns, 3 when there is no star or its centre is outside the frame (stars cut off
at the borders included, on both sides of the boundary).

Coordinates are low-resolution pixel-edge coordinates: ``x`` in [0, 40) spans the frame's
width, ``y`` in [0, 30) its height; pixel ``j`` covers [j, j+1).

Determinism: image ``i`` of chunk ``c`` uses ``Generator(PCG64(SeedSequence(seed,
spawn_key=(c,))))`` and chunks have a fixed size (``CHUNK``), so the arrays depend on
``(n, seed, spec)`` only, never on the number of worker processes.
"""

from __future__ import annotations

import dataclasses
import math
import multiprocessing as mp
import os
from concurrent.futures import ProcessPoolExecutor

import cv2
import numpy as np

HEIGHT, WIDTH = 30, 40
SUPERSAMPLE = 4
NUM_CLASSES = 4
NO_STAR = 3
CHUNK = 2000          # images per seeded chunk (fixed: part of the determinism contract)
_SHIFT = 4            # fillPoly sub-pixel bits
_HI_H, _HI_W = HEIGHT * SUPERSAMPLE, WIDTH * SUPERSAMPLE


def label_of(cx, cy, present):
    """Class of star centres (low-res edge coords): 0/1/2 by column third, 3 if absent/out."""
    cx = np.asarray(cx, np.float64)
    cy = np.asarray(cy, np.float64)
    present = np.asarray(present, bool)
    inside = present & (cx >= 0) & (cx < WIDTH) & (cy >= 0) & (cy < HEIGHT)
    third = np.clip(np.floor(cx * 3.0 / WIDTH), 0, 2).astype(np.int64)
    return np.where(inside, third, NO_STAR).astype(np.int64)


def star_polygon(inner_ratio: float = 0.382) -> np.ndarray:
    """Unit five-point star (outer radius 1), point up, as (10, 2) vertices (x right, y down)."""
    k = np.arange(10)
    r = np.where(k % 2 == 0, 1.0, inner_ratio)
    a = -np.pi / 2 + k * np.pi / 5
    return np.stack([r * np.cos(a), r * np.sin(a)], axis=1)


@dataclasses.dataclass(frozen=True)
class SynthSpec:
    """Knobs of the scene distribution (defaults: the shipped training set)."""

    radius_px: tuple[float, float] = (1.2, 24.0)   # star tip radius, log-uniform (low-res px)
    p_card: float = 0.95        # a card is drawn around the star
    p_room: float = 0.75        # camera-like levels and horizon (else free)
    p_mid_row: float = 0.75     # star centre row ~ N(15, mid_row_sigma) (else uniform)
    mid_row_sigma: float = 3.0
    p_absent: float = 0.30      # class 3: empty scene
    p_blank: float = 0.25       # class 3: a card without star (its back, or edge-on)
    p_tilted: float = 0.10      # stars rotated at random (else nearly upright)
    p_light_ink: float = 0.05   # light star on a dark card
    p_flat: float = 0.05        # print seen at a grazing angle (vertically squashed)
    noise_max: float = 6.0      # sensor noise sigma, grey levels, uniform in [0, max]
    blur_max: float = 0.5       # lens blur sigma, low-res px, uniform in [0, max] (50 %)


def sample_scenes(rng: np.random.Generator, n: int, spec: SynthSpec = SynthSpec()
                  ) -> dict[str, np.ndarray]:
    """Draw ``n`` scene parameter sets (vectorised). Classes are balanced by construction.

    Class 3 mixes empty scenes, blank cards (a card seen from the back, or edge-on as a
    thin bar, as the robot sees it), and stars whose centre is outside the frame (cut off
    at a border, or only their card corner visible).
    """
    u = lambda lo, hi, size=n: rng.uniform(lo, hi, size)  # noqa: E731
    cls = rng.integers(0, NUM_CLASSES, n)
    lo, hi = spec.radius_px
    radius = np.exp(u(np.log(lo), np.log(hi)))
    vis = cls < NO_STAR
    cx = (cls + u(0, 1)) * WIDTH / 3.0
    # rows: the upright card is seen near the horizon, mid-frame (robot camera at star height)
    cy = np.where(u(0, 1) < spec.p_mid_row, rng.normal(HEIGHT / 2, spec.mid_row_sigma, n),
                  u(0, HEIGHT))
    cy = np.clip(cy, 0.5, HEIGHT - 0.5)
    kind = u(0, 1)                                     # class-3 sub-type
    absent = ~vis & (kind < spec.p_absent)
    blank = ~vis & (kind >= spec.p_absent) & (kind < spec.p_absent + spec.p_blank)
    out = ~vis & ~absent & ~blank
    radius = np.where(blank, np.maximum(radius, 1.5), radius)   # a far blank card is a dot
    # out-of-frame centres: mostly beyond the left/right border, some above/below
    side = rng.integers(0, 4, n)
    side = np.where(u(0, 1) < 0.9, side % 2, side)    # 0 left, 1 right, 2 top, 3 bottom
    margin = radius * u(0.1, 1.4) + rng.exponential(1.0, n) + 1e-3
    ox = np.where(side == 0, -margin, np.where(side == 1, WIDTH + margin, cx))
    oy = np.where(side == 2, -margin, np.where(side == 3, HEIGHT + margin, cy))
    cx, cy = np.where(out, ox, cx), np.where(out, oy, cy)
    present = vis | out
    # geometry: in-plane rotation, foreshortening (card yaw), shear, perspective
    rot = np.where(u(0, 1) < spec.p_tilted, u(-np.pi, np.pi), rng.normal(0, 0.08, n))
    squash = np.cos(u(0, np.radians(65)))
    squash = np.where(blank & (u(0, 1) < 0.4), u(0.02, 0.25), squash)   # edge-on cards
    stretch_y = np.where(u(0, 1) < spec.p_flat, u(0.15, 0.8), np.exp(rng.normal(0, 0.08, n)))
    shear = rng.normal(0, 0.08, n)
    persp = rng.normal(0, 0.06, (n, 2))
    inner = u(0.33, 0.48)
    card = present & (u(0, 1) < spec.p_card) | blank
    card_hw = u(1.0, 1.7)
    card_hh = card_hw * u(0.85, 1.3)
    card_off = rng.normal(0, 0.06, (n, 2))
    # levels (0..1). "Room" scenes (p_room) look like the robot's camera: a grey background
    # over a darker floor, the horizon through the card, a white card and a dark print;
    # the rest are free: any levels, horizon anywhere.
    room = u(0, 1) < spec.p_room
    wall = np.where(room, u(0.35, 0.75), u(0.05, 0.85))
    floor = np.where(room, np.maximum(wall - u(0.1, 0.35), 0.05), u(0.05, 0.85))
    horizon = np.where(room, cy + rng.normal(0, 1.0, n) * np.maximum(radius, 1.0),
                       u(-0.2, 1.2) * HEIGHT)
    light = ~room & (u(0, 1) < spec.p_light_ink)
    card_lv = np.minimum(np.maximum(wall, floor) + u(0.15, 0.5), 1.0)  # stands out
    card_lv = np.where(light, u(0.0, 0.3), card_lv)
    ink = np.where(light, card_lv + u(0.4, 0.7), card_lv * u(0.0, 0.35))
    bare_ink = np.where(np.maximum(wall, floor) < 0.55, u(0.75, 1.0), u(0.0, 0.12))
    ink = np.where(card, ink, bare_ink)                 # no card: star straight on the scene
    return dict(cls=cls, present=present, cx=cx, cy=cy, radius=radius, rot=rot,
                squash=squash, stretch_y=stretch_y, shear=shear, persp=persp, inner=inner,
                card=card, card_hw=card_hw, card_hh=card_hh, card_off=card_off, wall=wall,
                floor=floor, horizon=horizon, card_lv=card_lv, ink=ink,
                grad=rng.normal(0, 0.08, (n, 2)), vignette=u(0, 0.25),
                contrast=u(0.7, 1.2), brightness=rng.normal(0, 0.06, n),
                gamma=np.exp(rng.normal(0, 0.15, n)),
                blur=np.where(u(0, 1) < 0.5, u(0.0, spec.blur_max), 0.0),
                noise=u(0.0, spec.noise_max))


def _warp(pts: np.ndarray, p: dict, i: int) -> np.ndarray:
    """Unit-frame points -> high-res pixel-centre coordinates through image i's map."""
    c, s = math.cos(p["rot"][i]), math.sin(p["rot"][i])
    rot = np.array([[c, -s], [s, c]])
    aff = np.array([[p["squash"][i], p["shear"][i]], [0.0, p["stretch_y"][i]]])
    q = pts @ (aff @ rot).T
    q = q / (1.0 + q @ p["persp"][i])[:, None]           # projective term, centre fixed
    q = q * p["radius"][i]
    q[:, 0] += p["cx"][i]
    q[:, 1] += p["cy"][i]
    return q * SUPERSAMPLE - 0.5


def _fill(img: np.ndarray, pts: np.ndarray, level: float) -> None:
    pts = np.clip(pts, -4 * _HI_W, 4 * _HI_W)            # keep fixed-point in range
    poly = np.round(pts * (1 << _SHIFT)).astype(np.int32)[None]
    cv2.fillPoly(img, poly, float(level), lineType=cv2.LINE_AA, shift=_SHIFT)


_ROWS = (np.arange(HEIGHT, dtype=np.float32)[:, None] + 0.5 - HEIGHT / 2) / HEIGHT
_COLS = (np.arange(WIDTH, dtype=np.float32)[None, :] + 0.5 - WIDTH / 2) / WIDTH
_R2 = 4.0 * (_ROWS ** 2 + _COLS ** 2)       # 1 at the middle of each border


def draw_scene(p: dict, i: int) -> np.ndarray:
    """Scene ``i`` of ``p`` at high resolution, float32 levels in [0, 1] (before optics)."""
    img = np.empty((_HI_H, _HI_W), np.float32)
    hz = int(np.clip(round(p["horizon"][i] * SUPERSAMPLE), 0, _HI_H))
    img[:hz] = p["wall"][i]
    img[hz:] = p["floor"][i]
    if p["card"][i]:
        hw, hh = p["card_hw"][i], p["card_hh"][i]
        ox, oy = p["card_off"][i]
        box = np.array([[-hw, -hh], [hw, -hh], [hw, hh], [-hw, hh]]) + [ox, oy]
        _fill(img, _warp(box, p, i), p["card_lv"][i])
    if p["present"][i]:
        _fill(img, _warp(star_polygon(p["inner"][i]), p, i), p["ink"][i])
    return img


def _optics(hi: np.ndarray, p: dict, i: int) -> np.ndarray:
    """Down-sample one high-res scene, then illumination and lens blur -> low-res float.

    Illumination and blur are smooth, so applying them after INTER_AREA (at 1/16 of the
    pixels) matches applying them before to well under one grey level.
    """
    low = cv2.resize(hi, (WIDTH, HEIGHT), interpolation=cv2.INTER_AREA)
    gx, gy = p["grad"][i]
    low *= (1.0 + gx * _COLS + gy * _ROWS) * (1.0 - 0.5 * p["vignette"][i] * _R2)
    if p["blur"][i] > 0.05:
        low = cv2.GaussianBlur(low, (0, 0), float(p["blur"][i]), borderType=cv2.BORDER_REPLICATE)
    return low


def render_scenes(p: dict, rng: np.random.Generator) -> np.ndarray:
    """Render every scene of ``p``: uint8 (n, 30, 40). ``rng`` draws the sensor noise."""
    n = len(p["cls"])
    low = np.empty((n, HEIGHT, WIDTH), np.float32)
    for i in range(n):
        low[i] = _optics(draw_scene(p, i), p, i)
    low = np.clip(low, 0.0, 1.0) ** p["gamma"][:, None, None].astype(np.float32)
    low = (low - 0.5) * p["contrast"][:, None, None] + 0.5 + p["brightness"][:, None, None]
    low = low * 255.0 + rng.standard_normal(low.shape, np.float32) * p["noise"][:, None, None]
    return np.clip(np.rint(low), 0, 255).astype(np.uint8)


def _chunk(args: tuple[int, int, int, SynthSpec]) -> tuple[np.ndarray, np.ndarray]:
    seed, index, size, spec = args
    cv2.setNumThreads(1)
    rng = np.random.Generator(np.random.PCG64(np.random.SeedSequence(seed, spawn_key=(index,))))
    p = sample_scenes(rng, size, spec)
    images = render_scenes(p, rng)
    return images, label_of(p["cx"], p["cy"], p["present"])


def generate(n: int = 100_000, seed: int = 0, workers: int | None = None,
             spec: SynthSpec = SynthSpec()) -> tuple[np.ndarray, np.ndarray]:
    """``n`` synthetic frames and labels: (uint8 (n, 30, 40), int64 (n,)); seeded.

    ``workers`` processes (spawn start method; default: up to 2 when ``n`` >= 4 chunks)
    share the fixed-size chunks; the result does not depend on it. Spawned workers re-import
    the caller's main module: a script needs the usual ``if __name__ == "__main__":`` guard
    (or ``workers=1``).
    """
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n <= 0:
        raise ValueError(f"number of images must be a positive integer, got {n!r}")
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"seed must be a non-negative integer, got {seed!r}")
    jobs = [(int(seed), c, min(CHUNK, n - c * CHUNK), spec) for c in range(-(-n // CHUNK))]
    if workers is None:
        workers = min(2, os.cpu_count() or 1) if n >= 4 * CHUNK else 1
    if workers > 1 and len(jobs) > 1:
        ctx = mp.get_context("spawn")   # never fork a process that may have imported JAX
        with ProcessPoolExecutor(max_workers=workers, mp_context=ctx) as pool:
            parts = list(pool.map(_chunk, jobs))
    else:
        parts = [_chunk(j) for j in jobs]
    images = np.concatenate([a for a, _ in parts])
    labels = np.concatenate([b for _, b in parts])
    return images, labels
