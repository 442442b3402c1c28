"""The per-frame numbers of ``favbot_rl.camera.pixels``: camera and card geometry, the
star's and card's image lines (``_image_lines``), the rows the card can reach
(``_card_rows``), polynomial sines and cosines computed once (``_sincos``,
``_materialise``), the grey levels and the noise seed word (``_frame``). Everything here is
a few hundred scalar ops per frame, vectorised over the batch; the per-pixel pass is
``favbot_rl.camera.pixels``.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import jax
import jax.numpy as jnp
import numpy as np

from favbot_rl.camera.params import PENTAGRAM_RATIO, CameraParams, CameraStatic
from favbot_rl.physics.fastmath import sincos

#: Multipliers of the lowbias32 integer hash (Chris Wellons' hash-prospector).
HASH_M1 = 0x7FEB352D
HASH_M2 = 0x846CA68B
#: Golden-ratio odd constant that spreads pixel indices and seeds over 32 bits.
GOLDEN = 0x9E3779B9
#: std of (a + b - 65535) with a, b uniform on {0..65535}: 65536 / sqrt(6).
TRI_STD = 65536.0 / math.sqrt(6.0)
#: |h| (cm) under which the camera is taken to lie in the card plane (card edge-on).
EDGE_ON_CM = 1e-4
#: Ramp offset that hides a line's shape everywhere in the frame (pixels).
HIDE = 1e6


# ---------------------------------------------------------------- GEOMETRY (per frame)

def _is_zero(x):
    return isinstance(x, float) and x == 0.0


def _is_one(x):
    return isinstance(x, float) and x == 1.0


def _dot(a, b):
    """Dot product of 3-tuples whose entries may be Python floats: terms with a literal
    0.0 are dropped and literal 1.0 factors not multiplied (fewer per-frame ops)."""
    terms = [y if _is_one(x) else x if _is_one(y) else x * y
             for x, y in zip(a, b) if not (_is_zero(x) or _is_zero(y))]
    return sum(terms[1:], terms[0]) if terms else 0.0


def camera_axes(pose, params: CameraParams, trig=None):
    """Camera centre and world-frame forward, right, down unit vectors (3-tuples; exact
    zeros are Python floats). ``trig``: precomputed (cos, sin) of (heading, pitch)."""
    (c, cp), (s, sp) = trig if trig is not None else (
        (jnp.cos(pose[2]), jnp.cos(params.pitch_rad)), (jnp.sin(pose[2]), jnp.sin(params.pitch_rad)))
    centre = (pose[0] + params.cam_offset_cm * c, pose[1] + params.cam_offset_cm * s,
              params.height_cm + 0.0 * c)
    return centre, (c * cp, s * cp, -sp), (s, -c, 0.0), (-c * sp, -s * sp, -cp)


def target_plane(target, params: CameraParams, mode: str, trig=None):
    """Star centre and the card plane's axes e1 (card 'x'), e2 (card 'up'), normal.
    ``trig``: precomputed (cos, sin) of the facing."""
    c, s = trig if trig is not None else (jnp.cos(target[2]), jnp.sin(target[2]))
    if mode == "upright":
        origin = (target[0], target[1], params.star_height_cm + 0.0 * c)
        return origin, (-s, c, 0.0), (0.0, 0.0, 1.0), (c, s, 0.0)
    if mode == "floor":
        return (target[0], target[1], 0.0 * c), (s, -c, 0.0), (c, s, 0.0), (0.0, 0.0, 1.0)
    raise ValueError(f"unknown camera mode {mode!r}; expected 'upright' or 'floor'")


def star_vertices(outer, ratio):
    """Tips (5, 2) and inner vertices (5, 2) in card coordinates; tip 0 along +e2, inner
    vertex k between tips k and k+1 (CCW)."""
    phi = np.pi / 2 + 2 * np.pi * np.arange(5) / 5
    tips = outer * jnp.stack([np.cos(phi), np.sin(phi)], -1)
    inner = (outer * ratio) * jnp.stack([np.cos(phi + np.pi / 5), np.sin(phi + np.pi / 5)], -1)
    return tips, inner


def n_star_lines(static: CameraStatic) -> int:
    """Plane lines spent on the star: 5 for the regular pentagram, 10 in general."""
    if static.star not in ("pentagram", "general"):
        raise ValueError(f"unknown star model {static.star!r}; expected 'pentagram' or 'general'")
    return 5 if static.star == "pentagram" else 10


def inner_ratio(params: CameraParams, static: CameraStatic):
    """The star's inner/outer radius ratio as rendered."""
    return PENTAGRAM_RATIO if static.star == "pentagram" else params.star_inner_ratio


