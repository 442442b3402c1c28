"""Thunks an ``AutoReset`` rollout step compiles to: the optimised HLO's copies and fusions.

    JAX_PLATFORMS=cpu python benchmarks/hlo_ops.py [--batch 1024] [--mode frequency]

XLA:CPU runs each non-fused instruction of a computation (a fusion, a copy, a while, ...) as one
thunk, at a fixed cost apart from its arithmetic, so at small batches their count is part of a
step's time. This compiles the benchmarks' rollout (``AutoReset(FavbotEnv(), n)``, random
actions, 8 steps in ``jit`` + ``lax.scan``, one device) and counts, per computation that is not
a fusion's body, the copies, fusions and while loops; it prints the scan's body (one step,
without the branches and loops it calls) and the totals over every computation. It uses only the API that
``benchmarks/throughput_vs_revision.py`` does, so an older tree can be counted with it:
``git worktree add /tmp/old REV && PYTHONPATH=/tmp/old python benchmarks/hlo_ops.py``.
The last line is JSON.
"""

from __future__ import annotations

import argparse
import json
import os
import re
from collections import Counter


def _opcode(line: str) -> str | None:
    """The opcode of one HLO instruction line ``%x = SHAPE opcode(...)`` (tuple shapes too)."""
    if " = " not in line or not line.lstrip().startswith(("%", "ROOT")):
        return None
    rest = line.split(" = ", 1)[1]
    if rest.startswith("("):                       # a tuple shape: skip to its closing paren
        depth = 0
        for i, ch in enumerate(rest):
            depth += (ch == "(") - (ch == ")")
            if depth == 0:
                rest = rest[i + 1:]
                break
    else:
        rest = rest.split(" ", 1)[1] if " " in rest else ""
    m = re.match(r"\s*([a-z][\w-]*)\(", rest)
    return m.group(1) if m else None


def count_ops(hlo_text: str) -> tuple[dict[str, Counter], dict[str, str]]:
    """({computation: Counter of its instructions' opcodes}, {computation: its text}), fusion
    bodies left out."""
    ops, texts = {}, {}
    for comp in re.split(r"\n(?=\S)", hlo_text):
        head = comp.split("\n", 1)[0]
        name = "ENTRY" if head.startswith("ENTRY") else head.split(" ")[0]
        if not (name == "ENTRY" or name.startswith("%")) or "fused" in name:
            continue
        ops[name] = Counter(filter(None, map(_opcode, comp.split("\n")[1:])))
        texts[name] = comp
    return ops, texts


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--batch", type=int, default=1024)
    ap.add_argument("--mode", default="frequency")
    args = ap.parse_args(argv)
    if args.batch < 1:
        ap.error(f"--batch must be >= 1, got {args.batch}")
    os.environ["XLA_FLAGS"] = (os.environ.get("XLA_FLAGS", "") + " --xla_force_host_platform_device_count=1").strip()

    import jax
    import jax.numpy as jnp

    import favbot_rl
    from favbot_rl.envs.config import EnvConfig
    from favbot_rl.envs.core import FavbotEnv
    from favbot_rl.envs.wrappers import AutoReset

    n = args.batch
    ar = AutoReset(FavbotEnv(EnvConfig(action_mode=args.mode)), n)
    nvec = ar.env.action_nvec

    def roll(state):
        def body(s, k):
            a = jax.random.randint(k, (n, len(nvec)), 0, jnp.asarray(nvec))
            s = ar.step(s, a[:, 0] if len(nvec) == 1 else a)
            return s, s.done.sum()
        return jax.lax.scan(body, state, jax.random.split(jax.random.PRNGKey(1), 8))

    state = jax.jit(ar.reset)(jax.random.PRNGKey(0))
    ops, texts = count_ops(jax.jit(roll).lower(state).compile().as_text())
    body = re.search(r"body=(%[\w.\-]+)", texts["ENTRY"]).group(1)   # the scan's while loop
    total = sum(ops.values(), Counter())
    keys = ("copy", "fusion", "while")
    out = {"favbot_rl": favbot_rl.__file__, "batch": n, "mode": args.mode,
           "scan_body": {k: ops[body][k] for k in keys}, "all": {k: total[k] for k in keys}}
    print(f"favbot_rl from {out['favbot_rl']}")
    print("scan body: " + ", ".join(f"{k} {v}" for k, v in out["scan_body"].items()))
    print("all computations: " + ", ".join(f"{k} {v}" for k, v in out["all"].items()))
    print(json.dumps(out))
    return out


if __name__ == "__main__":
    main()
