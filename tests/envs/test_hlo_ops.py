"""``benchmarks/hlo_ops.py`` (its HLO parsing) and what it is for: ``batch.where_compacted``
updates its base in place, with no copy of each leaf (a ``lax.switch`` copied them all)."""

from __future__ import annotations

import jax
import jax.numpy as jnp
import pytest

from favbot_rl.envs.batch import where_compacted

HLO = """HloModule m

%fused_add (a: f32[4]) -> f32[4] {
  %a = f32[4]{0} parameter(0)
  ROOT %r = f32[4]{0} add(%a, %a)
}

ENTRY %main (p: f32[4]) -> (s32[], f32[4]) {
  %p = f32[4]{0} parameter(0)
  %c = f32[4]{0} copy(%p)
  %f = f32[4]{0} fusion(%c), kind=kLoop, calls=%fused_add
  %t = (s32[], f32[4]{0}) tuple(%i, %f)
  ROOT %w = (s32[], /*index=1*/f32[4]{0}) while(%t), condition=%cond, body=%body
}
"""


def test_opcodes_are_read_past_tuple_shapes_and_fusion_bodies_left_out(load_script):
    ops, texts = load_script("benchmarks/hlo_ops.py").count_ops(HLO)
    assert set(ops) == {"ENTRY"}
    assert ops["ENTRY"] == {"parameter": 1, "copy": 1, "fusion": 1, "tuple": 1, "while": 1}
    assert "body=%body" in texts["ENTRY"]


def test_a_bad_batch_is_refused(load_script, capsys):
    with pytest.raises(SystemExit):
        load_script("benchmarks/hlo_ops.py").main(["--batch", "0"])
    assert "--batch must be >= 1, got 0" in capsys.readouterr().err


def test_where_compacted_does_not_copy_its_base(load_script):
    """Inside a scan (as ``AutoReset``'s state is), the 24 leaves of the base are not copied:
    fewer copies in the scan and what it calls than leaves (1 when this was written; the
    ``lax.switch`` form had 97: every leaf in each of its three compacting branches, and 25
    in the scan's body). The entry's copies, of the non-donated arguments into the scan, are
    left out."""
    n, leaves = 64, 24
    base = tuple(jnp.arange(n, dtype=jnp.float32) + i for i in range(leaves))

    def fn(x):
        return tuple(x * (i + 2.0) for i in range(leaves))

    def roll(base):
        def body(b, k):
            u = jnp.float32(0.01) * ((jnp.arange(n) * 7 + k * 3) % 100)   # 5 % of the envs below 0.05
            return where_compacted(u < 0.05, fn, (u,), b, (4, 16)), None
        return jax.lax.scan(body, base, jnp.arange(3))[0]

    ops, _ = load_script("benchmarks/hlo_ops.py").count_ops(jax.jit(roll).lower(base).compile().as_text())
    copies = sum(c["copy"] for name, c in ops.items() if name != "ENTRY")
    assert copies < leaves, copies
