"""physics.fastmath: the polynomial atan2 / arccos agree with numpy's float64 ones to float32
rounding on every quadrant, the axes and the origin, and near arccos's ends."""

from __future__ import annotations

import jax
import jax.numpy as jnp
import numpy as np

from favbot_rl.physics import fastmath


def _angles_apart(a, b):
    d = np.mod(np.asarray(a, np.float64) - np.asarray(b, np.float64) + np.pi, 2 * np.pi) - np.pi
    return np.abs(d)


def test_atan2_within_float32_rounding_everywhere():
    th = np.linspace(-np.pi, np.pi, 200_001)
    r = np.concatenate([np.full_like(th, 1.0), np.full_like(th, 3e-4), np.full_like(th, 7e3)])
    th = np.tile(th, 3)
    y, x = (r * np.sin(th)).astype(np.float32), (r * np.cos(th)).astype(np.float32)
    got = np.asarray(jax.jit(fastmath.atan2)(y, x))
    want = np.arctan2(y.astype(np.float64), x.astype(np.float64))
    assert np.max(_angles_apart(got, want)) < 4e-7   # under 2 float32 ulps at pi (jnp.arctan2 itself: 2.4e-7)
    assert got.min() >= -np.pi - 1e-6 and got.max() <= np.pi + 1e-6


def test_atan2_on_the_axes_and_at_the_origin():
    y = jnp.array([0.0, 1.0, 0.0, -1.0, 0.0, 2.0, -2.0], jnp.float32)
    x = jnp.array([1.0, 0.0, -1.0, 0.0, 0.0, 2.0, -2.0], jnp.float32)
    want = np.array([0.0, np.pi / 2, np.pi, -np.pi / 2, 0.0, np.pi / 4, -3 * np.pi / 4])
    np.testing.assert_allclose(np.asarray(fastmath.atan2(y, x)), want, atol=2.5e-7)


def test_arccos_within_float32_rounding_including_its_ends():
    c = np.concatenate([np.linspace(-1.0, 1.0, 200_001), 1.0 - np.logspace(-7, -1, 1000),
                        -1.0 + np.logspace(-7, -1, 1000), [-1.5, 1.5]]).astype(np.float32)
    got = np.asarray(jax.jit(fastmath.arccos)(c))
    want = np.arccos(np.clip(c.astype(np.float64), -1.0, 1.0))
    assert np.max(np.abs(got - want)) < 4e-7   # under 2 float32 ulps at pi (jnp.arctan2 itself: 2.4e-7)


def test_mod_is_jnp_mod_to_rounding_and_in_range():
    x = np.concatenate([np.linspace(-50.0, 50.0, 100_001), [0.0, -0.0, 2 * np.pi, -2 * np.pi]]).astype(np.float32)
    m = np.float32(2 * np.pi)
    got, want = np.asarray(fastmath.mod(x, m)), np.asarray(jnp.mod(x, m))
    assert got.min() >= 0.0 and got.max() <= m
    # equal as angles (m and 0 are the same angle), to a few float32 ulps of 50
    assert np.max(_angles_apart(got, want)) < 2e-5


def test_sincos_within_float32_rounding():
    """``sincos`` (the arcs of ``dynamics.integrate`` and the camera's geometry): within 2 float32
    ulps of numpy's float64 cos and sin over the headings a long episode reaches, and exact at 0."""
    x = np.concatenate([np.linspace(-60.0, 60.0, 400_001), np.logspace(-8, 0, 1000),
                        -np.logspace(-8, 0, 1000)]).astype(np.float32)
    c, s = map(np.asarray, jax.jit(fastmath.sincos)(x))
    x64 = x.astype(np.float64)
    ulp = np.spacing(np.float32(1.0))
    assert np.max(np.abs(c - np.cos(x64))) < 2 * ulp
    assert np.max(np.abs(s - np.sin(x64)) / np.maximum(np.abs(np.sin(x64)), 1.0)) < 2 * ulp
    # small angles keep their relative accuracy (the arcs' sin(s/2) / (s/2) divides by them)
    small = np.abs(x64) < 1e-3
    assert np.max(np.abs(s[small] / x64[small] - 1.0)) < 2 * ulp
    c0, s0 = map(float, fastmath.sincos(jnp.float32(0.0)))
    assert (c0, s0) == (1.0, 0.0)


def test_arc_displacement_matches_float64_at_every_turn():
    """``dynamics.arc_displacement`` (sin(s)/s and (1 - cos s)/s from one sincos of s/2, a series
    where s is small): within 1e-6 relative of float64 from a straight line to a full turn."""
    from favbot_rl.physics import dynamics
    s = np.concatenate([[0.0], np.logspace(-7, np.log10(6.3), 4000)])
    s = np.concatenate([s, -s]).astype(np.float32)
    g = np.float32(2.0)
    tw = np.stack([np.full_like(s, 3.0), np.full_like(s, -0.5), s / g], -1).astype(np.float32)
    dx, dy = map(np.asarray, jax.jit(dynamics.arc_displacement)(jnp.asarray(tw), g))
    s64 = (tw[:, 2].astype(np.float64) * 2.0)
    small = np.abs(s64) < 1e-12
    a = np.where(small, 1.0, np.sin(s64) / np.where(small, 1.0, s64))
    b = np.where(small, 0.0, 2.0 * np.sin(0.5 * s64) ** 2 / np.where(small, 1.0, s64))   # (1 - cos s) / s
    want_x, want_y = 2.0 * (a * 3.0 - b * -0.5), 2.0 * (b * 3.0 + a * -0.5)
    assert np.max(np.abs(dx - want_x)) < 1e-6 * 6.1 and np.max(np.abs(dy - want_y)) < 1e-6 * 6.1
