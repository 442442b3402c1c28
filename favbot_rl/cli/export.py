"""``favbot-rl export``: a trained network as ONE self-contained C99 header for the robot.

``--cnn [PATH]`` exports the star classifier (default: the shipped weights) to
``DIR/favbot_cnn.h`` (float32 and int8 weights; ``favbot_cnn_predict`` and
``favbot_cnn_predict_q8``, compiles alone with ``-std=c99 -lm``) and writes its flash / RAM
footprint against the nRF52840 (1 MB flash, 256 KB RAM) to ``DIR/footprint.json``.
``--policy NAME|PATH`` exports a learned policy (a shipped name, see ``favbot-rl policies``;
a ``favbot-rl train`` run directory, its latest checkpoint; or one checkpoint ``.npz``) to
``DIR/favbot_policy.h``: ``int favbot_policy_act(const uint8_t img[30*40], int *duration_index)``
returns the greedy frequency index k ((k + 1) kHz) and writes the duration index j
((j + 1) x 100 ms; a frequency-only policy writes its fixed one), ``favbot_policy_act_q8`` on
int8 weights, ``favbot_policy_logits[_q8]`` the raw logits; no value head
(``favbot_rl.bridge.export_policy``). Its footprint goes to ``DIR/footprint.json`` likewise.
Both files are written atomically.
"""

from __future__ import annotations

import argparse
import hashlib
from pathlib import Path

from favbot_rl.config import DATA_ROOT

#: the CNN weights shipped with the package (written by ``favbot-rl train-cnn``)
SHIPPED_CNN = DATA_ROOT / "cnn" / "lenet.safetensors"
HEADER_NAME, PREFIX = "favbot_cnn.h", "favbot_cnn"
_SHIPPED = object()   # sentinel: --cnn given without a path


