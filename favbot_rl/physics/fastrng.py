"""Counter-based noise for the per-step hot path: hash (seed, step, index) -> numbers.

On CPU the threefry PRNG is the bound of a cheap env step (a few hundred ns for a couple
of dozen words). Per-step sensor and actuation noise is instead a pure function of the
episode's 32-bit seed (drawn once from a JAX key at reset), the step counter and the index
of the number: two rounds of the murmur3 finaliser, integer ops only, no key to split or
reuse. Normals are Irwin-Hall sums of four 16-bit uniforms scaled to unit variance
(support +-3.46 sigma), plenty for actuation noise; uniforms are 24-bit.
"""

from __future__ import annotations

import jax.numpy as jnp
import numpy as np

GOLDEN = np.uint32(0x9E3779B9)
_C1, _C2 = np.uint32(0x85EBCA6B), np.uint32(0xC2B2AE35)


def fmix32(h):
    """murmur3's 32-bit finaliser (a bijection with full avalanche)."""
    h = h ^ (h >> 16)
    h = h * _C1
    h = h ^ (h >> 13)
    h = h * _C2
    return h ^ (h >> 16)


def words(seed, step, n, stream: int = 0):
    """Pseudo-random uint32 words for (seed, step, stream): ``n`` of them, or with ``n`` an
    index array (numpy, static) the words at those indices, the same numbers whichever asks."""
    seed = jnp.asarray(seed, jnp.uint32)
    base = fmix32(seed ^ (jnp.asarray(step, jnp.uint32) * GOLDEN + jnp.uint32(stream) * _C2))
    at = np.arange(n) if np.isscalar(n) else np.asarray(n)
    idx = jnp.asarray(at.astype(np.uint32) * _C1)
    return fmix32(fmix32(base + idx) ^ seed)


def normals(seed, step, n, stream: int = 0):
    """Approximately standard-normal float32 (Irwin-Hall of 4 uniforms): ``n`` of them, or
    the ones at the indices ``n`` (as ``words``)."""
    at = np.arange(n) if np.isscalar(n) else np.asarray(n)
    w = words(seed, step, np.stack([2 * at, 2 * at + 1], -1).reshape(-1), stream).reshape(at.size, 2)
    lo, hi = w & jnp.uint32(0xFFFF), w >> 16
    s = (lo[:, 0] + hi[:, 0] + lo[:, 1] + hi[:, 1]).astype(jnp.float32)
    return (s - 2.0 * 65535.0) * (np.sqrt(3.0) / 65536.0)


def uniforms(seed, step, n, stream: int = 0):
    """Float32 uniforms in [0, 1): ``n`` of them, or the ones at the indices ``n`` (as ``words``)."""
    return (words(seed, step, n, stream) >> 8).astype(jnp.float32) * np.float32(1.0 / (1 << 24))
