"""FAVbot's camera: a pure-JAX pinhole renderer of the star target, 30 x 40 uint8.

World frame: x, y in cm on the floor, z up. Robot pose ``(x, y, theta)``: centre of the
3-cm body, theta CCW from +x. The camera sits ``cam_offset_cm`` ahead of the centre,
``height_cm`` above the floor, pitched down by ``pitch_rad``, looking along the heading.
Target ``(x, y, facing)``: the star's centre on the floor plane and the direction its
printed face points to. ``CameraStatic.mode``: ``"upright"``, a vertical card (normal =
facing, star centre ``star_height_cm`` up, clipped at the floor; seen from behind, the
blank back is drawn and the star hidden), or ``"floor"``, card and star flat on the
floor (top tip along facing).

Method (no PRNG, no loops over pixels): a pixel's ray meets the target plane at
homogeneous plane coordinates *linear* in the pixel coordinates (u, v), signed so that
rays meeting the plane in front of the camera test correctly. So each card or star edge
is an image line; its value, normalised to a signed distance d in pixels, gives the area
coverage clip(0.5 + d) (exact along a straight edge). Card = min of its 4 edges'. Star =
where at least 4 of 5 "bent lines" (tip-edge pairs; straight lines for the regular
pentagram) hold: clip(sum of their coverages - 3), see ``_star_coverage``. Floor and
background split at the horizon row. Brightness/contrast tone the four grey levels
(compositing is affine); sensor noise is a counter-based integer hash (lowbias32) of
(pixel, seed), triangular from two 16-bit halves. Default regular star, per pixel: 9
lines (2 fused multiply-adds) and ~30 compare/select/add ops in one XLA loop over the
frame; rows the card's image cannot reach (``_card_rows``) take the background without
the coverage arithmetic (a select whose condition is constant along a row: same pixels,
and the compiler branches on it). Per frame, the geometry is a few hundred scalar ops,
vectorised over the batch; its sines and cosines are polynomials (``_sincos``) computed
once (``_materialise``).

Accuracy: coverage is approximate within about a pixel of the tips (low) and notches
(high), so stars under ~2 px fade early (printed "ink" vs exact, tests/camera: 10.6/10.9 px at 30 cm,
0.95/1.08 at 100 cm, 0.06/0.49 at 150 cm; ``supersample=2``: 0.50/0.49). Mean absolute
difference from the exact-area twin ``camera.twin.render_np``: about 0.3 grey levels.

The per-frame geometry (image lines, reachable rows, levels, noise seed) lives in
``favbot_rl.camera.geometry``, the configs in ``favbot_rl.camera.params``, the ground truth
(``bearing``, ``true_class``) in ``favbot_rl.camera.truth``; this module is the pixel pass.
"""

from __future__ import annotations

import jax.numpy as jnp
import numpy as np

from favbot_rl.camera.geometry import GOLDEN, _Frame, _frame, _mix32, n_star_lines
from favbot_rl.camera.params import CameraParams, CameraStatic

# ---------------------------------------------------------------- RENDER

# Per-pixel min/max as compare + select: XLA's minimum/maximum propagate NaN, which costs
# several instructions per vector on x86 (``benchmarks/camera_bench.py`` times the frame).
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


def _background(fr: _Frame, v, k: int):
    """Floor / background level at sample rows ``v`` (split at the horizon, anti-aliased)."""
    floor_l, back_l = fr.levels[0], fr.levels[1]
    return back_l + (floor_l - back_l) * _clip01(0.5 + (v - fr.horizon) * k)


def _shade(fr: _Frame, u, v, k: int, n_star: int):
    """Grey level (before noise) at sample points (u, v), arrays of constants."""
    card_l, star_l = fr.levels[2], fr.levels[3]
    ramp = [fr.alpha[i] * u + (fr.beta[i] * v + fr.gamma[i]) for i in range(len(fr.alpha))]
    star = _clip01(_star_coverage(ramp[:n_star], fr.sigma))
    card = _min(_min(ramp[n_star], ramp[n_star + 1]), _min(ramp[n_star + 2], ramp[n_star + 3]))
    card = _clip01(_min(card, fr.thin))
    img = _background(fr, v, k)
    img = img + (card_l - img) * card
    return img + (star_l - img) * star


def _noise_and_quantise(img, fr: _Frame, pix):
    """Add the hash noise of pixels ``pix`` (constant uint32 pixel index * GOLDEN) and
    round to uint8 (the levels carry the + 0.5: truncation rounds)."""
    bits = _mix32(pix + fr.word)
    tri = ((bits & jnp.uint32(0xFFFF)) + (bits >> 16)).astype(jnp.int32)  # 0..131070
    img = img + tri.astype(jnp.float32) * fr.noise_scale
    # XLA's float -> uint8 conversion saturates (below 0 and NaN -> 0, above 255 -> 255;
    # tests/camera/test_camera.py checks it), so no clip is needed.
    return img.astype(jnp.uint8)


def render(pose, target, params: CameraParams, seed, static: CameraStatic = CameraStatic()):
    """One camera frame, ``jnp.uint8 (rows, cols)``; pure, jittable, vmappable.

    pose (3,) = (x, y, theta) of the robot; target (3,) = (x, y, facing) of the star;
    seed: uint32 scalar or small int array, the only source of sensor noise.
    """
    return _render(pose, target, params, seed, static)


def _render(pose, target, params: CameraParams, seed, static: CameraStatic, skip_rows: bool = True):
    """``render``; ``skip_rows=False`` runs the coverage pass on every row (tests)."""
    pose, target = jnp.asarray(pose, jnp.float32), jnp.asarray(target, jnp.float32)
    k, rows, cols = static.supersample, static.rows, static.cols
    fr = _frame(pose, target, params, seed, static)
    n_star = n_star_lines(static)
    # One vectorised loop over the frame's pixels, per-frame numbers hoisted out of it;
    # supersampling adds k * k sample offsets inside the same loop (nothing stored). The
    # column and row coordinates are broadcast (not full constant frames), so row terms
    # can be hoisted out of the loop along a row.
    u = np.arange(cols, dtype=np.float32)[None, :]
    v = np.arange(rows, dtype=np.float32)[:, None]
    offsets = (np.arange(k, dtype=np.float32) + 0.5) / k
    samples = [_shade(fr, u + du, v + dv, k, n_star) for dv in offsets for du in offsets]
    backs = [_background(fr, v + dv, k) for dv in offsets for du in offsets]
    if k > 1:
        samples = [sum(samples[1:], samples[0]) * (1.0 / (k * k))]
        backs = [sum(backs[1:], backs[0]) * (1.0 / (k * k))]
    # Rows the card cannot reach keep the background: the same value the coverage pass
    # would give there (every coverage is exactly 0), so this select changes no pixel. Its
    # condition is constant along a row, so the compiler may branch on it and skip the
    # coverage arithmetic of such rows (LLVM sinks part of it into the branch by default,
    # and unswitches the whole row loop with a higher ``-unswitch-threshold``).
    top = np.arange(rows, dtype=np.float32)[:, None]
    need = (top + 1.0 > fr.rows[0]) & (top < fr.rows[1]) if skip_rows else True
    img = jnp.where(need, samples[0], jnp.broadcast_to(backs[0], (rows, cols)))
    pix = jnp.asarray(np.arange(rows * cols, dtype=np.uint32).reshape(rows, cols) * np.uint32(GOLDEN))
    return _noise_and_quantise(img, fr, pix)
