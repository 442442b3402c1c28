"""Per-env selection over batched pytrees, and computing a function only where it is needed.

``where_compacted`` is the one way a batch pays for work that only some envs need: the
fresh scenarios of finished episodes (``wrappers.AutoReset``) and the swept-path success
test of drives that came near their star (``core.FavbotEnv.transition_batch``). The envs
that need it are compacted into a small fixed-size batch (the smallest of ``caps`` that
holds them), the function runs on that batch and its results are scattered back; with
more of them than the largest cap it runs on every env and selects. The branch is a
``lax.switch`` on their number, so a step where none needs it runs nothing. Every path
gives env i the function of its own inputs: results agree bitwise on integers and flags,
floats to float32 rounding (XLA may vectorise a batch of 1 and of N apart).
"""

from __future__ import annotations

import jax
import jax.numpy as jnp


def select_envs(pred, a, b):
    """Per-env ``where(pred, a, b)`` over two batched pytrees (pred: (n,), the leading axis)."""
    def one(x, y):
        return jnp.where(pred.reshape(pred.shape + (1,) * (x.ndim - 1)), x, y)
    return jax.tree_util.tree_map(one, a, b)


def default_caps(num_envs: int) -> tuple[int, ...]:
    """Compacted batch sizes tried in turn (then all envs): 1/32 and 1/8 of them."""
    return tuple(sorted({max(1, num_envs // 32), max(1, num_envs // 8)} - {num_envs}))


def where_compacted(pred, fn, inputs: tuple, base, caps: tuple[int, ...]):
    """Per env i: ``fn(*inputs[i])`` where ``pred[i]``, ``base[i]`` elsewhere (batched
    pytrees, leading axis = env; ``fn``'s output has ``base``'s structure), with ``fn`` run
    only on the envs where ``pred`` holds (see the module doc)."""
    n = pred.shape[0]
    caps = sorted(c for c in set(caps) if 0 < c < n)
    run = jax.vmap(fn)

    def compact(cap):
        def branch(base):
            idx = jnp.nonzero(pred, size=cap, fill_value=n)[0]   # n: a dropped slot
            take = jnp.minimum(idx, n - 1)
            out = run(*jax.tree_util.tree_map(lambda x: x[take], inputs))
            return jax.tree_util.tree_map(lambda x, y: x.at[idx].set(y, mode="drop"), base, out)
        return branch

    def everyone(base):
        return select_envs(pred, run(*inputs), base)

    branches = [lambda base: base] + [compact(c) for c in caps] + [everyone]
    count = jnp.sum(pred.astype(jnp.int32))
    which = sum(((count > c).astype(jnp.int32) for c in caps), (count > 0).astype(jnp.int32))
    return jax.lax.switch(which, branches, base)
