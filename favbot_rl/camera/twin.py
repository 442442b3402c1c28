"""Numpy/OpenCV twin of ``favbot_rl.camera.render``: the same scene drawn another way.

The card and star are clipped in 3-D against the camera's near plane (so cards partly
behind the camera are handled), projected, clipped to a guard rectangle, filled with
``cv2.fillPoly`` on a canvas ``oversample`` times finer than the output (sub-pixel
vertex precision via ``shift``), and box-averaged with ``cv2.INTER_AREA``. Brightness,
contrast and the integer-hash noise are identical to the JAX renderer's, so the two
differ only by the coverage approximation at corners and tips. Slow; for tests and as a
readable statement of the camera model.
"""

from __future__ import annotations

import dataclasses
import math

import cv2
import numpy as np

from favbot_rl.camera.geometry import EDGE_ON_CM, GOLDEN, HASH_M1, HASH_M2, TRI_STD
from favbot_rl.camera.params import PENTAGRAM_RATIO, CameraParams, CameraStatic

NEAR_CM = 1e-3  # near clipping plane (cm along the optical axis)
SUBPIX_BITS = 4  # fillPoly fixed-point bits


def mix32_np(x: np.ndarray) -> np.ndarray:
    """lowbias32 hash on uint32 arrays (wrapping arithmetic)."""
    x = np.asarray(x, dtype=np.uint32)
    x = x ^ (x >> np.uint32(16))
    x = x * np.uint32(HASH_M1)
    x = x ^ (x >> np.uint32(15))
    x = x * np.uint32(HASH_M2)
    return x ^ (x >> np.uint32(16))


def seed_word_np(seed) -> np.ndarray:
    s = np.asarray(seed).astype(np.int64).astype(np.uint32).reshape(-1)
    word = mix32_np(s[:1] + np.uint32(GOLDEN))
    for v in s[1:]:
        word = mix32_np(word ^ v)
    return word


def _as_dict(params) -> dict:
    if isinstance(params, CameraParams):
        params = {f.name: getattr(params, f.name) for f in dataclasses.fields(params)}
    base = {f.name: f.default for f in dataclasses.fields(CameraParams)}
    unknown = set(params) - set(base)
    if unknown:
        raise KeyError(f"unknown camera params {sorted(unknown)}; valid: {sorted(base)}")
    base.update(params)
    return {k: float(np.asarray(v)) for k, v in base.items()}


def _clip(poly: np.ndarray, g: np.ndarray) -> np.ndarray:
    """Sutherland-Hodgman: keep the part of ``poly`` (n, d) where ``g`` (n,) >= 0."""
    out = []
    n = len(poly)
    for i in range(n):
        j = (i + 1) % n
        if g[i] >= 0:
            out.append(poly[i])
        if (g[i] >= 0) != (g[j] >= 0):
            out.append(poly[i] + (g[i] / (g[i] - g[j])) * (poly[j] - poly[i]))
    return np.array(out).reshape(-1, poly.shape[1])


def _fill(canvas, world_pts, cam, fx, cx, cy, scale, value) -> None:
    centre, fwd, right, down = cam
    rel = world_pts - centre
    pts = np.stack([rel @ right, rel @ down, rel @ fwd], -1)
    pts = _clip(pts, pts[:, 2] - NEAR_CM)
    if len(pts) < 3:
        return
    uv = np.stack([cx + fx * pts[:, 0] / pts[:, 2], cy + fx * pts[:, 1] / pts[:, 2]], -1)
    uv = uv * scale - 0.5  # cv2 puts pixel centres on integer coordinates
    height, width = canvas.shape
    for axis, lo, hi in ((0, -2.0, width + 2.0), (1, -2.0, height + 2.0)):
        uv = _clip(uv, uv[:, axis] - lo) if len(uv) else uv
        uv = _clip(uv, hi - uv[:, axis]) if len(uv) else uv
    if len(uv) < 3:
        return
    fixed = np.round(uv * (1 << SUBPIX_BITS)).astype(np.int32)
    cv2.fillPoly(canvas, [fixed], (float(value),), lineType=cv2.LINE_8, shift=SUBPIX_BITS)


