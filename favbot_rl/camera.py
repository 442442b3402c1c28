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
(high), so stars under ~2 px fade early (printed "ink" vs exact: 10.6/10.9 px at 30 cm,
0.95/1.08 at 100 cm, 0.06/0.49 at 150 cm; ``supersample=2``: 0.50/0.49). Mean absolute
difference from the exact-area twin ``camera_ref.render_np``: about 0.3 grey levels.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Literal, NamedTuple

import jax
import jax.numpy as jnp
import numpy as np
from flax import struct

from favbot_rl.config import ConfigError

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
    does not re-derive them in every fusion that reads one (it did: 30 copies).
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


# Cephes sinf/cosf minimax polynomials on [-pi/4, pi/4] and a 3-part pi/2 (Cody-Waite).
_PIO2 = (1.5703125, 4.837512969970703125e-4, 7.54978995489188216e-8)
_SIN = (-1.9515295891e-4, 8.3321608736e-3, -1.6666654611e-1)
_COS = (2.443315711809948e-5, -1.388731625493765e-3, 4.166664568298827e-2)


def _sincos(x):
    """cos(x), sin(x) of float32 x within ~2 ulp for |x| < 1e4 rad (degrading slowly
    beyond): plain arithmetic that XLA vectorises; its cos/sin are scalar library calls
    (~8 ns each on x86, as much as the rest of the per-frame geometry)."""
    j = jnp.round(x * np.float32(2.0 / np.pi))
    r = ((x - j * _PIO2[0]) - j * _PIO2[1]) - j * _PIO2[2]
    z = r * r
    s = r + r * z * ((_SIN[0] * z + _SIN[1]) * z + _SIN[2])
    c = 1.0 - 0.5 * z + z * z * ((_COS[0] * z + _COS[1]) * z + _COS[2])
    q = j.astype(jnp.int32) & 3  # quadrant
    swap = (q & 1) == 1
    sin_, cos_ = jnp.where(swap, c, s), jnp.where(swap, s, c)
    return jnp.where((q + 1) & 2 == 2, -cos_, cos_), jnp.where(q & 2 == 2, -sin_, sin_)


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
    # tested in tests/test_camera.py), the clip the old code did by hand.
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


# ---------------------------------------------------------------- GROUND TRUTH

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