def register(sub) -> None:
    p = sub.add_parser("export", help="export the CNN or a learned policy as a C99 header",
                       description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    what = p.add_mutually_exclusive_group(required=True)
    what.add_argument("--cnn", nargs="?", const=_SHIPPED, default=None, metavar="PATH",
                      help="CNN weights (.safetensors); no PATH: the shipped weights")
    what.add_argument("--policy", metavar="NAME|PATH",
                      help="a learned policy: shipped name, run directory or checkpoint .npz")
    p.add_argument("--out", required=True, type=Path, help="output directory")
    p.set_defaults(func=run)


def _policy(value: str):
    """The ``LoadedPolicy`` for ``--policy``; ``ValueError`` naming the value otherwise."""
    from favbot_rl.control.learned import load_policy, shipped_policies

    shipped = shipped_policies()
    path = Path(value)
    if value not in shipped and not path.exists():
        raise ValueError(f"--policy {value!r}: no shipped policy of that name and no such "
                         f"directory or checkpoint; shipped policies: {shipped or 'none yet'}")
    if value not in shipped and path.is_dir() and not (path / "config.yaml").is_file():
        raise ValueError(f"--policy {value!r} is not a policy directory (a favbot-rl train run "
                         f"directory or a shipped policy: config.yaml, checkpoints/ or params/); "
                         f"shipped policies: {shipped or 'none yet'}")
    try:
        pol = load_policy(value)
    except ValueError as exc:
        raise ValueError(f"--policy {value!r}: {exc}") from None
    from favbot_rl.control.learned import POLICY_ROOT, is_sb3
    from favbot_rl.control.sb3_policy import is_sb3_policy_dir
    if is_sb3(pol):
        jax_ppo = [n for n in shipped if not is_sb3_policy_dir(POLICY_ROOT / n)]
        raise ValueError(f"--policy {value!r} is a Stable-Baselines3 policy ({pol.cfg.algo}); the C export "
                         f"covers the JAX PPO's policies: a run of favbot-rl train --algo ppo-jax or one "
                         f"of {jax_ppo}")
    return pol


def _cnn_path(value) -> Path:
    if value is _SHIPPED:
        if not SHIPPED_CNN.is_file():
            raise ValueError(f"the shipped CNN weights {SHIPPED_CNN} are not there yet: train them "
                             f"(favbot-rl train-cnn --out DIR, then copy DIR/lenet.safetensors "
                             f"there) or give --cnn PATH")
        return SHIPPED_CNN
    path = Path(value)
    if not path.is_file():
        raise ValueError(f"--cnn {value!r}: no such file (expected LeNet weights as .safetensors)")
    return path


def _load_state_dict(path: Path) -> dict:
    from safetensors import SafetensorError
    from safetensors.numpy import load_file
    try:
        return load_file(str(path))
    except (SafetensorError, OSError, ValueError) as exc:
        raise ValueError(f"--cnn {str(path)!r} is not a readable safetensors file: {exc}") from None


def _kib(n: int) -> str:
    return f"{n / 1024:.1f} KiB"


def run(args) -> int:
    from favbot_rl.bridge import export_c
    from favbot_rl.io import atomic_write_json

    if args.policy is not None:
        return _run_policy(args)
    path = _cnn_path(args.cnn)
    state = _load_state_dict(path)
    from favbot_rl.io import claim_out_dir
    claim_out_dir(args.out, "export")
    header_path = args.out / HEADER_NAME
    header = export_c.export_cnn(state, header_path, prefix=PREFIX)
    fp = export_c.footprint(header)
    fp = {"header": HEADER_NAME, "weights": str(path),
          "weights_sha256": hashlib.sha256(path.read_bytes()).hexdigest(),
          "entry_points": {"f32": f"{PREFIX}_predict", "q8": f"{PREFIX}_predict_q8"},
          "target": "nRF52840 (1 MB flash, 256 KB RAM)", **fp}
    atomic_write_json(args.out / "footprint.json", fp)
    print(f"exported CNN {path} -> {header_path} ({len(header.encode())} bytes of C)")
    _print_footprint(fp, {"f32": f"{PREFIX}_predict (float32)",
                          "q8": f"{PREFIX}_predict_q8 (int8)", "both": "both entry points"})
    return 0


def _run_policy(args) -> int:
    from favbot_rl.bridge import export_policy as X
    from favbot_rl.io import atomic_write_json

    pol = _policy(args.policy)
    from favbot_rl.io import claim_out_dir
    claim_out_dir(args.out, "export")
    header_path = args.out / X.HEADER_NAME
    ex = X.export_policy_header(pol, header_path)
    p = X.PREFIX
    fp = {"header": X.HEADER_NAME, "policy": pol.name, "action_mode": pol.env_cfg.action_mode,
          "action_nvec": list(ex.action_nvec), "fixed_duration_index": ex.fixed_duration_index,
          "params_sha256": X.params_sha256(pol.params),
          "calibration": "favbot_rl.bridge.export_policy.policy_frames(env_cfg, 1024, seed=0)",
          "entry_points": {"f32": f"{p}_act", "q8": f"{p}_act_q8"},
          "target": "nRF52840 (1 MB flash, 256 KB RAM)",
          **X.footprint(ex.header, sum(ex.action_nvec))}
    atomic_write_json(args.out / "footprint.json", fp)
    print(f"exported policy {pol.name} ({pol.env_cfg.action_mode} head {list(ex.action_nvec)}) "
          f"-> {header_path} ({len(ex.header.encode())} bytes of C)")
    if ex.gru is not None:
        print(f"  recurrent: GRU state {p}_state[{fp['gru_size']}]; call {p}_reset() at each episode's "
              f"start, {p}_act once per cycle (it advances the state)")
    _print_footprint(fp, {"f32": f"{p}_act (float32)", "q8": f"{p}_act_q8 (int8)",
                          "both": "both entry points"})
    return 0


def _print_footprint(fp: dict, labels: dict) -> None:
    print(f"  footprint vs nRF52840 ({_kib(fp['flash_limit_bytes'])} flash, "
          f"{_kib(fp['ram_limit_bytes'])} RAM):")
    for key, label in labels.items():
        e = fp[key]
        print(f"    {label:34s} flash {_kib(e['flash_bytes']):>9s} ({100 * e['flash_fraction']:.2f} %)"
              f"  RAM {_kib(e['ram_bytes']):>9s} ({100 * e['ram_fraction']:.2f} %)")
    print("  (flash = weights + estimated code + libm; RAM = static buffers + stack allowance)")