_PHI = np.pi / 2 + 2 * np.pi * np.arange(5) / 5
_TIPS = np.stack([np.cos(_PHI), np.sin(_PHI)], -1)                     # unit tip radius
_INNER = np.stack([np.cos(_PHI + np.pi / 5), np.sin(_PHI + np.pi / 5)], -1)  # unit inner radius


def _unit_edge(p, q):
    """(a, b, c) with a*s + b*t + c >= 0 left of the directed edge p -> q (numpy rows)."""
    a, b = p[..., 1] - q[..., 1], q[..., 0] - p[..., 0]
    return a, b, -(a * p[..., 0] + b * p[..., 1])


def _plane_lines(params: CameraParams, static: CameraStatic):
    """Plane lines (a, b, c) with a*s + b*t + c >= 0 inside, as lists of scalars (Python
    floats where constant): the star's (pentagram: 5 tip-right edges, each running on to
    tip k+2; general: 5 tip-left then 5 tip-right edges), scaled by 1 / star_outer_cm
    (the ramps are normalised later), then the 4 card edges (left, right, bottom, top);
    and the card's half-width, top and bottom (upright cards stop at the floor)."""
    outer = params.star_outer_cm
    if n_star_lines(static) == 5:
        a, b, c = _unit_edge(_TIPS, PENTAGRAM_RATIO * _INNER)  # tip k -> inner vertex k
        star = [(float(a[k]), float(b[k]), float(c[k]) * outer) for k in range(5)]
    else:
        r = params.star_inner_ratio
        tip_left = [(_INNER[k - 1], _TIPS[k]) for k in range(5)]   # inner k-1 -> tip k
        tip_right = [(_TIPS[k], _INNER[k]) for k in range(5)]      # tip k -> inner k
        star = []
        for k, (p, q) in enumerate(tip_left + tip_right):
            p = (r * p[0], r * p[1]) if k < 5 else (float(p[0]), float(p[1]))
            q = (r * q[0], r * q[1]) if k >= 5 else (float(q[0]), float(q[1]))
            a, b = p[1] - q[1], q[0] - p[0]
            star.append((a, b, -(a * p[0] + b * p[1]) * outer))
    cw, ch = params.card_half_width_cm, params.card_half_height_cm
    bottom = jnp.maximum(-ch, -params.star_height_cm) if static.mode == "upright" else -ch
    card = [(1.0, 0.0, cw), (-1.0, 0.0, cw), (0.0, 1.0, -bottom), (0.0, -1.0, ch)]
    return star + card, (cw, ch, bottom)


def _lin(a, x, b, y, c, z):
    """a*x + b*y + c*z skipping Python-literal zeros and unit factors."""
    return _dot((a, b, c), (x, y, z))


class _Frame(NamedTuple):
    """Per-frame numbers of the pixel pass (each a scalar per frame)."""
    alpha: tuple        # (lines,) ramp = alpha*u + beta*v + gamma, u, v in (sub-)pixels
    beta: tuple
    gamma: tuple
    sigma: jnp.ndarray  # +-1: general star ramps are 0.5 + sigma * distance
    thin: jnp.ndarray   # card's smaller extent in (sub-)pixels when under 1 (else 1)
    levels: tuple       # floor, background, card, star: output units incl. rounding, noise offset
    horizon: jnp.ndarray  # image row of the horizon
    noise_scale: jnp.ndarray
    word: jnp.ndarray   # mixed 32-bit seed word of the noise
    rows: tuple         # (lo, hi): rows outside [lo, hi) have no card or star coverage


