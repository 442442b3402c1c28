"""Frozen copy of the camera renderer before the issue-3 speed-up (``render_reference``).

The benchmarks (``camera_bench.py --reference``) and ``tests/camera/test_camera.py`` compare the
current ``favbot_rl.camera.render`` against it: same scene model, same noise; the new one
differs only by float rounding. Copied from ``favbot_rl/camera.py`` at commit f1faaf2.
"""

from __future__ import annotations

import jax
import jax.numpy as jnp
import numpy as np

from favbot_rl.camera.geometry import EDGE_ON_CM, GOLDEN, HASH_M1, HASH_M2, HIDE, TRI_STD
from favbot_rl.camera.params import PENTAGRAM_RATIO, CameraParams, CameraStatic

# ---------------------------------------------------------------- GEOMETRY (per frame)

def _dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def camera_axes(pose, params: CameraParams):
    """Camera centre and world-frame forward, right, down unit vectors (3-tuples)."""
    c, s = jnp.cos(pose[2]), jnp.sin(pose[2])
    cp, sp = jnp.cos(params.pitch_rad), jnp.sin(params.pitch_rad)
    centre = (pose[0] + params.cam_offset_cm * c, pose[1] + params.cam_offset_cm * s,
              params.height_cm + 0.0 * c)
    fwd = (c * cp, s * cp, -sp)
    right = (s, -c, 0.0 * c)
    down = (-c * sp, -s * sp, -cp)
    return centre, fwd, right, down


def target_plane(target, params: CameraParams, mode: str):
    """Star centre and the card plane's axes e1 (card 'x'), e2 (card 'up'), normal."""
    c, s = jnp.cos(target[2]), jnp.sin(target[2])
    zero = 0.0 * c
    if mode == "upright":
        origin = (target[0], target[1], params.star_height_cm + zero)
        return origin, (-s, c, zero), (zero, zero, 1.0 + zero), (c, s, zero)
    if mode == "floor":
        return (target[0], target[1], zero), (s, -c, zero), (c, s, zero), (zero, zero, 1.0 + zero)
    raise ValueError(f"unknown camera mode {mode!r}; expected 'upright' or 'floor'")


def star_vertices(outer, ratio):
    """Tips (5, 2) and inner vertices (5, 2) in card coordinates; tip 0 along +e2, inner
    vertex k between tips k and k+1 (CCW)."""
    phi = np.pi / 2 + 2 * np.pi * np.arange(5) / 5
    tips = outer * jnp.stack([np.cos(phi), np.sin(phi)], -1)
    inner = (outer * ratio) * jnp.stack([np.cos(phi + np.pi / 5), np.sin(phi + np.pi / 5)], -1)
    return tips, inner


def _edge_lines(p, q):
    """Coefficients (a, b, c) with a*s + b*t + c >= 0 left of the directed edge p -> q."""
    a, b = p[..., 1] - q[..., 1], q[..., 0] - p[..., 0]
    return a, b, -(a * p[..., 0] + b * p[..., 1])


def n_star_lines(static: CameraStatic) -> int:
    """Plane lines spent on the star: 5 for the regular pentagram, 10 in general."""
    if static.star not in ("pentagram", "general"):
        raise ValueError(f"unknown star model {static.star!r}; expected 'pentagram' or 'general'")
    return 5 if static.star == "pentagram" else 10


def inner_ratio(params: CameraParams, static: CameraStatic):
    """The star's inner/outer radius ratio as rendered."""
    return PENTAGRAM_RATIO if static.star == "pentagram" else params.star_inner_ratio


def _plane_lines(params: CameraParams, static: CameraStatic):
    """Plane lines (a, b, c) with a*s + b*t + c >= 0 inside: the star's (pentagram: 5
    tip-right edges, each running on to tip k+2; general: 5 tip-left then 5 tip-right
    edges), then the 4 card edges (left, right, bottom, top); and the card's half-width,
    top and bottom (upright cards stop at the floor)."""
    tips, inner = star_vertices(params.star_outer_cm, inner_ratio(params, static))
    lines = [_edge_lines(tips, inner)]  # tip k -> inner vertex k
    if n_star_lines(static) == 10:
        lines.insert(0, _edge_lines(jnp.roll(inner, 1, axis=0), tips))  # inner k-1 -> tip k
    cw, ch = params.card_half_width_cm, params.card_half_height_cm
    bottom = jnp.maximum(-ch, -params.star_height_cm) if static.mode == "upright" else -ch
    one, zero = jnp.ones_like(cw), jnp.zeros_like(cw)
    lines.append((jnp.stack([one, -one, zero, zero]), jnp.stack([zero, zero, one, -one]),
                  jnp.stack([cw, cw, -bottom, ch])))
    return tuple(jnp.concatenate(parts) for parts in zip(*lines)), (cw, ch, bottom)


