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

try:                                                  # JAX internals: absent, this module does nothing
    from jax._src.interpreters import mlir
    try:
        from jax._src.random import threefry2x32 as _tf    # this JAX's layout
    except ImportError:
        from jax._src import prng as _tf                    # an older one
    _OK = hasattr(_tf, "threefry2x32_p") and hasattr(_tf, "_threefry2x32_lowering")
except ImportError:
    _OK = False

_applied = False


def _lower(rolled: bool) -> bool:
    if not _OK:
        return False
    rule = mlir.lower_fun(functools.partial(_tf._threefry2x32_lowering, use_rolled_loops=rolled),
                          multiple_results=True)
    mlir.register_lowering(_tf.threefry2x32_p, rule, platform="cpu")
    return True


def unroll_threefry() -> bool:
    """Lower threefry2x32 on CPU without its loop (idempotent). True where it applies."""
    global _applied
    _applied = _applied or _lower(rolled=False)
    return _applied


def rolled_threefry() -> None:
    """JAX's own CPU lowering again (the loop): for comparisons and tests."""
    global _applied
    _lower(rolled=True)
    _applied = False