def _image_lines(pose, target, params: CameraParams, static: CameraStatic):
    """Each plane line as ramp = 0.5 + signed pixel distance = alpha*u + beta*v + gamma.

    Returns alpha, beta, gamma (lists of n_star_lines + 4 scalars) for u, v in output
    pixels (distances in sub-pixels when supersampling; a hidden card or star has its
    ramps pushed out of reach), sigma (+-1, general star only: star ramps are 0.5 + sigma
    * distance), ``thin``, the card's smaller extent in (sub-)pixels when under 1 (else
    1), the focal length and the pitch's cos and sin (for the horizon), and the rows
    [lo, hi) the card's image may reach (``_card_rows``).

    Per-frame scalar work (vectorised over the batch by vmap); the sines and cosines and
    the plane coefficients every line needs are computed once (``_materialise``), so XLA
    does not re-derive them in every fusion that reads one.
    """
    ang = jnp.stack(jnp.broadcast_arrays(pose[2], target[2], params.pitch_rad, 0.5 * params.hfov_rad))
    cos, sin = _materialise(_sincos(ang))
    fx = (0.5 * static.cols) * cos[3] / sin[3]
    centre, fwd, right, down = camera_axes(pose, params, ((cos[0], cos[2]), (sin[0], sin[2])))
    origin, e1, e2, normal = target_plane(target, params, static.mode, (cos[1], sin[1]))
    delta = tuple(c - o for c, o in zip(centre, origin))
    h = -_dot(delta, normal)
    d1, d2 = _dot(delta, e1), _dot(delta, e2)
    # Ray d = fwd + U right + V down. Homogeneous plane point (times h, so that the third
    # component is > 0 exactly for points in front of the camera), as coefficients of
    # (1, U, V): S = h (d1 (d.n) + h (d.e1)), T = h (d2 (d.n) + h (d.e2)), W = h (d.n).
    basis = (fwd, right, down)
    n_c = [_dot(b, normal) for b in basis]
    e1_c = [_dot(b, e1) for b in basis]
    e2_c = [_dot(b, e2) for b in basis]
    s_c = [_hd(h, d1, n, e) for n, e in zip(n_c, e1_c)]
    t_c = [_hd(h, d2, n, e) for n, e in zip(n_c, e2_c)]
    w_c = [0.0 if _is_zero(n) else h * n for n in n_c]
    s_c, t_c, w_c, fx = _materialise((s_c, t_c, w_c, fx))
    lines, (cw, ch, bottom) = _plane_lines(params, static)
    n_star = n_star_lines(static)
    inv_fx = 1.0 / fx
    sigma = jnp.where(inner_ratio(params, static) <= PENTAGRAM_RATIO, 1.0, -1.0)
    half_c, half_r = 0.5 * static.cols, 0.5 * static.rows
    alpha, beta, gamma = [], [], []
    for i, (a, b, c) in enumerate(lines):
        co = [_lin(a, s_c[k], b, t_c[k], c, w_c[k]) for k in range(3)]  # coefficients of 1, U, V
        al, be = co[1] * inv_fx, co[2] * inv_fx
        ga = co[0] - al * half_c - be * half_r
        scale = static.supersample * jax.lax.rsqrt(al * al + be * be + 1e-30)
        if i < n_star:
            scale = sigma * scale
        alpha.append(al * scale)
        beta.append(be * scale)
        gamma.append(ga * scale + 0.5)
    # Rays meeting the plane behind the camera see every test flipped, and no point is
    # outside all 4 card edges (or 4 of the 5 bent lines): such pixels stay empty while
    # some card corner is in front of the camera (checked here) and the card's mirror
    # image is wider than a pixel.
    depth0, depth1, depth2 = _dot(delta, fwd), _dot(e1, fwd), _dot(e2, fwd)
    corner = -depth0 + cw * jnp.abs(depth1) + jnp.maximum(ch * depth2, bottom * depth2)
    card_vis = (jnp.abs(h) > EDGE_ON_CM) & (corner > 0.0)
    star_vis = card_vis & (h < -EDGE_ON_CM)  # printed face towards the camera
    # A card thinner than a pixel (far, and flat or edge-on) covers at most its width:
    # the card's width and height in (sub-)pixels through the star centre's image.
    front = depth0 < 0
    inv_d = fx / jnp.where(front, depth0, -1.0)
    u0 = half_c + _dot(delta, right) * inv_d
    v0 = half_r + _dot(delta, down) * inv_d
    dist0 = [alpha[i] * u0 + beta[i] * v0 + gamma[i] - 0.5 for i in range(n_star, n_star + 4)]
    thin = jnp.minimum(dist0[0] + dist0[1], dist0[2] + dist0[3])
    thin = jnp.where(front, jnp.maximum(thin, 0.0), 1.0)  # star centre in front
    rows_lo, rows_hi = _card_rows(alpha[n_star:], beta[n_star:], gamma[n_star:], static, card_vis,
                                  -depth0 - cw * jnp.abs(depth1) + jnp.minimum(ch * depth2, bottom * depth2))
    # Hidden card or star: push their lines' ramps to "all outside" (per frame, not pixel).
    hide_star = jnp.where(star_vis, 0.0, -HIDE * sigma)
    hide_card = jnp.where(card_vis, 0.0, -HIDE)
    gamma = [g + (hide_star if i < n_star else hide_card) for i, g in enumerate(gamma)]
    return alpha, beta, gamma, sigma, thin, fx, (cos[2], sin[2]), (rows_lo, rows_hi)