def _image_lines(pose, target, params: CameraParams, static: CameraStatic):
    """Each plane line as ramp = 0.5 + signed pixel distance = alpha*u + beta*v + gamma.

    Returns alpha, beta, gamma (n_star_lines + 4,) for u, v in output pixels (distances in
    sub-pixels when supersampling; a hidden card or star has its ramps pushed out of
    reach), sigma (+-1, general star only: star ramps are 0.5 + sigma * distance), and
    ``thin``, the card's smaller extent in (sub-)pixels when under 1 (else 1).
    """
    centre, fwd, right, down = camera_axes(pose, params)
    origin, e1, e2, normal = target_plane(target, params, static.mode)
    delta = tuple(c - o for c, o in zip(centre, origin))
    h = -_dot(delta, normal)
    d1, d2 = _dot(delta, e1), _dot(delta, e2)
    # Ray d = fwd + U right + V down. Homogeneous plane point (times h, so that the third
    # component is > 0 exactly for points in front of the camera), as coefficients of
    # (1, U, V): S = h (d1 (d.n) + h (d.e1)), T = h (d2 (d.n) + h (d.e2)), W = h (d.n).
    basis = (fwd, right, down)
    n_c = jnp.stack([_dot(b, normal) for b in basis])
    s_c = h * (d1 * n_c + h * jnp.stack([_dot(b, e1) for b in basis]))
    t_c = h * (d2 * n_c + h * jnp.stack([_dot(b, e2) for b in basis]))
    w_c = h * n_c
    (a, b, c), (cw, ch, bottom) = _plane_lines(params, static)
    coef = a[:, None] * s_c + b[:, None] * t_c + c[:, None] * w_c  # (lines, 3): 1, U, V
    fx = params.focal_px(static.cols)
    alpha, beta = coef[:, 1] / fx, coef[:, 2] / fx
    gamma = coef[:, 0] - alpha * (0.5 * static.cols) - beta * (0.5 * static.rows)
    n_star = n_star_lines(static)
    sigma = jnp.where(inner_ratio(params, static) <= PENTAGRAM_RATIO, 1.0, -1.0)
    sign = jnp.concatenate([jnp.full(n_star, sigma), jnp.ones(4)])
    scale = sign * static.supersample * jax.lax.rsqrt(alpha * alpha + beta * beta + 1e-30)
    # Rays meeting the plane behind the camera see every test flipped, and no point is
    # outside all 4 card edges (or 4 of the 5 bent lines): such pixels stay empty while
    # some card corner is in front of the camera (checked here) and the card's mirror
    # image is wider than a pixel.
    depth0, depth1, depth2 = _dot(delta, fwd), _dot(e1, fwd), _dot(e2, fwd)
    corner_depth = [-depth0 + sx * cw * depth1 + ty * depth2 for sx in (-1, 1) for ty in (ch, bottom)]
    card_vis = (jnp.abs(h) > EDGE_ON_CM) & (jnp.max(jnp.stack(corner_depth)) > 0.0)
    star_vis = card_vis & (h < -EDGE_ON_CM)  # printed face towards the camera
    alpha, beta, gamma = alpha * scale, beta * scale, gamma * scale + 0.5
    # A card thinner than a pixel (far, and flat or edge-on) covers at most its width:
    # the card's width and height in (sub-)pixels through the star centre's image.
    u0 = 0.5 * static.cols + fx * _dot(delta, right) / jnp.where(depth0 < 0, depth0, -1.0)
    v0 = 0.5 * static.rows + fx * _dot(delta, down) / jnp.where(depth0 < 0, depth0, -1.0)
    dist0 = alpha[n_star:] * u0 + beta[n_star:] * v0 + gamma[n_star:] - 0.5
    thin = jnp.minimum(dist0[0] + dist0[1], dist0[2] + dist0[3])
    thin = jnp.where(depth0 < 0, jnp.maximum(thin, 0.0), 1.0)  # star centre in front
    # Hidden card or star: push their lines' ramps to "all outside" (per frame, not pixel).
    hide = jnp.concatenate([jnp.where(star_vis, 0.0, -HIDE * sigma) * jnp.ones(n_star),
                            jnp.where(card_vis, 0.0, -HIDE) * jnp.ones(4)])
    return alpha, beta, gamma + hide, sigma, thin


def _mix32(x):
    """lowbias32 integer hash of uint32 values (numpy twin: camera_ref.mix32_np)."""
    x = x ^ (x >> 16)
    x = x * jnp.uint32(HASH_M1)
    x = x ^ (x >> 15)
    x = x * jnp.uint32(HASH_M2)
    return x ^ (x >> 16)


