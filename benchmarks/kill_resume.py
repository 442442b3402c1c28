"""kill -9 a short ``favbot-rl train`` run at random points, resume it each time, and check
that the learning curve is contiguous and equal to an uninterrupted run's.

    JAX_PLATFORMS=cpu python benchmarks/kill_resume.py --kills 20 --seed 0

Each kill lands at a random moment after the update chunk has compiled (so inside the
training loop: mid-update, mid-checkpoint, mid-``metrics.json``), then ``train --resume``
continues; after every resume the checkpoint's curve must be a prefix of the reference, and
at the end the whole curve (every key but the timing ``perf/*``) must equal it. Prints one
line per kill and ``kills survived: N/N``; exits 1 on any mismatch.
"""

from __future__ import annotations

import argparse
import json
import os
import random
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
#: a tiny run: 8 envs x 4 steps per update, one update per chunk, a checkpoint every chunk
TINY = ("env_id: favbot/FAVbot-v0\nscenario:\n  distance_cm: [8.0, 16.0]\n  bearing_deg: [-10.0, 10.0]\n"
        "max_time_s: 20.0\nseed: 0\nnum_envs: 8\nnum_steps: 4\nepochs: 1\nminibatches: 2\n"
        "updates_per_chunk: 1\ncheckpoint_every: 1\nkeep_checkpoints: 2\n")


def _cmd(*args) -> list[str]:
    return [sys.executable, "-m", "favbot_rl.cli", "train", "--no-progress", "--no-tensorboard", *args]


def _env() -> dict:
    env = dict(os.environ, JAX_PLATFORMS=os.environ.get("JAX_PLATFORMS", "cpu"))
    env["PYTHONPATH"] = str(ROOT) + os.pathsep + env.get("PYTHONPATH", "")
    env.setdefault("JAX_COMPILATION_CACHE_DIR", str(ROOT / ".cache" / "jax"))
    env.setdefault("JAX_PERSISTENT_CACHE_MIN_COMPILE_TIME_SECS", "1")
    return env


def curve(run: Path) -> list[dict]:
    rows = json.loads((run / "metrics.json").read_text())["rows"]
    return [{k: v for k, v in r.items() if not k.startswith("perf/")} for r in rows]


def saved_curve(run: Path) -> list[dict] | None:
    """The curve committed with the newest intact checkpoint (what a resume continues from);
    None when there is none (no checkpoint yet, or a kill tore the first one)."""
    sys.path.insert(0, str(ROOT))
    from favbot_rl.agents import checkpoint
    if not (run / "checkpoints").is_dir():
        return None
    try:
        _, info, _ = checkpoint.find_intact(run / "checkpoints")
    except checkpoint.CheckpointError:
        return None
    return [{k: v for k, v in r.items() if not k.startswith("perf/")} for r in info["meta"]["rows"]]


def _run_and_kill(cmd, delay_s: float, log) -> bool:
    """Start ``cmd``; ``delay_s`` after it reports the compiled chunk, SIGKILL it. True if killed."""
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=_env(),
                            cwd=ROOT)
    for line in proc.stdout:
        log.write(line)
        if "compiled the update chunk" in line:
            break
    else:
        return False if proc.wait() == 0 else _fail(f"{' '.join(cmd)} failed (see log)")
    deadline = time.monotonic() + delay_s
    while time.monotonic() < deadline and proc.poll() is None:
        time.sleep(0.005)
    if proc.poll() is not None:
        log.write(proc.stdout.read())
        if proc.returncode != 0:
            _fail(f"{' '.join(cmd)} failed (see log)")
        return False
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    return True


def _fail(msg: str):
    raise SystemExit(f"kill_resume: {msg}")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--kills", type=int, default=20)
    ap.add_argument("--updates", type=int, default=24, help="PPO updates of the run")
    ap.add_argument("--seed", type=int, default=0, help="seed of the kill times")
    ap.add_argument("--workdir", type=Path, default=None)
    args = ap.parse_args(argv)
    rng = random.Random(args.seed)
    work = args.workdir or Path(tempfile.mkdtemp(prefix="kill_resume_"))
    work.mkdir(parents=True, exist_ok=True)
    cfg = work / "tiny.yaml"
    cfg.write_text(TINY)
    steps = str(args.updates * 32)
    log = open(work / "log.txt", "w")
    t0 = time.perf_counter()
    # the uninterrupted reference, timed from the compiled chunk to its "done:" line: the kill window
    proc = subprocess.Popen(_cmd("--config", str(cfg), "--timesteps", steps, "--out", str(work / "ref")),
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=_env(), cwd=ROOT)
    t_compiled = t_done = None
    for line in proc.stdout:
        log.write(line)
        if "compiled the update chunk" in line:
            t_compiled = time.monotonic()
        elif line.startswith("done:"):   # printed after the last checkpoint: the loop's end
            t_done = time.monotonic()
    if proc.wait() != 0 or t_compiled is None or t_done is None:
        _fail("the reference run failed (see log)")
    train_s = t_done - t_compiled
    ref = curve(work / "ref")
    ref_s = time.perf_counter() - t0
    print(f"reference: {len(ref)} updates in {ref_s:.1f} s ({train_s:.2f} s from the compiled chunk to the end of training: kills fall in that window)")
    run = work / "killed"
    kills, ok, pending = 0, 0, []   # pending: kills of the current run, judged when it finishes
    while kills < args.kills or pending:
        fresh = saved_curve(run) is None     # nothing intact to resume: start again
        if fresh and run.exists():
            shutil.rmtree(run)
        cmd = (_cmd("--config", str(cfg), "--timesteps", steps, "--out", str(run)) if fresh
               else _cmd("--resume", str(run)))
        delay = rng.uniform(0.0, train_s)
        if kills < args.kills and _run_and_kill(cmd, delay, log):
            kills += 1
            have = saved_curve(run) or []
            prefix = have == ref[:len(have)]
            pending.append(prefix)
            print(f"kill {kills:2d}: at +{delay:.2f} s after compile, newest intact checkpoint: update "
                  f"{len(have):2d}, its curve {'a prefix of the reference' if prefix else 'MISMATCH'}",
                  flush=True)
            continue
        if kills >= args.kills:   # no more kills: resume to the end
            res = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                                 env=_env(), cwd=ROOT)
            log.write(res.stdout)
        good = curve(run) == ref
        print(f"  run finished: {len(curve(run))} rows, "
              f"{'contiguous and equal to the reference' if good else 'MISMATCH'} "
              f"({len(pending)} kills in it)", flush=True)
        ok += sum(good and p for p in pending)
        pending = []
        shutil.rmtree(run)
    print(f"kills survived: {ok}/{kills} (learning curve contiguous and equal to the uninterrupted run's); "
          f"{time.perf_counter() - t0:.0f} s; log {work / 'log.txt'}")
    return 0 if ok == kills else 1


if __name__ == "__main__":
    sys.exit(main())
