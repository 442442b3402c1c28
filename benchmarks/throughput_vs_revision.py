"""Env throughput of this tree against an earlier revision's, timed by the same code on the same
machine (issue 12: "keep the env at or above today's throughput").

    JAX_PLATFORMS=cpu python benchmarks/throughput_vs_revision.py [--rev 3387abd] [--rounds 3]

The ratio to the numpy twin (``benchmarks/throughput.py``) moves with the machine: the twin is a
Python loop, the JAX side a vectorised batch, and they do not speed up alike. The same commit gave
ratios of 405-670 on this project's machines. This script compares the JAX side alone. It checks
out ``--rev`` (default ``3387abd``, the house move: the last commit before the step-size-free
drives) into a temporary git worktree. Then, alternating the two trees for ``--rounds`` rounds,
it runs ``throughput.jax_rate`` (``AutoReset(FavbotEnv(), n)``, random actions, the rollout in
``jit`` + ``lax.scan`` sharded over 2 host devices, the best of three rollouts) in a fresh process
whose ``favbot_rl`` is that tree's. Both trees are timed by this tree's timing code: it uses only
the API they share (``FavbotEnv``, ``AutoReset``, ``EnvConfig``, ``action_nvec``). It prints each
round's env-steps/s and ratio (this tree / ``--rev``, best of batch 1024 and 4096). The last line
is JSON with every round and the median ratio. The worktree is removed at the end.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
#: the house move: the last revision before the step-size-free drives (issue 12's "today")
DEFAULT_REV = "3387abd"

_SNIPPET = """
import importlib.util, json, sys
spec = importlib.util.spec_from_file_location("throughput", sys.argv[1])
tp = importlib.util.module_from_spec(spec); spec.loader.exec_module(tp)
tp._setup(int(sys.argv[3]))
from favbot_rl.envs.config import EnvConfig
import favbot_rl
out = {"favbot_rl": favbot_rl.__file__}
for n in (1024, 4096):
    out[str(n)] = tp.jax_rate(EnvConfig(), n, int(sys.argv[2]), int(sys.argv[3]))[0]
print(json.dumps(out))
"""


def time_tree(tree: Path, steps: int, devices: int) -> dict:
    """env-steps/s at batch 1024 and 4096 with ``tree``'s ``favbot_rl``, timed in a fresh process."""
    env = {**os.environ, "PYTHONPATH": str(tree), "JAX_PLATFORMS": os.environ.get("JAX_PLATFORMS", "cpu")}
    res = subprocess.run([sys.executable, "-c", _SNIPPET, str(HERE / "throughput.py"), str(steps), str(devices)],
                         cwd=tree, env=env, capture_output=True, text=True)
    if res.returncode != 0:
        raise RuntimeError(f"timing {tree} failed (rc {res.returncode}):\n{res.stderr[-2000:]}")
    out = json.loads(res.stdout.strip().splitlines()[-1])
    if Path(out["favbot_rl"]).resolve().parent.parent != tree.resolve():
        raise RuntimeError(f"timing {tree} imported favbot_rl from {out['favbot_rl']}, not from that tree")
    return {"1024": out["1024"], "4096": out["4096"], "best": max(out["1024"], out["4096"])}


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--rev", default=DEFAULT_REV, help="the revision to compare with (git commit-ish)")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--steps", type=int, default=64, help="scan length per rollout")
    ap.add_argument("--devices", type=int, default=2)
    args = ap.parse_args(argv)
    if args.rounds < 1:
        ap.error(f"--rounds must be >= 1, got {args.rounds}")
    sha = subprocess.run(["git", "rev-parse", "--verify", f"{args.rev}^{{commit}}"], cwd=ROOT,
                         capture_output=True, text=True)
    if sha.returncode != 0:
        ap.error(f"--rev {args.rev!r} is not a commit of this repository")
    head = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, capture_output=True, text=True).stdout.strip()
    dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], cwd=ROOT,
                           capture_output=True, text=True).stdout.strip()
    head += " + uncommitted changes" if dirty else ""
    rounds = []
    with tempfile.TemporaryDirectory(prefix="favbot-rev-") as tmp:
        tree = Path(tmp) / "tree"
        subprocess.run(["git", "worktree", "add", "--detach", "-q", str(tree), sha.stdout.strip()], cwd=ROOT, check=True)
        try:
            for r in range(args.rounds):
                old = time_tree(tree, args.steps, args.devices)
                new = time_tree(ROOT, args.steps, args.devices)
                ratio = new["best"] / old["best"]
                rounds.append({"rev": old, "head": new, "ratio": ratio})
                print(f"round {r + 1}: {args.rev} {old['best']:,.0f} env-steps/s, {head} (this tree) "
                      f"{new['best']:,.0f} env-steps/s, ratio {ratio:.3f}", flush=True)
        finally:
            subprocess.run(["git", "worktree", "remove", "--force", str(tree)], cwd=ROOT, check=False)
    out = {"rev": args.rev, "head": head, "devices": args.devices, "steps": args.steps,
           "rounds": rounds, "median_ratio": round(statistics.median(r["ratio"] for r in rounds), 3)}
    print(json.dumps(out))
    return out


if __name__ == "__main__":
    main()
