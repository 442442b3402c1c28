"""Thunks an ``AutoReset`` rollout step compiles to: the optimised HLO's copies and fusions.

    JAX_PLATFORMS=cpu python benchmarks/hlo_ops.py [--batch 1024] [--mode frequency]

XLA:CPU runs each non-fused instruction of a computation (a fusion, a copy, a while, ...) as one
thunk, at a fixed cost apart from its arithmetic, so at small batches their count is part of a
step's time. This compiles the rollout that ``benchmarks/throughput.py`` times (``make_rollout``:
``AutoReset(FavbotEnv(), n)`` reset, then random actions, here 8 steps in ``jit`` + ``lax.scan``,
one device) and counts, per computation that is not a fusion's body, the copies, fusions and
while loops. It prints the scan's body (one step, without the branches and loops it calls) and
the totals over every computation. ``benchmarks/throughput_vs_revision.py`` times the same
rollout on two trees; an older tree is counted through a worktree:
``git worktree add /tmp/old REV && PYTHONPATH=/tmp/old python benchmarks/hlo_ops.py``.
The last line is JSON.
"""

from __future__ import annotations

import argparse
import json
import re
import sys
from collections import Counter
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import throughput  # noqa: E402  (benchmarks/throughput.py: the rollout it times)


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
    throughput._setup(1)

    import jax

    import favbot_rl
    from favbot_rl.envs.config import EnvConfig

    roll = throughput.make_rollout(EnvConfig(action_mode=args.mode), args.batch, 8, 1)
    ops, texts = count_ops(roll.lower(jax.random.PRNGKey(0)).compile().as_text())
    # the scan's while loop: of the entry's loops (the reset's PRNG ones too), the one with most fusions
    loops = re.findall(r"body=(%[\w.\-]+)", texts["ENTRY"])
    body = max(loops, key=lambda c: ops[c]["fusion"])
    total = sum(ops.values(), Counter())
    keys = ("copy", "fusion", "while")
    out = {"favbot_rl": favbot_rl.__file__, "batch": args.batch, "mode": args.mode,
           "scan_body": {k: ops[body][k] for k in keys}, "all": {k: total[k] for k in keys}}
    print(f"favbot_rl from {out['favbot_rl']}")
    print("scan body: " + ", ".join(f"{k} {v}" for k, v in out["scan_body"].items()))
    print("all computations: " + ", ".join(f"{k} {v}" for k, v in out["all"].items()))
    print(json.dumps(out))
    return out


if __name__ == "__main__":
    main()
