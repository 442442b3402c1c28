"""``atan2``, ``arccos``, ``mod`` and ``sincos`` for the per-arc hot paths (``passage.first_hit``,
the arcs of ``dynamics.integrate``, the camera's geometry).

XLA:CPU evaluates ``jnp.arctan2``, ``jnp.arccos`` and ``jnp.mod`` one value at a time:
about 28, 25 and 10 ns a value in a jitted batch of 17,408 (1,024 drives x 17 arcs), against
1.1, 2.3 and under 1 ns for the functions here, and 0.9 ns for a multiply-add
(``benchmarks/fastmath_bench.py``, this 2-core machine). The swept-path success test takes
all three on every arc of every drive, twice, and was the largest part of an env step.

``atan2`` reduces to atan(a), a = min / max of |x|, |y| in [0, 1], and evaluates
atan(a) = a P(a^2), P of degree 8 fitted by weighted least squares iterated to minimax
(Lawson) on [0, 1]: 6e-9 rad in exact arithmetic; in float32 within 3.2e-7 rad of the
float64 angle on every quadrant (tests/physics/test_fastmath.py), under 2 ulps of an angle
near pi (``jnp.arctan2`` itself: 2.4e-7). ``arccos(c) = atan2(sqrt((1 - c)(1 + c)), c)``:
the factored form keeps the angle accurate near c = +-1, where 1 - c^2 would cancel. Signed zeros are not kept
(``atan2(-0.0, -1.0)`` is +pi): the callers take angles modulo 2 pi.

``sincos`` (Cephes' sinf / cosf polynomials after a three-part Cody-Waite reduction by pi/2)
replaces ``jnp.cos`` / ``jnp.sin``, also scalar library calls on XLA:CPU (~8 ns a value), on the
arcs of every drive (17 headings and 17 turn angles a piece) and in the camera's geometry.
"""

from __future__ import annotations

import jax.numpy as jnp
import numpy as np

#: atan(a) / a as a polynomial in a^2 on [0, 1], lowest order first
_ATAN = (9.9999988638e-01, -3.3332597028e-01, 1.9985906760e-01, -1.4161229154e-01,
         1.0498945939e-01, -7.2348570794e-02, 3.9781220055e-02, -1.4401355635e-02,
         2.4567239762e-03)


def atan2(y, x):
    """The angle of (x, y) in [-pi, pi], elementwise (0 at the origin)."""
    ax, ay = jnp.abs(x), jnp.abs(y)
    hi, lo = jnp.maximum(ax, ay), jnp.minimum(ax, ay)
    a = lo / jnp.where(hi > 0, hi, 1.0)
    s = a * a
    p = jnp.full_like(s, _ATAN[-1])
    for c in _ATAN[-2::-1]:
        p = p * s + c
    r = a * p
    r = jnp.where(ay > ax, 0.5 * jnp.pi - r, r)
    r = jnp.where(x < 0, jnp.pi - r, r)
    return jnp.where(y < 0, -r, r)


def arccos(c):
    """arccos of ``c`` clipped to [-1, 1], elementwise, in [0, pi]."""
    c = jnp.clip(c, -1.0, 1.0)
    return atan2(jnp.sqrt((1.0 - c) * (1.0 + c)), c)


def mod(x, m):
    """``x`` modulo the positive ``m``, in [0, m): x - m floor(x / m). Equal to ``jnp.mod`` to rounding; where
    x / m rounds up to an integer the result can be m itself instead of 0."""
    return x - m * jnp.floor(x / m)


# Cephes sinf/cosf minimax polynomials on [-pi/4, pi/4] and a 3-part pi/2 (Cody-Waite).
_PIO2 = (1.5703125, 4.837512969970703125e-4, 7.54978995489188216e-8)
_SIN = (-1.9515295891e-4, 8.3321608736e-3, -1.6666654611e-1)
_COS = (2.443315711809948e-5, -1.388731625493765e-3, 4.166664568298827e-2)


def sincos(x):
    """cos(x), sin(x) of float32 x within ~2 ulp for |x| < 1e4 rad (degrading slowly
    beyond): plain arithmetic that XLA vectorises (its cos and sin are scalar library calls)."""
    j = jnp.round(x * np.float32(2.0 / np.pi))
    r = ((x - j * _PIO2[0]) - j * _PIO2[1]) - j * _PIO2[2]
    z = r * r
    s = r + r * z * ((_SIN[0] * z + _SIN[1]) * z + _SIN[2])
    c = 1.0 - 0.5 * z + z * z * ((_COS[0] * z + _COS[1]) * z + _COS[2])
    q = j.astype(jnp.int32) & 3  # quadrant
    swap = (q & 1) == 1
    sin_, cos_ = jnp.where(swap, c, s), jnp.where(swap, s, c)
    return jnp.where((q + 1) & 2 == 2, -cos_, cos_), jnp.where(q & 2 == 2, -sin_, sin_)

