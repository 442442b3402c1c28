"""favbot_rl.physics.xla_cpu: threefry lowered without its loop on CPU gives the same numbers."""

import jax
import jax.numpy as jnp
import numpy as np

from favbot_rl.physics import xla_cpu


def _draws(key):
    """A bit of everything the env draws: splits, fold_in, bits, normals, uniforms, ints, vmapped."""
    k1, k2, k3 = jax.random.split(key, 3)
    keys = jax.random.split(jax.random.fold_in(k1, 7), 64)
    return (k1, k2, jax.random.bits(k3, (5,), jnp.uint32), jax.random.normal(k2, (33,)),
            jax.vmap(lambda k: jax.random.uniform(k, (3,)))(keys),
            jax.vmap(lambda k: jax.random.randint(k, (), 0, 100))(keys),
            jax.random.exponential(k3, (4, 6)))


def _whiles(fn, *args):
    return jax.jit(fn).lower(*args).compile().as_text().count(" while(")


def test_unrolled_threefry_draws_the_same_numbers_as_the_loop():
    keys = [jax.random.PRNGKey(s) for s in (0, 1, 12345, 2 ** 31 - 1)]
    assert xla_cpu.unroll_threefry()                       # applies on the JAX this package pins
    try:
        xla_cpu.rolled_threefry()
        rolled = [jax.jit(lambda k: _draws(k))(k) for k in keys]     # fresh functions: traced again
        loops_rolled = _whiles(lambda k: jax.random.split(k, 4), keys[0])
    finally:
        assert xla_cpu.unroll_threefry()
    unrolled = [jax.jit(lambda k: _draws(k))(k) for k in keys]
    loops_unrolled = _whiles(lambda k: jax.random.split(k, 4), keys[0])
    assert loops_rolled >= 1 and loops_unrolled == 0        # the loop is gone ...
    for a, b in zip(rolled, unrolled):                     # ... and every number is the same, bit for bit
        for x, y in zip(jax.tree_util.tree_leaves(a), jax.tree_util.tree_leaves(b)):
            np.testing.assert_array_equal(np.asarray(x), np.asarray(y))


def test_threefry_known_answer():
    """Random123's known-answer vector for threefry2x32 (20 rounds), through the unrolled lowering."""
    from jax.extend.random import threefry_2x32

    assert xla_cpu.unroll_threefry()
    key = jnp.array([0x13198A2E, 0x03707344], jnp.uint32)
    out = jax.jit(threefry_2x32)(key, jnp.array([0x243F6A88, 0x85A308D3], jnp.uint32))
    np.testing.assert_array_equal(np.asarray(out), np.array([0xC4923A9C, 0x483DF7A0], np.uint32))