def seed_word(seed):
    """Fold a uint32 seed, or a small int array of them, into one mixed 32-bit word."""
    s = jnp.asarray(seed).astype(jnp.uint32).reshape(-1)
    word = _mix32(s[0] + jnp.uint32(GOLDEN))
    for i in range(1, s.shape[0]):
        word = _mix32(word ^ s[i])
    return word


def _levels(params: CameraParams, offset=0.0):
    """Floor, background, card, star levels in output units (+ 0.5 rounding + offset)."""
    levels = (params.floor_level, params.background_level, params.card_level, params.star_level)
    return [255.0 * (params.brightness + 0.5 + params.contrast * (lv - 0.5)) + 0.5 + offset
            for lv in levels]


# ---------------------------------------------------------------- RENDER

# Per-pixel min/max as compare + select: XLA's minimum/maximum propagate NaN, which costs
# several instructions per vector on x86 (measured 1.5x slower for the whole frame).
def _min(a, b):
    return jnp.where(a < b, a, b)


def _max(a, b):
    return jnp.where(a > b, a, b)


def _clip01(x):
    return _min(_max(x, 0.0), 1.0)


def _star_coverage(ramp, sigma):
    """Star coverage (unclipped) from the 5 (pentagram) or 10 (general) star ramps.

    Bent line k = tip-right edge k + tip-left edge k+2 (collinear for the pentagram). The
    star is where >= 4 of the 5 hold: clip(sum of coverages - 3), i.e. an edge's own
    coverage along it, AND (a + b - 1) at tips, OR (a + b) at notches. In general a bent
    line's inside is the union (sigma = +1, ratio < pentagram's) or intersection
    (sigma = -1) of two half-planes: max of sigma-scaled ramps, clipped = coverage or 1 - it.
    """
    if len(ramp) == 5:
        total = sum(_clip01(r) for r in ramp)
        return total - 3.0
    total = sum(_clip01(_max(ramp[5 + k], ramp[(k + 2) % 5])) for k in range(5))
    return sigma * total + jnp.where(sigma > 0, -3.0, 2.0)


def render_reference(pose, target, params: CameraParams, seed, static: CameraStatic = CameraStatic()):
    """One camera frame, ``jnp.uint8 (rows, cols)``; pure, jittable, vmappable.

    pose (3,) = (x, y, theta) of the robot; target (3,) = (x, y, facing) of the star;
    seed: uint32 scalar or small int array, the only source of sensor noise.
    """
    pose, target = jnp.asarray(pose, jnp.float32), jnp.asarray(target, jnp.float32)
    k, rows, cols = static.supersample, static.rows, static.cols
    alpha, beta, gamma, sigma, thin = _image_lines(pose, target, params, static)
    n_star = n_star_lines(static)
    noise_scale = 255.0 * params.noise_std / TRI_STD
    floor_l, back_l, card_l, star_l = _levels(params, -65535.0 * noise_scale)
    horizon = 0.5 * rows - params.focal_px(cols) * jnp.tan(params.pitch_rad)

    def shade(u, v):  # grey level at sample points (u, v), flat (rows * cols,) constants
        ramp = [alpha[i] * u + (beta[i] * v + gamma[i]) for i in range(alpha.shape[0])]
        star = _clip01(_star_coverage(ramp[:n_star], sigma))
        card = _min(_min(ramp[n_star], ramp[n_star + 1]), _min(ramp[n_star + 2], ramp[n_star + 3]))
        card = _clip01(_min(card, thin))
        img = back_l + (floor_l - back_l) * _clip01(0.5 + (v - horizon) * k)
        img = img + (card_l - img) * card
        return img + (star_l - img) * star

    # Flat pixel order: one long vectorised loop per frame, per-frame scalars hoisted;
    # supersampling adds k * k sample offsets inside the same loop (nothing stored).
    u = np.tile(np.arange(cols, dtype=np.float32), rows)
    v = np.repeat(np.arange(rows, dtype=np.float32), cols)
    offsets = (np.arange(k, dtype=np.float32) + 0.5) / k
    samples = [shade(u + du, v + dv) for dv in offsets for du in offsets]
    img = samples[0] if k == 1 else sum(samples[1:], samples[0]) * (1.0 / (k * k))

    pix = np.arange(rows * cols, dtype=np.uint32) * np.uint32(GOLDEN)
    bits = _mix32(jnp.asarray(pix) + seed_word(seed))
    tri = ((bits & jnp.uint32(0xFFFF)) + (bits >> 16)).astype(jnp.int32)  # 0..131070
    img = img + tri.astype(jnp.float32) * noise_scale
    return _min(_max(img, 0.0), 255.99).astype(jnp.uint8).reshape(rows, cols)
