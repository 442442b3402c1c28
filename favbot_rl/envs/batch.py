"""Per-env selection over batched pytrees, and computing a function only where it is needed.

``where_compacted`` is the one way a batch pays for work that only some envs need: the
fresh scenarios of finished episodes (``wrappers.AutoReset``) and the swept-path success
test of drives that came near their star (``core.FavbotEnv.transition_batch``). The envs
that need it are compacted into a small fixed-size batch (the smallest of ``caps`` that
holds them, else all envs), the function runs on that batch and its results are scattered
back into the base. Each size is a ``lax.while_loop`` that runs once or not at all, so a
step where none needs it runs nothing, and the base is updated in place: a ``lax.switch``
(the earlier form) copied every leaf of the base on every branch, the one that changes
nothing included (178 copies a step for ``AutoReset``'s state; the loops brought
``benchmarks/throughput_vs_revision.py --rev 7094801`` to a median 1.06x). Every path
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
    sizes = sorted(c for c in set(caps) if 0 < c < n) + [n]
    run = jax.vmap(fn)

    def chunk(size):
        def body(carry):
            base, left = carry
            idx = jnp.nonzero(left, size=size, fill_value=n)[0]   # n: a dropped slot
            take = jnp.minimum(idx, n - 1)
            out = run(*jax.tree_util.tree_map(lambda x: x[take], inputs))
            base = jax.tree_util.tree_map(lambda x, y: x.at[idx].set(y, mode="drop"), base, out)
            return base, left.at[idx].set(False, mode="drop")
        return body

    # one loop per size, largest first, each running while more envs are left than the next
    # smaller size holds: so the smallest size that holds them all runs, once, or none runs
    carry = (base, pred)
    for j in range(len(sizes) - 1, -1, -1):
        below = sizes[j - 1] if j else 0
        carry = jax.lax.while_loop(lambda c, b=below: jnp.sum(c[1].astype(jnp.int32)) > b, chunk(sizes[j]), carry)
    return carry[0]
