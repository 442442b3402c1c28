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
