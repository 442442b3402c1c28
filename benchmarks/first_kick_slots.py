"""What ``FavbotEnv.transition_batch``'s first pass costs at each number of kick slots
(``core.FIRST_KICK_SLOTS``): env throughput, paired in one process, and how many drives use
every slot (those are integrated again with all ``kick_slots``).

    JAX_PLATFORMS=cpu python benchmarks/first_kick_slots.py [--slots 4,3,2] [--mode frequency]
        [--n 1024] [--steps 128] [--rounds 16] [--devices 2] [--no-camera]

Each slot count compiles ``throughput.make_rollout`` (random actions by a hash, ``AutoReset``,
``jit`` + ``lax.scan``, sharded over ``--devices`` host devices); the check line shows each
one's done count and frame checksum, which agree (a drive with fewer kicks than slots is the
full drive; the drives run again are the same drives). Then ``--rounds`` rounds time one
rollout of each, back to back, the order alternating, and each round's ratio is a slot count's
rate over the first's; it prints the median ratio with its quartiles. The saturated fraction
is ``passage.saturated`` over ``16 x --n`` random drives of ``--mode``. The last line is JSON.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from throughput import _setup, make_rollout, random_actions  # noqa: E402

MODES = ("frequency", "duration")


def _slot_list(text: str) -> list[int]:
    try:
        slots = [int(s) for s in text.split(",")]
    except ValueError:
        slots = []
    if not slots or any(s < 1 for s in slots) or len(set(slots)) != len(slots):
        raise argparse.ArgumentTypeError(f"--slots {text!r}: distinct integers >= 1, comma-separated, e.g. 4,3,2")
    return slots


def saturated_fraction(mode: str, n: int, slots: list[int], steps: int = 16) -> dict[int, float]:
    """Fraction of ``steps x n`` random drives (``AutoReset`` rollout) that use every one of
    ``s`` first-pass kick slots, for each ``s`` in ``slots``."""
    import jax

    from favbot_rl.envs.config import EnvConfig
    from favbot_rl.envs.core import FavbotEnv
    from favbot_rl.envs.wrappers import AutoReset
    from favbot_rl.physics import passage

    env = AutoReset(FavbotEnv(EnvConfig(action_mode=mode)), n)
    nvec = env.env.action_nvec

    def body(state, k):
        a = random_actions(k, n, nvec)
        a = a[:, 0] if len(nvec) == 1 else a
        used = {s: jax.vmap(lambda sim, act, s=s: passage.saturated(env.env.drive(sim, act, slots=s).path, s))(
            state.pipeline_state, a).mean() for s in slots}
        return env.step(state, a), used

    _, used = jax.jit(lambda key: jax.lax.scan(body, env.reset(key), jax.random.split(key, steps)))(
        jax.random.PRNGKey(7))
    return {s: float(v.mean()) for s, v in used.items()}


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--slots", type=_slot_list, default=[4, 3, 2])
    ap.add_argument("--mode", choices=MODES, default="frequency")
    ap.add_argument("--n", type=int, default=1024)
    ap.add_argument("--steps", type=int, default=128)
    ap.add_argument("--rounds", type=int, default=16)
    ap.add_argument("--devices", type=int, default=2)
    ap.add_argument("--no-camera", action="store_true")
    args = ap.parse_args(argv)
    for name in ("n", "steps", "rounds", "devices"):
        if getattr(args, name) < 1:
            ap.error(f"--{name} {getattr(args, name)}: must be >= 1")
    _setup(args.devices)
    import jax

    from favbot_rl.envs import core
    from favbot_rl.envs.config import EnvConfig

    keep = core.FIRST_KICK_SLOTS
    rolls = {}
    try:
        for s in args.slots:          # the constant is read when the rollout is traced (its first call)
            core.FIRST_KICK_SLOTS = s
            rolls[s] = make_rollout(EnvConfig(action_mode=args.mode), args.n, args.steps, args.devices,
                                    camera=not args.no_camera)
            done, checksum, _ = jax.block_until_ready(rolls[s](jax.random.PRNGKey(0)))
            print(f"slots {s}: compiled; check: {int(done.sum())} done, frame checksum {int(checksum.sum())}", flush=True)
    finally:
        core.FIRST_KICK_SLOTS = keep
    rates = {s: [] for s in args.slots}
    for r in range(args.rounds):
        for s in (args.slots if r % 2 == 0 else args.slots[::-1]):
            t0 = time.perf_counter()
            jax.block_until_ready(rolls[s](jax.random.PRNGKey(1 + r)))
            rates[s].append(args.n * args.steps / (time.perf_counter() - t0))
    base = args.slots[0]
    sat = saturated_fraction(args.mode, args.n, args.slots)
    out = {"mode": args.mode, "n": args.n, "camera": not args.no_camera, "rounds": args.rounds, "slots": {}}
    for s in args.slots:
        ratios = [a / b for a, b in zip(rates[s], rates[base])]
        q = statistics.quantiles(ratios, n=4) if len(ratios) > 1 else ratios * 3
        med = statistics.median(ratios)
        print(f"slots {s}: median {statistics.median(rates[s]):,.0f} env-steps/s, ratio to {base} slots "
              f"{med:.3f} (quartiles {q[0]:.3f}-{q[2]:.3f}); drives using every slot {100 * sat[s]:.3f} %")
        out["slots"][str(s)] = {"median_rate": round(statistics.median(rates[s])), "ratio": round(med, 4),
                                "quartiles": [round(q[0], 4), round(q[2], 4)], "saturated": sat[s]}
    print(json.dumps(out))
    return out


if __name__ == "__main__":
    main()