#: Pixels (beyond the half-pixel ramps) by which the rows given to the coverage pass
#: exceed the card's image: room for the star's tip approximation (~1 px) and rounding.
ROW_MARGIN = 2.0


def _card_rows(a, b, g, static: CameraStatic, card_vis, min_depth):
    """Rows [lo, hi) outside which every card (and so star) coverage is exactly 0.

    The card ramps (left, right, bottom, top) are > 0 only inside the quad whose sides are
    their zero lines (the card's image grown by half a pixel along each edge normal); its
    corners are where adjacent zero lines meet. Valid while the whole card is in front of
    the camera; otherwise (or for a degenerate quad) every row. No rows for a hidden card
    or one whose grown image misses the frame.
    """
    us, vs, ok = [], [], card_vis & (min_depth > 1e-3)
    for i in (0, 1):          # left, right
        for j in (2, 3):      # bottom, top
            det = a[i] * b[j] - a[j] * b[i]
            good = jnp.abs(det) > 1e-9
            inv = 1.0 / jnp.where(good, det, 1.0)
            us.append((b[i] * g[j] - b[j] * g[i]) * inv)
            vs.append((a[j] * g[i] - a[i] * g[j]) * inv)
            ok = ok & good
    u_lo, u_hi = jnp.min(jnp.stack(us)) - ROW_MARGIN, jnp.max(jnp.stack(us)) + ROW_MARGIN
    v_lo, v_hi = jnp.min(jnp.stack(vs)) - ROW_MARGIN, jnp.max(jnp.stack(vs)) + ROW_MARGIN
    seen = (u_hi > 0.0) & (u_lo < static.cols) & (v_hi > 0.0) & (v_lo < static.rows)
    big = 1e6
    lo = jnp.where(ok, v_lo, jnp.where(card_vis, -big, big))
    hi = jnp.where(ok, jnp.where(seen, v_hi, -big), jnp.where(card_vis, big, -big))
    return lo, hi


#: cos(x), sin(x) as plain arithmetic that XLA vectorises (``physics.fastmath.sincos``): its own
#: cos and sin are scalar library calls (~8 ns each on x86, as much as the rest of the
#: per-frame geometry)
_sincos = sincos


def _materialise(tree):
    """Identity on the float32 leaves of ``tree`` that makes XLA compute each of them once.

    XLA (CPU) fuses a cheap-looking producer into every consumer fusion, so the sines and
    cosines of the frame were re-derived in ~30 fusions per frame (a quarter of the
    render). A matrix product is a fusion boundary: the leaves are stacked and multiplied
    by the identity (exact for finite values), and the consumers read the product.
    (``optimization_barrier`` does not help: XLA removes it before fusion.)"""
    leaves, treedef = jax.tree.flatten(tree)
    idx = [i for i, x in enumerate(leaves)
           if not isinstance(x, float) and jnp.asarray(x).dtype == jnp.float32]
    if not idx:
        return tree
    vals = jnp.stack(jnp.broadcast_arrays(*[leaves[i] for i in idx]))
    vals = jnp.dot(jnp.eye(len(idx), dtype=jnp.float32), vals, precision=jax.lax.Precision.HIGHEST)
    for j, i in enumerate(idx):
        leaves[i] = vals[j]
    return jax.tree.unflatten(treedef, leaves)


def _hd(h, d, n, e):
    """h * (d * n + h * e), skipping Python-literal zeros."""
    if _is_zero(n) and _is_zero(e):
        return 0.0
    if _is_zero(n):
        return h * (h * e)
    if _is_zero(e):
        return h * (d * n)
    return h * (d * n + h * e)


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


def _frame(pose, target, params: CameraParams, seed, static: CameraStatic) -> _Frame:
    """All per-frame numbers of the pixel pass."""
    alpha, beta, gamma, sigma, thin, fx, (cp, sp), rows = _image_lines(pose, target, params, static)
    noise_scale = 255.0 * params.noise_std / TRI_STD
    levels = _levels(params, -65535.0 * noise_scale)
    horizon = 0.5 * static.rows - fx * sp / cp
    return _Frame(tuple(alpha), tuple(beta), tuple(gamma), sigma, thin, tuple(levels), horizon,
                  noise_scale, seed_word(seed), rows)