def _camera(pose, p):
    x, y, th = (float(v) for v in pose)
    c, s = math.cos(th), math.sin(th)
    cp, sp = math.cos(p["pitch_rad"]), math.sin(p["pitch_rad"])
    centre = np.array([x + p["cam_offset_cm"] * c, y + p["cam_offset_cm"] * s, p["height_cm"]])
    return centre, np.array([c * cp, s * cp, -sp]), np.array([s, -c, 0.0]), np.array([-c * sp, -s * sp, -cp])


def _plane(target, p, mode):
    tx, ty, phi = (float(v) for v in target)
    c, s = math.cos(phi), math.sin(phi)
    if mode == "upright":
        return np.array([tx, ty, p["star_height_cm"]]), np.array([-s, c, 0.0]), np.array([0, 0, 1.0]), np.array([c, s, 0.0])
    return np.array([tx, ty, 0.0]), np.array([s, -c, 0.0]), np.array([c, s, 0.0]), np.array([0, 0, 1.0])


def render_np(pose, target, params, seed, static: CameraStatic = CameraStatic(),
              oversample: int = 16) -> np.ndarray:
    """Reference frame, ``np.uint8 (rows, cols)``, of the same scene as ``camera.render``.

    ``params``: a ``CameraParams`` or a dict of some of its fields (others default).
    ``static.supersample`` is ignored (this renderer is already high resolution);
    ``static.star == "pentagram"`` draws the regular star whatever ``star_inner_ratio``.
    """
    p = _as_dict(params)
    rows, cols = static.rows, static.cols
    fx = 0.5 * cols / math.tan(0.5 * p["hfov_rad"])
    cx, cy = 0.5 * cols, 0.5 * rows

    def tone(level):
        return 255.0 * (p["brightness"] + 0.5 + p["contrast"] * (level - 0.5))

    canvas = np.empty((rows * oversample, cols * oversample), np.float32)
    horizon = cy - fx * math.tan(p["pitch_rad"])
    below = (np.arange(rows * oversample) + 0.5) / oversample > horizon
    canvas[:] = np.where(below, tone(p["floor_level"]), tone(p["background_level"]))[:, None]

    cam = _camera(pose, p)
    origin, e1, e2, normal = _plane(target, p, static.mode)
    h = float((origin - cam[0]) @ normal)
    if abs(h) > EDGE_ON_CM:
        cw, ch = p["card_half_width_cm"], p["card_half_height_cm"]
        bottom = max(-ch, -p["star_height_cm"]) if static.mode == "upright" else -ch
        card = np.array([[-cw, bottom], [cw, bottom], [cw, ch], [-cw, ch]])
        _fill(canvas, origin + card[:, :1] * e1 + card[:, 1:] * e2, cam, fx, cx, cy,
              oversample, tone(p["card_level"]))
    if h < -EDGE_ON_CM:
        ang = np.pi / 2 + np.arange(10) * np.pi / 5
        ratio = PENTAGRAM_RATIO if static.star == "pentagram" else p["star_inner_ratio"]
        rad = np.where(np.arange(10) % 2 == 0, 1.0, ratio) * p["star_outer_cm"]
        star = np.stack([rad * np.cos(ang), rad * np.sin(ang)], -1)
        _fill(canvas, origin + star[:, :1] * e1 + star[:, 1:] * e2, cam, fx, cx, cy,
              oversample, tone(p["star_level"]))

    img = cv2.resize(canvas, (cols, rows), interpolation=cv2.INTER_AREA).astype(np.float64)
    pix = np.arange(rows * cols, dtype=np.uint32).reshape(rows, cols) * np.uint32(GOLDEN)
    bits = mix32_np(pix + seed_word_np(seed))
    tri = (bits & np.uint32(0xFFFF)).astype(np.int64) + (bits >> np.uint32(16)) - 65535
    img = img + tri * (255.0 * p["noise_std"] / TRI_STD) + 0.5
    return np.clip(img, 0.0, 255.99).astype(np.uint8)
