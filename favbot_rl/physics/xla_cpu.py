"""XLA:CPU lowering choices for the env step: threefry as straight-line code, not a loop.

On CPU, JAX lowers the threefry2x32 hash (every ``jax.random.split``, ``fold_in``,
``normal``, ``uniform``, ``randint``) as a ``fori_loop`` of 5 trips, to keep compile times of
big programs down. XLA:CPU runs each instruction of a loop body as one thunk at a fixed cost,
so each call costs 5 trips x 16 thunks (13 of them copies of the loop state), whatever the
size of its array: on the env step's few-word key splits (one a step, more in every fresh
scenario) that is overhead, not arithmetic. ``unroll_threefry`` registers, for the CPU, the
lowering JAX itself uses on every other platform: the same 20 rounds unrolled, fused into one
kernel. It is integer arithmetic either way, so every random number is the same bit for bit
(tests/physics/test_xla_cpu.py checks the two lowerings against each other, and Random123's
known answer); what changes is how fast they come (``benchmarks/throughput_vs_revision.py``).

It touches JAX's internals (``jax._src``): on a JAX without them it does nothing and says so
(``unroll_threefry`` returns False; the test fails, so a JAX upgrade cannot lose it quietly).
It applies to what is traced after it runs, in the whole process: ``favbot_rl.envs.core``
calls it on import.
"""

from __future__ import annotations

import functools

_applied = False


def _threefry_module():
    try:
        from jax._src.random import threefry2x32 as tf    # jax >= 0.8
    except ImportError:
        try:
            from jax._src import prng as tf               # older jax
        except ImportError:
            return None
    return tf if hasattr(tf, "threefry2x32_p") and hasattr(tf, "_threefry2x32_lowering") else None


def unroll_threefry() -> bool:
    """Lower threefry2x32 on CPU without its loop (idempotent). True where it applies."""
    global _applied
    if _applied:
        return True
    tf = _threefry_module()
    if tf is None:
        return False
    from jax._src.interpreters import mlir
    rule = mlir.lower_fun(functools.partial(tf._threefry2x32_lowering, use_rolled_loops=False),
                          multiple_results=True)
    mlir.register_lowering(tf.threefry2x32_p, rule, platform="cpu")
    _applied = True
    return True


def rolled_threefry() -> None:
    """JAX's own CPU lowering again (the loop): for comparisons and tests."""
    global _applied
    tf = _threefry_module()
    if tf is None:
        return
    from jax._src.interpreters import mlir
    rule = mlir.lower_fun(functools.partial(tf._threefry2x32_lowering, use_rolled_loops=True),
                          multiple_results=True)
    mlir.register_lowering(tf.threefry2x32_p, rule, platform="cpu")
    _applied = False
