"""Env throughput of this tree against an earlier revision's, timed by the same code on the same
machine (issue 12: "keep the env at or above today's throughput").

    JAX_PLATFORMS=cpu python benchmarks/throughput_vs_revision.py [--rev 3387abd] [--rounds 20] [--no-camera]

The ratio to the numpy twin (``benchmarks/throughput.py``) moves with the machine: the twin is a
Python loop, the JAX side a vectorised batch, and they do not speed up alike. The same commit gave
ratios of 405-670 on this project's machines. This script compares the JAX side alone. It checks
out ``--rev`` (default ``3387abd``, the house move: the last commit before the step-size-free
drives) into a temporary git worktree and starts one worker process per tree, whose
``favbot_rl`` is that tree's (checked). Each compiles this tree's ``throughput.make_rollout``
(``AutoReset(FavbotEnv(), n)``, random actions drawn by a hash, ``throughput.random_actions``,
not ``jax.random``, so that the harness costs both trees the same; the rollout in ``jit`` +
``lax.scan`` sharded over 2 host devices) at batch 1024 and 4096 once. Both trees are timed by this tree's timing code,
which uses only the API they share (``FavbotEnv``, ``AutoReset``, ``EnvConfig``, ``action_nvec``).
Then for ``--rounds`` rounds the two workers each time one rollout per batch size, back to back
(the first of them alternating), and the round's ratio is this tree's rate over ``--rev``'s (the
better batch size of each). On a shared machine the load changes over seconds: the earlier
version, a fresh process per tree and round, gave ratios of 0.73-1.11 for one tree within an
hour; paired back-to-back timings and the median over many rounds are what resolve a change of
10 %. It prints each round, the median ratio with its quartiles, and the best rate of each tree
against the other's; the last line is JSON with every round. The worktree is removed at the end.
``--no-camera`` times both trees' steps with a constant frame for an observation
(``throughput.make_rollout(camera=False)``): the rest of the step, physics and bookkeeping, alone.
"""

from __future__ import annotations

import argparse
import json
import math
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

_WORKER = """
import importlib.util, json, sys, time
spec = importlib.util.spec_from_file_location("throughput", sys.argv[1])
tp = importlib.util.module_from_spec(spec); spec.loader.exec_module(tp)
tp._setup(int(sys.argv[3]))
import jax
from favbot_rl.envs.config import EnvConfig
import favbot_rl
steps, batches = int(sys.argv[2]), (1024, 4096)
rolls = {n: tp.make_rollout(EnvConfig(), n, steps, int(sys.argv[3]), camera=sys.argv[4] == "1") for n in batches}
for n in batches:
    jax.block_until_ready(rolls[n](jax.random.PRNGKey(0)))          # compile
print(json.dumps({"favbot_rl": favbot_rl.__file__}), flush=True)
seed = 0
for line in sys.stdin:                     # one line per timing: one rollout per batch size
    seed += 1
    out = {}
    for n in batches:
        t0 = time.perf_counter()
        jax.block_until_ready(rolls[n](jax.random.PRNGKey(seed)))
        out[str(n)] = n * steps / (time.perf_counter() - t0)
    print(json.dumps(out), flush=True)
"""


class Worker:
    """A process with ``tree``'s ``favbot_rl`` that compiles ``throughput.make_rollout`` at batch
    1024 and 4096 once, then times one rollout of each per ``time()``."""

    def __init__(self, tree: Path, steps: int, devices: int, camera: bool = True):
        env = {**os.environ, "PYTHONPATH": str(tree), "JAX_PLATFORMS": os.environ.get("JAX_PLATFORMS", "cpu")}
        self.tree = tree
        # stderr to a file, not a pipe: a worker's warnings must not fill a pipe nobody reads
        self.err = tempfile.TemporaryFile(mode="w+")
        self.proc = subprocess.Popen([sys.executable, "-c", _WORKER, str(HERE / "throughput.py"), str(steps),
                                      str(devices), "1" if camera else "0"], cwd=tree, env=env, stdin=subprocess.PIPE,
                                     stdout=subprocess.PIPE, stderr=self.err, text=True)
        first = self._read()
        if Path(first["favbot_rl"]).resolve().parent.parent != tree.resolve():
            raise RuntimeError(f"timing {tree} imported favbot_rl from {first['favbot_rl']}, not from that tree")

    def _read(self) -> dict:
        line = self.proc.stdout.readline()
        if not line:
            self.proc.wait()
            self.err.seek(0)
            raise RuntimeError(f"timing {self.tree} failed (rc {self.proc.returncode}):\n{self.err.read()[-2000:]}")
        return json.loads(line)

    def time(self) -> dict:
        """env-steps/s of one rollout at batch 1024 and at 4096, and the better of the two."""
        self.proc.stdin.write("time\n")
        self.proc.stdin.flush()
        out = self._read()
        return {**out, "best": max(out["1024"], out["4096"])}

    def close(self):
        if self.proc.poll() is None:
            self.proc.stdin.close()
            self.proc.wait(timeout=60)
        self.err.close()


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--rev", default=DEFAULT_REV, help="the revision to compare with (git commit-ish)")
    ap.add_argument("--rounds", type=int, default=20)
    ap.add_argument("--steps", type=int, default=64, help="scan length per rollout")
    ap.add_argument("--devices", type=int, default=2)
    ap.add_argument("--no-camera", action="store_true", help="a constant frame for every observation")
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
        workers = []
        try:
            workers = [Worker(t, args.steps, args.devices, camera=not args.no_camera) for t in (tree, ROOT)]
            for r in range(args.rounds):
                # alternate which tree goes first, so a drift in load hits both alike
                pair = workers if r % 2 == 0 else workers[::-1]
                timed = {w.tree: w.time() for w in pair}
                old, new = timed[tree], timed[ROOT]
                ratio = new["best"] / old["best"]
                rounds.append({"rev": old, "head": new, "ratio": ratio})
                print(f"round {r + 1}: {args.rev} {old['best']:,.0f} env-steps/s, {head} (this tree) "
                      f"{new['best']:,.0f} env-steps/s, ratio {ratio:.3f}", flush=True)
        finally:
            for w in workers:
                w.close()
            subprocess.run(["git", "worktree", "remove", "--force", str(tree)], cwd=ROOT, check=False)
    ratios = sorted(r["ratio"] for r in rounds)
    out = {"rev": args.rev, "head": head, "devices": args.devices, "steps": args.steps,
           "camera": not args.no_camera, "rounds": rounds,
           "median_ratio": round(statistics.median(ratios), 3),
           "quartiles": [round(q, 3) for q in (statistics.quantiles(ratios, n=4) if len(ratios) > 1 else ratios * 3)],
           "best_ratio": round(max(r["head"]["best"] for r in rounds) / max(r["rev"]["best"] for r in rounds), 3),
           **sign_test(ratios)}
    print(f"median ratio {out['median_ratio']:.3f} (quartiles {out['quartiles'][0]:.3f}-{out['quartiles'][2]:.3f}), "
          f"best against best {out['best_ratio']:.3f}; {out['above']} of {len(ratios)} rounds above 1 "
          f"(one-sided sign test p = {out['sign_p']:.3g})")
    print(json.dumps(out))
    return out


def sign_test(ratios) -> dict:
    """How many rounds this tree was faster (ratio > 1), and the one-sided sign test's p of that
    many or more if neither tree were faster (each round a fair coin; ties count as not above)."""
    n, k = len(ratios), sum(r > 1.0 for r in ratios)
    return {"above": k, "sign_p": sum(math.comb(n, i) for i in range(k, n + 1)) / 2 ** n}


if __name__ == "__main__":
    main()
