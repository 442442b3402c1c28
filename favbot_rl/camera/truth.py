"""Ground truth of a camera view: the star's bearing from the robot, its projected centre,
and the CNN label a perfect classifier would give (``true_class``)."""

from __future__ import annotations

import jax.numpy as jnp

from favbot_rl.camera.geometry import EDGE_ON_CM, _dot, camera_axes, target_plane
from favbot_rl.camera.params import CameraParams, CameraStatic


def bearing(pose, target):
    """Signed angle (rad, CCW positive) of the target seen from the robot centre."""
    pose, target = jnp.asarray(pose), jnp.asarray(target)
    ang = jnp.arctan2(target[1] - pose[1], target[0] - pose[0]) - pose[2]
    return jnp.arctan2(jnp.sin(ang), jnp.cos(ang))


def project_centre(pose, target, params: CameraParams, static: CameraStatic = CameraStatic()):
    """Pixel (u, v) of the true star centre, its depth along the optical axis (cm), and
    whether the printed face is towards the camera."""
    pose, target = jnp.asarray(pose, jnp.float32), jnp.asarray(target, jnp.float32)
    centre, fwd, right, down = camera_axes(pose, params)
    origin, _, _, normal = target_plane(target, params, static.mode)
    rel = tuple(o - c for o, c in zip(origin, centre))
    depth = _dot(rel, fwd)
    safe = jnp.where(depth > 1e-6, depth, 1.0)
    fx = params.focal_px(static.cols)
    u = 0.5 * static.cols + fx * _dot(rel, right) / safe
    v = 0.5 * static.rows + fx * _dot(rel, down) / safe
    facing = _dot(rel, normal) < -EDGE_ON_CM
    return u, v, depth, facing


def true_class(pose, target, params: CameraParams, static: CameraStatic = CameraStatic()):
    """CNN label from the true star centre: 0/1/2 = left/middle/right third of the
    columns, 3 = not in frame (behind the camera, outside the field of view, or the
    card seen edge-on or from behind)."""
    u, v, depth, facing = project_centre(pose, target, params, static)
    visible = ((depth > 1e-6) & facing & (u >= 0) & (u < static.cols)
               & (v >= 0) & (v < static.rows))
    third = jnp.clip(jnp.floor(u * 3.0 / static.cols), 0, 2)
    return jnp.where(visible, third, 3).astype(jnp.int32)
