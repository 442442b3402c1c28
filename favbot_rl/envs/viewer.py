"""Host-side top-down view of the arena for humans (videos, debugging); numpy + OpenCV.

Never needed inside ``jit``: give it numpy arrays (``np.asarray`` on device values).
"""

from __future__ import annotations

import math

import cv2
import numpy as np

BACKGROUND = (245, 245, 240)  # RGB
GRID = (225, 225, 220)
TRAIL = (70, 130, 220)
ROBOT = (40, 40, 40)
HEADING = (220, 60, 40)
FOV = (200, 170, 60)
STAR = (20, 20, 20)
CARD = (150, 150, 150)
BODY_RADIUS_CM = 1.5


def _star_points(centre_px, radius_px, rotation, ratio=0.38):
    k = np.arange(10)
    rad = np.where(k % 2 == 0, radius_px, radius_px * ratio)
    ang = rotation + k * np.pi / 5
    return np.stack([centre_px[0] + rad * np.cos(ang), centre_px[1] - rad * np.sin(ang)], -1)


def render_topdown(trail_xy, pose, target, camera_frame, arena_half_cm: float = 50.0,
                   size_px: int = 480, inset_scale: int = 4, hfov_rad: float = math.radians(60),
                   target_mode: str = "upright", star_outer_cm: float = 2.5,
                   card_half_width_cm: float = 3.0) -> np.ndarray:
    """RGB ``np.uint8 (size_px, size_px, 3)``: arena seen from above, x right, y up.

    Draws the trail (``trail_xy`` (N, 2) cm), the robot (3-cm circle and heading line),
    the camera's horizontal field of view, the target star (and, upright, the card's edge
    and the direction its face points), and ``camera_frame`` (rows, cols) uint8 upscaled
    ``inset_scale`` times in the top-right corner.
    """
    scale = size_px / (2.0 * arena_half_cm)

    def to_px(xy):
        xy = np.asarray(xy, dtype=np.float64).reshape(-1, 2)
        return np.stack([(xy[:, 0] + arena_half_cm) * scale,
                         (arena_half_cm - xy[:, 1]) * scale], -1)

    def ipt(p):
        return (int(round(p[0])), int(round(p[1])))

    img = np.empty((size_px, size_px, 3), np.uint8)
    img[:] = BACKGROUND
    step = 10.0 if arena_half_cm > 20 else 5.0
    for g in np.arange(-math.floor(arena_half_cm / step) * step, arena_half_cm + 1e-9, step):
        a, b = to_px([[g, -arena_half_cm], [g, arena_half_cm]]), to_px([[-arena_half_cm, g], [arena_half_cm, g]])
        cv2.line(img, ipt(a[0]), ipt(a[1]), GRID, 1)
        cv2.line(img, ipt(b[0]), ipt(b[1]), GRID, 1)

    trail = np.asarray(trail_xy, dtype=np.float64).reshape(-1, 2)
    if len(trail) >= 2:
        pts = np.round(to_px(trail)).astype(np.int32)
        cv2.polylines(img, [pts], False, TRAIL, 2, lineType=cv2.LINE_AA)

    tx, ty, facing = (float(v) for v in np.asarray(target).reshape(3))
    centre = to_px([tx, ty])[0]
    if target_mode == "upright":  # card edge across the facing direction, and its normal
        e1 = np.array([-math.sin(facing), math.cos(facing)]) * card_half_width_cm
        ends = to_px([[tx - e1[0], ty - e1[1]], [tx + e1[0], ty + e1[1]]])
        cv2.line(img, ipt(ends[0]), ipt(ends[1]), CARD, 3, lineType=cv2.LINE_AA)
        tip = to_px([tx + 2 * star_outer_cm * math.cos(facing), ty + 2 * star_outer_cm * math.sin(facing)])[0]
        cv2.arrowedLine(img, ipt(centre), ipt(tip), CARD, 1, line_type=cv2.LINE_AA, tipLength=0.3)
        rotation = math.pi / 2
    else:
        rotation = facing
    star_px = max(star_outer_cm * scale, 6.0)
    pts = np.round(_star_points(centre, star_px, rotation) * 16).astype(np.int32)
    cv2.fillPoly(img, [pts], STAR, lineType=cv2.LINE_AA, shift=4)

    x, y, theta = (float(v) for v in np.asarray(pose).reshape(3))
    robot = to_px([x, y])[0]
    cam = np.array([x + BODY_RADIUS_CM * math.cos(theta), y + BODY_RADIUS_CM * math.sin(theta)])
    ray = 0.35 * arena_half_cm
    for side in (-1, 1):
        ang = theta + side * hfov_rad / 2
        end = to_px(cam + ray * np.array([math.cos(ang), math.sin(ang)]))[0]
        cv2.line(img, ipt(to_px(cam)[0]), ipt(end), FOV, 1, lineType=cv2.LINE_AA)
    radius = max(int(round(BODY_RADIUS_CM * scale)), 3)
    cv2.circle(img, ipt(robot), radius, ROBOT, 2, lineType=cv2.LINE_AA)
    head = to_px([x + 2 * BODY_RADIUS_CM * math.cos(theta), y + 2 * BODY_RADIUS_CM * math.sin(theta)])[0]
    cv2.line(img, ipt(robot), ipt(head), HEADING, 2, lineType=cv2.LINE_AA)

    frame = np.asarray(camera_frame, dtype=np.uint8)
    inset = np.repeat(np.repeat(frame, inset_scale, axis=0), inset_scale, axis=1)
    h, w = inset.shape
    h, w = min(h, size_px - 4), min(w, size_px - 4)
    img[2:2 + h, size_px - 2 - w:size_px - 2] = inset[:h, :w, None]
    cv2.rectangle(img, (size_px - 3 - w, 1), (size_px - 2, 2 + h), ROBOT, 1)
    return img
